// shearwarp: Lacroute & Levoy (1994), "Fast Volume Rendering Using a Shear-Warp
// Factorization of the Viewing Transformation", on oneTBB threads (vvis manual 6.3, made
// sharper). Orthographic views only (a perspective View is an InputError).
//
//  1. Factor the view: principal axis c = argmax |d_a / s_a| of the viewing direction in
//     voxel units (ties go to the lower axis index, so a diagonal view has shears of
//     exactly +-1 and still covers every intermediate pixel); slice w along c is sheared
//     by (s_u, s_v) = (d_u, d_v) / d_c voxels per slice onto the intermediate image.
//  2. Run-length encoding per principal axis (shearwarp_rle.h), built from classify's
//     MaterialTable: runs of samples whose material is transparent are skipped entirely.
//     Linear (default): runs of in-slice bilinear cells whose material range is visible;
//     nearest (the legacy vvis mode, --interp nearest): runs of visible voxels. Built only
//     for the axis the view needs, cached until the classification or volume changes,
//     from a voxel field of quantised samples that outlives TF changes (SwVoxels).
//  3. Composite slices front to back into the intermediate image, post-classified: the
//     density and gradient are interpolated bilinearly inside the slice (= trilinear at
//     the slice plane), classified through the MaterialTable and shaded, so every sample
//     is a raycast-1 sample at sample distance delta = s_c / |d_c| (alpha = 1 -
//     exp(-tau delta), optics.h; at the ends of a ray a fraction of it, see below). Per view, each
//     material-table cell is turned into its opacity at delta and its source terms weighted by (1 -
//     exp(-tau delta)) / tau, and classify's specular_power is tabulated per glossiness
//     (shearwarp.cpp [tables]), so a sample costs lookups and a normalisation. Opaque
//     intermediate pixels are skipped by path-compressed links per scanline (early termination);
//     the walk over a row's runs follows those links, so runs behind opaque pixels cost an integer
//     test, and a slice whose pixels are all opaque is not walked at all. Rows take two
//     passes: the walk classifies and keeps the visible samples without a branch (most
//     samples of a narrow TF band are transparent), then those are lit, their gradients
//     normalised four at a time on vectors, and composited. Scanlines
//     are composited in bands of 16, slice by slice, so the runs a band needs are contiguous.
//     Along a ray, each slice's sample stands for the slab centred on it (trapezoidal
//     weights: the first and last slices' for the half slab inside the box, from a second
//     per-view table at delta / 2), and where a ray enters or leaves the box through a side
//     face within a slab, for the part of the slab inside (opacity corrected to that
//     length; pixels and scanlines just outside a slice take its nearest column or row).
//     So a ray's samples add up to its path through the box as the reference integrates
//     it: a sample standing for the slab behind it (as before) lost up to a slab where
//     rays enter through a side face, and every ray that met the box for less than one
//     slab (a missing line at the silhouette of an object cut by a face).
//  4. Warp the intermediate image to the final image (make_camera: pixel for pixel the
//     ray casters' view) with bilinear filtering (shearwarp_warp.h): the affine map is
//     evaluated per pixel from the row's start and each row is clipped analytically to the
//     footprint of the box, instead of a ray and a box clip per pixel, and to the pixels
//     whose taps can reach an intermediate pixel the composite touched (the others are 0).
// Parallel over intermediate scanlines; each scanline is computed on its own, so the
// image does not depend on the thread count.
//
// RenderStats: setup_ms = RLE build (0 when cached; with the voxel field of shearwarp_rle.h
// when that is built, once per volume and gradients) + per-view tables, render_ms =
// composite + warp, samples = voxel samples composited, rays = voxels in the volume (so
// samples / rays is the fraction of voxels processed, vvis manual 6.3),
// rays_terminated = intermediate pixels that reached the termination threshold,
// bricks_skipped = samples skipped by the run-length encoding (transparent runs).
// last_frame() gives the same and the per-phase times.
#pragma once

#include <memory>
#include <mutex>

#include "cpu/renderer.h"

namespace vvis {

// The renderer's options: RenderSettings::shearwarp (min-opacity, intermediate scale).
using ShearWarpOptions = RenderSettings::ShearWarp;

struct ShearWarpFrame {
    int axis = 2;  // principal axis of the last frame
    int intermediate_width = 0, intermediate_height = 0;
    bool rle_built = false;  // built this frame (not from the cache)
    double rle_build_ms = 0, composite_ms = 0, warp_ms = 0;
    double voxels_ms = 0;  // the voxel field and its bins (shearwarp_rle.h), when built this frame
    int64_t voxels = 0;    // in the volume
    int64_t samples = 0;   // composited
    int64_t encoded = 0;   // samples in runs (cells or voxels)
    double fraction_processed() const {
        return voxels > 0 ? double(samples) / double(voxels) : 0.0;
    }
};

struct ShearWarpEncoding;  // shearwarp_rle.h
struct SwVoxels;           // shearwarp_rle.h
struct SwBins;             // shearwarp_rle.h
namespace sw_composite {
struct SwMaterials;  // shearwarp_shade.h
}
using sw_composite::SwMaterials;

class ShearWarpRenderer : public Renderer {
  public:
    // Default (the registry's): the options come with each render's settings.shearwarp.
    // With options (benches, tests): these, whatever the settings say.
    ShearWarpRenderer();
    explicit ShearWarpRenderer(ShearWarpOptions options);
    ~ShearWarpRenderer() override;
    std::string name() const override { return "shearwarp"; }
    Image render(const Scene& scene, const View& view, const RenderSettings& settings,
                 RenderStats* stats) override;

    const ShearWarpOptions& options() const { return options_; }
    // Fixes the options (as the constructor with options does); drops the cache when needed.
    void set_options(const ShearWarpOptions& options);
    const ShearWarpFrame& last_frame() const { return last_; }
    // The encoding for (axis, nearest or linear), built if needed: for tests and benches
    // (like voxel_field(), not synchronised with render(): call from one thread).
    std::shared_ptr<const ShearWarpEncoding> encoding(const Scene& scene, int axis, bool linear,
                                                      bool* built = nullptr);
    // The voxel field the encodings were built from (null: none, as without gradients or
    // where 10 bytes per voxel would take more than a quarter of the available memory).
    std::shared_ptr<const SwVoxels> voxel_field() const { return voxels_; }
    // Its bins for the last TF with gradient bins (null: none yet, or dropped with the field).
    std::shared_ptr<const SwBins> bin_field() const { return bins_; }

  private:
    ShearWarpOptions options_;
    bool fixed_options_ = false;                          // else from RenderSettings::shearwarp
    void apply_options(const ShearWarpOptions& options);  // with mutex_ held
    ShearWarpFrame last_;
    std::mutex mutex_;
    // Cache: key (classification, volume, gradients) and one slot per axis x mode.
    const void* cache_classification_ = nullptr;
    const void* cache_volume_ = nullptr;
    const void* cache_gradients_ = nullptr;
    std::weak_ptr<const GradientField> cache_gradients_owner_;  // no ABA on the pointer
    std::weak_ptr<const Classification> cache_owner_;
    std::shared_ptr<const ShearWarpEncoding> cache_[3][2];
    // The TF's relevant cells and distinct materials (shearwarp_shade.h), with the same key.
    std::shared_ptr<const SwMaterials> materials_;
    // The voxel field outlives TF changes: key (volume, gradients).
    std::shared_ptr<const SwVoxels> voxels_;
    const void* voxels_volume_ = nullptr;
    std::weak_ptr<const GradientField> voxels_gradients_;
    // The voxel field's bins for a table size (TFs with gradient bins), dropped with it.
    std::shared_ptr<const SwBins> bins_;
    double voxels_ms_ = 0;  // built by the last encoding() call (the field and the bins)
    const SwVoxels* voxel_field_for(const Scene& scene);
    const SwBins* bins_for(const Scene& scene, const SwVoxels& field);
};

}  // namespace vvis
