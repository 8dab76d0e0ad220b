// The renderer interface shared by every CPU and GL renderer (DESIGN.md section 5):
// a Scene (volume + derived fields + classification), a View and RenderSettings in,
// an Image and RenderStats out. Renderers are created by name from the registry
// (registry.h); parameters are validated once, in validate().
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "classify/classification.h"
#include "core/bricks.h"
#include "core/gradient.h"
#include "core/image.h"
#include "core/volume.h"

namespace vvis {

// The camera (DESIGN section 3, "View"): orbits the centre of the box of voxel centres.
// Azimuth rotates about +Y, elevation about the camera's X axis (degrees); azimuth 0,
// elevation 0 looks along -Z with +Y up; row 0 at the top; rays through pixel centres. At
// zoom 1 the image height spans 1.5 x the largest extent (max over axes of n * spacing).
struct View {
    int width = 512, height = 512;
    double azimuth = 0, elevation = 0;
    double zoom = 1;
    bool perspective = false;
    double field_of_view = 30;  // degrees, vertical, perspective only

    // Throws InputError (file "view") for a size, zoom or field of view out of range.
    void validate() const;
};

enum class Interpolation { Nearest, Linear, Cubic };
const char* interpolation_name(Interpolation i);
bool parse_interpolation(const std::string& name, Interpolation* out);

// Phong coefficients of the iso renderer (TU/e assignment defaults).
struct PhongShading {
    double ambient = 0.1, diffuse = 0.7, specular = 0.2, exponent = 100;
};

struct RenderSettings {
    double step = 1.0;  // in units of the X spacing (vvis manual 5.2)
    Interpolation interpolation = Interpolation::Linear;
    // Stop a ray once its opacity reaches this (1 = never); error bounded by 1 - threshold.
    double termination_threshold = 0.99;
    bool empty_space_skipping = true;
    double brightness = 128;  // 0..255, 128 neutral: colour * brightness / 128
    // iso: isovalue; first-hit: threshold (normalised density, DESIGN section 3).
    double isovalue = 0.5;
    double hit_threshold = 0.5;
    PhongShading iso_shading;
    Rgb iso_color{1, 1, 1};
    // reference: the step is min(step, 1/64); analytic field instead of the grid ("" = grid).
    std::string analytic;
    // raycast-preint: vvis's "mean value" segment colour (manual 6.2.1, its PreIntegrator
    // modes 5 and 6; classify's PreIntegrationColor::MeanValue), kept for comparison, instead
    // of the colour attenuated inside the segment (DESIGN section 4).
    bool preint_mean_value = false;
    int tile_size = 16;
    // Cooperative cancellation (the viewer's stale frames): when set and true, renderers stop
    // at the next tile or scanline and return a partial image with stats.cancelled set.
    std::shared_ptr<const std::atomic<bool>> cancel;
    bool cancelled() const { return cancel && cancel->load(std::memory_order_relaxed); }
    // GL texture renderers (src/gl, vvis preferences 5.1): power-of-two texture size and
    // slices per stack (0 = the next power of two at or above the volume's dimensions),
    // stacks shown (1, or 2 blended by weight), texel format, and the relative change of
    // the slab length a ray crosses (or of the light direction, in radians) after which
    // the stacks are re-classified (0 = classify once, as vvis did).
    struct Textures {
        int size = 0, slices = 0, stacks = 1;
        std::string format = "rgba8";  // rgba8, rgba4, rgba16f
        double tolerance = 0.02;
        bool gradient_aware = false;  // texture-preint: CPU slab integrals of the 2D TF
    } textures;
    // shearwarp (cpu/shearwarp.h; a ShearWarpRenderer constructed with its own options
    // ignores these): VolPack's minimum voxel opacity, below which a material's opacity over
    // one X spacing counts as transparent (skipped, not composited; 0 = exact), and the
    // intermediate image's pixels per voxel along each slice axis (1..8; 1 = the classic
    // algorithm, 2 samples each slice on a grid twice as fine: sharper, ~4x the work).
    struct ShearWarp {
        double min_opacity = 0;
        int intermediate_scale = 1;
    } shearwarp;

    // Throws InputError (file "settings") for out-of-range values.
    void validate() const;
};

// What a render did, for --stats and the benches.
struct RenderStats {
    std::string renderer;
    double setup_ms = 0;     // camera, per-frame tables
    double classify_ms = 0;  // classification tables built for this frame (pre-integration)
    double render_ms = 0;    // rays
    double total_ms = 0;
    // GL: the part of render_ms spent reading the framebuffer back, after a glFinish (for
    // the GL renderers the drawing is render_ms - readback_ms; for a CPU renderer through GL
    // render_ms also holds its CPU render and the upload); 0 on the CPU.
    double readback_ms = 0;
    int64_t rays = 0;
    int64_t samples = 0;
    int64_t bricks_skipped = 0;
    int64_t rays_terminated = 0;  // early ray termination
    int threads = 0;
    // GL texture renderers: texture memory in use and built for this frame (bytes), and
    // how many slices were drawn.
    int64_t texture_bytes = 0, texture_bytes_built = 0;
    int64_t slices_drawn = 0;
    bool cancelled = false;  // settings.cancel was raised: the image is incomplete
};

// The ray casters' work counters for one frame: each tile adds its totals once.
struct RayCounters {
    std::atomic<int64_t> samples{0}, skipped{0}, terminated{0}, rays{0};
    void add(int64_t n_samples, int64_t n_skipped, int64_t n_terminated, int64_t n_rays) {
        samples += n_samples;
        skipped += n_skipped;
        terminated += n_terminated;
        rays += n_rays;
    }
    // Into *stats (when non-null), with whether the frame was cancelled.
    void report(RenderStats* stats, bool cancelled) const {
        if (!stats) return;
        stats->samples = samples;
        stats->bricks_skipped = skipped;
        stats->rays_terminated = terminated;
        stats->rays = rays;
        stats->cancelled = cancelled;
    }
};

// Everything derived from one volume and one transfer function. The gradients and bricks
// are computed only when needed (prepare_scene); a renderer that needs gradients the
// scene lacks computes nothing itself but says so.
struct Scene {
    const Volume* volume = nullptr;
    std::shared_ptr<const GradientField> gradients;  // null when the TF needs none
    std::shared_ptr<const BrickGrid> bricks;
    std::shared_ptr<const Classification> classification;
    // Per brick: could anything in it be visible under the classification?
    std::vector<uint8_t> brick_visible;
    // Per brick: the chessboard (L-infinity) distance, in bricks, to the nearest brick that
    // could be visible (0 for those, at most 255; 255 everywhere when none is). A ray in an
    // invisible brick of distance D can move (D - 1) bricks along every axis without
    // reaching a visible one: empty-space leaping (Sramek & Kaufman, "Fast ray-tracing of
    // rectilinear volume data using distance transforms", IEEE TVCG 6(3), 2000).
    std::vector<uint8_t> brick_leap;
    // The box rays are clipped to: voxel centres, world units.
    double box_max[3] = {0, 0, 0};
};

struct SceneOptions {
    bool need_gradients = false;  // force gradients (iso shading, first-hit normals)
    // false: the renderer does not read the TF (Renderer::uses_transfer_function), so what
    // the TF needs (gradients for lighting or gradient ranges) is not computed for it.
    bool tf_gradients = true;
    int brick_size = 8;
    // The volume's gradients from an earlier scene, reused when gradients are needed (the
    // viewer changes the TF without recomputing them). Must belong to the same volume; used
    // only when made with gradient_filter.
    std::shared_ptr<const GradientField> gradients;
    // How the voxel gradients are estimated (core/gradient.h), when they are needed.
    GradientFilter gradient_filter = GradientFilter::Central;
    // An earlier scene of the same volume (the same Volume object, alive and unchanged since:
    // an address alone cannot tell a new volume from the old one): its bricks (which do not
    // depend on the TF) are
    // reused when their size matches and their gradient ranges come from the gradients this
    // scene uses (the same field: it holds them alive, so the pointers cannot be reused), or
    // when this scene uses none.
    std::shared_ptr<const Scene> previous;
};

// Builds the scene's derived fields for a transfer function: gradients only when the TF
// (or options) needs them, bricks always, brick visibility from the classification.
Scene prepare_scene(const Volume& volume, TransferFunction tf, const SceneOptions& options = {});
// Scene::brick_leap from the bricks' visibility (brick_dims bricks, x fastest).
std::vector<uint8_t> chessboard_distances(const std::vector<uint8_t>& visible, const Dims& dims);
// The scene points at the volume: a temporary would dangle.
Scene prepare_scene(Volume&& volume, TransferFunction tf,
                    const SceneOptions& options = {}) = delete;

class Renderer {
  public:
    virtual ~Renderer() = default;
    virtual std::string name() const = 0;
    // Does this renderer need gradients even when the TF does not (iso shading)?
    virtual bool needs_gradients() const { return false; }
    // Does its image depend on the transfer function? mip, minip, xray and iso show the
    // densities themselves: no automatic TF is made for them and the TF's gradients are not
    // computed for them (SceneOptions::tf_gradients).
    virtual bool uses_transfer_function() const { return true; }
    virtual Image render(const Scene& scene, const View& view, const RenderSettings& settings,
                         RenderStats* stats) = 0;
};

// Brightness (DESIGN section 3): colour * brightness / 128, alpha unchanged; one place.
void apply_brightness(Image& image, double brightness);

}  // namespace vvis
