// VolPack (Lacroute 1994/1995, Debian libvolpack1-dev) as a peer of vvis's shearwarp in
// bench_shearwarp: the same scene (volume, gradients, classification), view and framing,
// rendered by VolPack's classified shear-warp path (vpClassifyVolume ->
// vpRenderClassifiedVolume, lookup shader + vpShadeTable). Compiled only when CMake finds
// volpack.h and libvolpack (VVIS_HAVE_VOLPACK); the header itself does not include volpack.h.
//
// How vvis's conventions map onto VolPack's (the facts are from VolPack 1.0b3's manual
// pages vpCurrentMatrix(3), vpWindow(3), vpSetImage(3), vpSetMaterial(3), vpSetLight(3),
// vpSetLookupShader(3), vpShadeTable(3) and its sources vp_view.c, vp_shade.c, vp_rle.c,
// vp_compA.m4, vp_warpA.m4):
//
//  - Object space: VolPack maps voxel index i to (i - n/2) / max(n) on each axis (the
//    "prematrix" of VPComputeViewTransform), so the centre of the box of voxel centres
//    ((n - 1)/2) sits at -0.5 / max(n), not at 0. The model matrix holds the rotation of
//    the vvis camera (times spacing / max spacing); the view matrix stays the identity,
//    because vpShadeTable takes the viewer to be +Z in world space and undoes only the
//    model matrix. The centre offset and the half-pixel offset (VolPack's viewport maps
//    clip -1..1 onto 0..width and its warp samples output pixel x at x, vvis samples pixel
//    centres x + 0.5) go into the vpWindow clipping window.
//  - Orientation, found by rendering (the manual says the viewer looks down eye -Z): with
//    the rows right, up, -forward VolPack shows the volume from behind and upside down,
//    i.e. it composites as if the viewer were on the eye -Z side. The model matrix therefore
//    has the rows right, -up, forward (still a rotation), and VolPack's scanline 0 (clip
//    y = -1) is then the top row, as in vvis; the images line up pixel for pixel with
//    vvis's (PSNR against vvis's shearwarp ~27 dB on Marschner-Lobb, 15 dB when flipped).
//  - Image: colour is associated (premultiplied: the compositing loop multiplies each
//    voxel's shaded colour by its corrected opacity) and truncated to 8 bits, alpha =
//    255 * opacity; the peer converts it to float / 255.
//  - Opacity: vpClassifyVolume stores per voxel the classifier-table opacity quantised to
//    8 bits by truncation (vp_rle.c CacheVoxel); at render time VolPack corrects it for the
//    sheared sample distance, alpha' = 1 - (1 - alpha)^sqrt(1 + s_i^2 + s_j^2)
//    (vp_view.c ComputeAffineOpacityCorrection), i.e. the table opacity is per voxel
//    spacing along the principal axis. vvis's extinction tau (per world unit) is therefore
//    given as alpha = 1 - exp(-tau * sx) (optics.h segment_alpha over one X spacing), which
//    the correction turns into exactly vvis's 1 - exp(-tau * delta) for isotropic spacing.
//    The table value is set so that the truncation yields round(255 * alpha). (For
//    anisotropic spacing VolPack's correction, in voxel-index units, is not the world
//    distance and the lighting through a non-orthogonal model matrix is approximate; the
//    bench's three cases are isotropic.)
//  - Shading: VolPack shades I = A + L (D |n.l| + S |n.h|^E) per material from a table
//    over 13-bit quantised normals (vpNormalIndex), two-sided with VP_LIGHT_BOTH_SIDES, and
//    multiplies by opacity: the same model as vvis's curve items, q / tau = (ka + kd |n.l|) C
//    + ks |n.h|^n. The light is white and directional along world +Z, set while the model
//    matrix is the identity; through the model matrix that is the viewing direction (the
//    manual's light vector points from the light towards the object): vvis's headlight.
//    vpShadeTable's viewpoint is world +Z too, so h = normalize(l + v) = l; with two-sided
//    lighting the signs do not matter. Materials come from classify's MaterialTable: one material
//    when every visible cell has the same colour terms, else three colour-basis materials (ambient
//    + diffuse per channel) and a white specular one, weighted per density byte. The shade table is
//    left unclamped (VP_CLAMP_SHADE_TABLE off), as vvis clamps only the final image; the normals
//    are vvis's gradients (the scene's GradientField), quantised.
//  - VolPack interpolates pre-classified, pre-shaded voxels bilinearly within each slice
//    (vvis interpolates density and gradient, then classifies); it is single-threaded.
#pragma once

#include <memory>
#include <string>

#include "core/image.h"
#include "cpu/renderer.h"

namespace vvis::bench {

struct VolPackOptions {
    // VP_MIN_VOXEL_OPACITY: voxels at or below it are left out of the run-length encoding
    // and samples at or below it are not composited. 0 keeps every non-zero voxel.
    double min_voxel_opacity = 0;
    // VP_MAX_RAY_OPACITY: early ray termination threshold (vvis's default is 0.99).
    double max_ray_opacity = 0.99;
};

struct VolPackFrame {
    double shade_ms = 0;   // vpShadeTable (per view: the table depends on the viewpoint)
    double render_ms = 0;  // vpRenderClassifiedVolume (composite + warp)
    double total_ms() const { return shade_ms + render_ms; }
};

class VolPackPeer {
  public:
    // Builds the raw voxels and the classification tables from the scene; throws
    // std::runtime_error (with VolPack's message) when VolPack refuses them. Does not
    // classify yet: call classify().
    VolPackPeer(const Scene& scene, const VolPackOptions& options);
    ~VolPackPeer();
    VolPackPeer(const VolPackPeer&) = delete;
    VolPackPeer& operator=(const VolPackPeer&) = delete;

    // vpClassifyVolume: classification and the run-length encodings of all three axes;
    // returns its wall time in ms.
    double classify();
    // Changes VP_MIN_VOXEL_OPACITY; takes effect at the next classify().
    void set_min_voxel_opacity(double min_voxel_opacity);
    // Renders a view (orthographic) with 3 colour channels, or 1 (grey) where grey_ok().
    Image render(const View& view, int color_channels, VolPackFrame* frame);

    double rle_mb() const;      // the three run-length encodings (VP_VIEW_[XYZ]_SIZE)
    double prepare_ms() const;  // raw voxels (normal index, density, gradient bytes)
    int materials(int color_channels) const;
    bool grey_ok() const;            // every visible colour is grey: 1 channel is exact
    double stored_fraction() const;  // voxels whose opacity byte survives min_voxel_opacity
    // Empty, or what of the TF VolPack cannot represent exactly (printed by the bench).
    const std::string& warning() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace vvis::bench
