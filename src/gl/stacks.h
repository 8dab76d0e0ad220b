// What the two texture renderers share (vvis manual 6.1): the view picks the stack(s) whose
// slices face it best; each stack is drawn back to front into an offscreen framebuffer;
// with two stacks the two images are blended by weight; the result is read back. The
// per-stack texture contents are the subclass's (texture.cpp, texture_preint.cpp).
//
// Two-stack weights: with |cos| c0 >= c1 >= c2 of the three axes against the view,
// w_i = (c_i - c2) / (c0 + c1 - 2 c2), so the weight of the second stack is 0 where it
// swaps with the third and 1/2 where it swaps with the first: no stack ever pops in or out.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <vector>

#include "cpu/renderer.h"
#include "gl/context.h"
#include "gl/draw.h"
#include "gl/slices.h"

namespace vvis::gl {

class StackRenderer : public Renderer {
  public:
    ~StackRenderer() override;
    Image render(const Scene& scene, const View& view, const RenderSettings& settings,
                 RenderStats* stats) override;

    // Bytes per texel of a settings format ("rgba8" 4, "rgba4" 2, "rgba16f" 8).
    static int texel_bytes(const std::string& format);
    static GLenum internal_format(const std::string& format);

  protected:
    explicit StackRenderer(std::shared_ptr<Context> context);

    // Builds (or keeps) what the stack along `axis` needs for this view; adds the bytes it
    // built to stats->texture_bytes_built.
    virtual void prepare(const Scene& scene, const Camera& camera, const RenderSettings& s,
                         int axis, RenderStats* stats) = 0;
    // Draws the stack into the bound framebuffer, camera matrices loaded, blending set.
    virtual void draw(const Scene& scene, const Camera& camera, const RenderSettings& s, int axis,
                      RenderStats* stats) = 0;
    // Texture bytes held for the stack along axis.
    virtual int64_t bytes(int axis) const = 0;
    // Drops every cached stack (the TF or volume changed).
    virtual void clear() = 0;

    // Slice indices of g from the farthest to the nearest as seen from the camera.
    static std::vector<int> back_to_front(const StackGeometry& g, const Camera& camera);
    // A quad over the box at slice m's position: texcoords on unit 0, and the world
    // position on unit 1 (for shaders).
    static void draw_slice_quad(const StackGeometry& g, int m);
    // The length a ray crosses between two slices of g (central ray for perspective).
    static double ray_slab_length(const StackGeometry& g, const Camera& camera);
    // Should a stack built for (delta, light) be rebuilt for (delta2, light2)?
    static bool outside_tolerance(double delta, const Vec3& light, double delta2,
                                  const Vec3& light2, bool lit, double tolerance);
    // Uploads T_u x T_v texels of `channels` floats into texture t (linear, clamped).
    static void upload_slice(GLuint t, const StackGeometry& g, GLenum internal_format,
                             GLenum format, const float* data);
    // The GL's texture size limit, and memory: a stack of g.slices textures of
    // texel_bytes per texel, with one slice of scratch_floats floats per texel on the CPU,
    // must fit in half the memory available (core/memory.h), else an InputError naming
    // texture-size and slices (a 16384^2 request would otherwise take hours and all memory).
    // replaced_bytes: the stack this one replaces, counted as available (it is freed).
    void check_limits(const StackGeometry& g, int texel_bytes, int scratch_floats,
                      int64_t replaced_bytes) const;

    std::shared_ptr<Context> context_;

  private:
    Framebuffer& framebuffer(int slot, int width, int height);
    std::array<std::unique_ptr<Framebuffer>, 3> framebuffers_;
    std::shared_ptr<const Classification> classification_;  // what the stacks were built for
    const Volume* volume_ = nullptr;
};

}  // namespace vvis::gl
