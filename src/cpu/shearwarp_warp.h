// Internals of the shear-warp renderer shared by its translation units (shearwarp.h): the
// view factorisation and the warp of the intermediate image onto the final image.
#pragma once

#include <vector>

#include "core/image.h"
#include "cpu/camera.h"

namespace vvis {

// Intermediate pixel (x, y) is the ray through (X, Y) = (x, y) / scale on the intermediate
// plane; it meets slice w at u = X - tu + su * w, v = Y - tv + sv * w (voxel units).
struct SwFactor {
    int axis = 2, axis_u = 0, axis_v = 1;
    double su = 0, sv = 0, tu = 0, tv = 0;
    bool increasing = true;  // front-to-back order runs w = 0, 1, ...
    double delta = 1;        // world distance between consecutive slices along a ray
    int scale = 1;
    int width = 0, height = 0;
};

// The footprint of the box [0, box_max] on the image of an orthographic camera: per image
// row the pixels whose rays meet the box, [*first, *last] (empty when *first > *last),
// computed analytically from the box's projected corners (the footprint is their convex
// hull, so each row meets it in one interval). Pixels within a hair of the hull's edge are
// decided by clip_to_box, so a row's span is exactly the pixels px for which
// clip_to_box(camera.ray(px, py)) holds, without a ray per pixel.
class SwFootprint {
  public:
    SwFootprint(const Camera& camera, const double box_max[3]);
    void row(int py, int* first, int* last) const;

  private:
    bool hits(int px, int py) const;
    // Lowest and highest x where the line y meets the hull; false when it misses.
    bool interval(double y, double* lo, double* hi) const;
    const Camera* camera_;
    const double* box_max_;
    double cx_[8], cy_[8];  // projected corners, pixel units
};

// Warps the intermediate image (RGBA float, f.width x f.height, premultiplied) onto image
// with bilinear filtering. cover[4y], cover[4y+1]: the intermediate pixels of row y whose
// rays meet the volume; taps outside are left out and the weights renormalised, so the
// silhouette stays sharp. cover[4y+2], cover[4y+3]: an interval of row y outside which every
// pixel is exactly 0 (the warp writes 0 where all four taps lie outside the box of these
// intervals, without reading them). A pixel whose ray misses the box of voxel centres is written
// empty (as in the ray casters). Every pixel of image is written, so it may come uninitialised.
// Parallel over output rows; the result does not depend on the thread count.
void sw_warp(const SwFactor& f, const Camera& camera, const double box_max[3],
             const double spacing[3], const float* inter, const std::vector<int>& cover,
             Image* image);

}  // namespace vvis
