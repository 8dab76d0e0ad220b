#include "gl/budget.h"

#include <algorithm>

#include "gl/gl.h"
#include "gl/slices.h"

namespace vvis::gl {

namespace {
// The pre-integration tables of a stack: emission+alpha, diffuse, specular (RGBA32F,
// 256 x 256) and the glossiness row.
constexpr int64_t kTableBytes = int64_t(3) * 256 * 256 * 16 + 256 * 16;
}  // namespace

int64_t plan_bytes(int t, int s, int stacks, const std::string& layout, bool lit) {
    const int64_t texels = int64_t(t) * t * s;
    if (layout == "rgba8") return texels * 4 * stacks;
    if (layout == "rgba4") return texels * 2 * stacks;
    if (layout == "lum16+table") return (texels * (lit ? 6 : 2) + kTableBytes) * stacks;
    if (layout == "3d-rgba8") return texels * 4;  // one texture serves every view
    return 0;
}

std::vector<TexturePlan> enumerate_plans(int largest, bool lit,
                                         const std::vector<std::string>& layouts) {
    const int top = std::max(32, next_power_of_two(largest));
    std::vector<TexturePlan> plans;
    for (const std::string& layout : layouts)
        for (int t = 32; t <= top; t *= 2)
            for (int s = 32; s <= 2 * top; s *= 2)
                for (int stacks = 1; stacks <= 3; ++stacks) {
                    if (layout == "3d-rgba8" && stacks > 1) continue;
                    TexturePlan p;
                    p.texture_size = t;
                    p.slices = s;
                    p.stacks = stacks;
                    p.layout = layout;
                    p.bytes = plan_bytes(t, s, stacks, layout, lit);
                    if (layout == "rgba8" || layout == "rgba4") {
                        p.renderer = "texture";
                        p.format = layout;
                    } else if (layout == "lum16+table") {
                        p.renderer = "texture-preint";
                    }
                    plans.push_back(p);
                }
    return plans;
}

void check_plan_limits(const Context& context, std::vector<TexturePlan>& plans) {
    const ContextInfo& info = context.info();
    for (TexturePlan& p : plans) {
        if (p.layout == "3d-rgba8") {
            const int limit = info.max_3d_texture_size;
            if (std::max(p.texture_size, p.slices) > limit) {
                p.fits_limits = false;
                p.limit_note = "exceeds MAX_3D_TEXTURE_SIZE " + std::to_string(limit);
                continue;
            }
            glTexImage3D(GL_PROXY_TEXTURE_3D, 0, GL_RGBA8, p.texture_size, p.texture_size, p.slices,
                         0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
            GLint w = 0;
            glGetTexLevelParameteriv(GL_PROXY_TEXTURE_3D, 0, GL_TEXTURE_WIDTH, &w);
            if (w == 0) {
                p.fits_limits = false;
                p.limit_note = "proxy 3D texture refused";
            }
            continue;
        }
        if (p.texture_size > info.max_texture_size) {
            p.fits_limits = false;
            p.limit_note = "exceeds MAX_TEXTURE_SIZE " + std::to_string(info.max_texture_size);
            continue;
        }
        const GLenum internal = p.layout == "rgba4"         ? GL_RGBA4
                                : p.layout == "lum16+table" ? GL_LUMINANCE16
                                                            : GL_RGBA8;
        glTexImage2D(GL_PROXY_TEXTURE_2D, 0, GLint(internal), p.texture_size, p.texture_size, 0,
                     GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
        GLint w = 0;
        glGetTexLevelParameteriv(GL_PROXY_TEXTURE_2D, 0, GL_TEXTURE_WIDTH, &w);
        if (w == 0) {
            p.fits_limits = false;
            p.limit_note = "proxy texture refused";
        }
    }
    glGetError();
}

}  // namespace vvis::gl
