#include "cpu/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "cpu/raycast.h"

namespace vvis {

const char* interpolation_name(Interpolation i) {
    switch (i) {
        case Interpolation::Nearest:
            return "nearest";
        case Interpolation::Linear:
            return "linear";
        case Interpolation::Cubic:
            return "cubic";
    }
    return "?";
}

bool parse_interpolation(const std::string& name, Interpolation* out) {
    for (Interpolation i : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
        if (name == interpolation_name(i)) {
            *out = i;
            return true;
        }
    }
    return false;
}

void RenderSettings::validate() const {
    const auto fail = [](const std::string& field, const std::string& what) {
        throw InputError("settings", field, what);
    };
    if (!(step > 0) || !std::isfinite(step) || step > 1e4)
        fail("step", "must be a positive number");
    if (!(termination_threshold > 0 && termination_threshold <= 1))
        fail("termination", "the early-termination threshold must lie in (0, 1]");
    if (!(brightness >= 0 && brightness <= 255)) fail("brightness", "must lie in 0..255");
    if (!(isovalue >= 0 && isovalue <= 1)) fail("isovalue", "must be a density in [0, 1]");
    if (!(hit_threshold >= 0 && hit_threshold <= 1))
        fail("threshold", "must be a density in [0, 1]");
    if (tile_size < 1) fail("tile", "must be at least 1");
    if (!analytic.empty() && analytic != "ml" && analytic != "sphere")
        fail("analytic", "must be ml or sphere, got '" + analytic + "'");
    const auto pow2 = [](int n) { return n == 0 || (n >= 2 && n <= 16384 && (n & (n - 1)) == 0); };
    if (!pow2(textures.size)) fail("texture-size", "must be a power of two in 2..16384");
    if (!pow2(textures.slices)) fail("slices", "must be a power of two in 2..16384");
    if (textures.stacks != 1 && textures.stacks != 2) fail("stacks", "must be 1 or 2");
    if (textures.format != "rgba8" && textures.format != "rgba4" && textures.format != "rgba16f")
        fail("texture-format", "must be rgba8, rgba4 or rgba16f, got '" + textures.format + "'");
    if (!(textures.tolerance >= 0) || !std::isfinite(textures.tolerance))
        fail("reclassify", "the re-classification tolerance must be a number >= 0");
    if (!(shearwarp.min_opacity >= 0 && shearwarp.min_opacity <= 1))
        fail("min-opacity", "must lie in [0, 1]");
    if (shearwarp.intermediate_scale < 1 || shearwarp.intermediate_scale > 8)
        fail("intermediate-scale", "must be an integer in 1..8");
}

void View::validate() const {
    const auto fail = [](const std::string& field, const std::string& what) {
        throw InputError("view", field, what);
    };
    if (width < 1 || height < 1 || width > 65536 || height > 65536)
        fail("size", "needs 1..65536 pixels per side");
    if (!(zoom > 0) || !std::isfinite(zoom) || zoom > 1e6)
        fail("zoom", "must be a positive number");
    if (!std::isfinite(azimuth) || !std::isfinite(elevation)) fail("angles", "must be finite");
    if (perspective && !(field_of_view > 0 && field_of_view < 180))
        fail("fov", "the field of view must lie strictly between 0 and 180 degrees");
}

void apply_brightness(Image& image, double brightness) {
    if (brightness == 128) return;
    const float s = float(brightness / 128.0);
    for (size_t i = 0; i < image.rgba.size(); i += 4) {
        image.rgba[i] *= s;
        image.rgba[i + 1] *= s;
        image.rgba[i + 2] *= s;
    }
}

Scene prepare_scene(const Volume& volume, TransferFunction tf, const SceneOptions& options) {
    Scene scene;
    scene.volume = &volume;
    const Dims d = volume.dims();
    const Spacing s = volume.spacing();
    scene.box_max[0] = double(d.x - 1) * s.x;
    scene.box_max[1] = double(d.y - 1) * s.y;
    scene.box_max[2] = double(d.z - 1) * s.z;
    auto classification =
        std::make_shared<Classification>(std::move(tf), s.x, density_domain(volume));
    if (options.need_gradients || (options.tf_gradients && classification->needs_gradients())) {
        const GradientField* given = options.gradients.get();
        if (given && given->dims.x == d.x && given->dims.y == d.y && given->dims.z == d.z &&
            given->filter == options.gradient_filter)
            scene.gradients = options.gradients;  // a new TF never recomputes gradients
        else
            scene.gradients =
                std::make_shared<GradientField>(compute_gradients(volume, options.gradient_filter));
    }
    const Scene* prev = options.previous.get();
    if (prev && prev->volume == &volume && prev->bricks &&
        prev->bricks->brick_size() == options.brick_size && prev->bricks->voxel_dims().x == d.x &&
        prev->bricks->voxel_dims().y == d.y && prev->bricks->voxel_dims().z == d.z &&
        (!scene.gradients || (prev->bricks->has_gradients() && prev->gradients == scene.gradients)))
        scene.bricks = prev->bricks;
    else
        scene.bricks = std::make_shared<BrickGrid>(
            build_bricks(volume, scene.gradients.get(), options.brick_size));
    const Visibility& vis = classification->visibility();
    const double inv_g = scene.gradients && scene.gradients->max_length > 0
                             ? 1.0 / scene.gradients->max_length
                             : 0.0;
    scene.brick_visible.resize(size_t(scene.bricks->brick_count()));
    // The query is widened by half a material-table bin on each side (raycast-1 looks up the
    // nearest bin, so a sample up to half a bin outside an item takes its material), and the
    // gradient range starts at 0: an interpolated gradient can be shorter than every corner's
    // (opposite gradients cancel), so the voxels' minimum is no lower bound.
    const MaterialTable& table = classification->materials();
    const float half_d = float(0.5 * table.density_bin_width());
    const float half_g = table.gradient_bins() > 1 ? 0.5f / float(table.gradient_bins() - 1) : 0.0f;
    for (int64_t b = 0; b < scene.bricks->brick_count(); ++b) {
        const BrickRange& r = scene.bricks->brick(b);
        // Without gradients every sample has gradient length 0 on the TF axis.
        const float gmax = scene.gradients ? float(r.gradient_max * inv_g) : 0.0f;
        scene.brick_visible[size_t(b)] = vis.any_visible(std::max(0.0f, r.density_min - half_d),
                                                         std::min(1.0f, r.density_max + half_d),
                                                         0.0f, std::min(1.0f, gmax + half_g));
    }
    scene.brick_leap = chessboard_distances(scene.brick_visible, scene.bricks->brick_dims());
    scene.classification = std::move(classification);
    return scene;
}

std::vector<uint8_t> chessboard_distances(const std::vector<uint8_t>& visible, const Dims& dims) {
    // Two raster passes over the 13 already-visited neighbours each (Rosenfeld & Pfaltz's
    // sequential distance transform, exact for the chessboard metric), saturating at 255.
    std::vector<uint8_t> d(visible.size());
    for (size_t i = 0; i < d.size(); ++i) d[i] = visible[i] ? 0 : 255;
    const auto at = [&](int64_t x, int64_t y, int64_t z) -> uint8_t& {
        return d[size_t(x + dims.x * (y + dims.y * z))];
    };
    const auto pass = [&](int sign) {
        const int64_t n[3] = {dims.x, dims.y, dims.z};
        for (int64_t zz = 0; zz < n[2]; ++zz)
            for (int64_t yy = 0; yy < n[1]; ++yy)
                for (int64_t xx = 0; xx < n[0]; ++xx) {
                    const int64_t x = sign > 0 ? xx : n[0] - 1 - xx;
                    const int64_t y = sign > 0 ? yy : n[1] - 1 - yy;
                    const int64_t z = sign > 0 ? zz : n[2] - 1 - zz;
                    uint8_t& c = at(x, y, z);
                    if (c == 0) continue;
                    int best = c;
                    // Neighbours earlier in this pass's raster order: the previous slice's
                    // 9, the previous row's 3 and the previous voxel.
                    for (int dz = -1; dz <= 0; ++dz)
                        for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx) {
                                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;
                                const int64_t X = x + sign * dx, Y = y + sign * dy,
                                              Z = z + sign * dz;
                                if (X < 0 || Y < 0 || Z < 0 || X >= n[0] || Y >= n[1] || Z >= n[2])
                                    continue;
                                best = std::min(best, int(at(X, Y, Z)) + 1);
                            }
                    c = uint8_t(std::min(best, 255));
                }
    };
    pass(1);
    pass(-1);
    return d;
}

RayFrame make_frame(const Scene& scene, const View& view, const RenderSettings& settings,
                    double step_world) {
    RayFrame f;
    f.scene = &scene;
    f.settings = &settings;
    const Volume& v = *scene.volume;
    const Dims d = v.dims();
    const Spacing s = v.spacing();
    const double extent = std::max({double(d.x) * s.x, double(d.y) * s.y, double(d.z) * s.z});
    f.camera = make_camera(view, scene.box_max, extent);
    // A ray crosses at most the box's diagonal. A step that divides it into more than
    // kMaxSamplesPerRay samples would run for hours (and below ~1e-16 of the positions it
    // would not move a sample at all): an input error that names the smallest step.
    const double diagonal =
        std::sqrt(scene.box_max[0] * scene.box_max[0] + scene.box_max[1] * scene.box_max[1] +
                  scene.box_max[2] * scene.box_max[2]);
    if (!(step_world > 0) || diagonal / step_world > kMaxSamplesPerRay) {
        char text[200];
        std::snprintf(text, sizeof text,
                      "gives %.3g samples along the volume's diagonal, more than %.3g; the "
                      "smallest step for this volume is %.3g (in units of the X spacing)",
                      diagonal / step_world, kMaxSamplesPerRay, diagonal / kMaxSamplesPerRay / s.x);
        throw InputError("settings", "step", text);
    }
    f.step = step_world;
    f.spacing[0] = s.x;
    f.spacing[1] = s.y;
    f.spacing[2] = s.z;
    f.inv_gradient_max = scene.gradients && scene.gradients->max_length > 0
                             ? 1.0 / scene.gradients->max_length
                             : 0.0;
    f.light = f.camera.light();
    f.half = f.light;  // headlight: light and view directions coincide
    return f;
}

}  // namespace vvis
