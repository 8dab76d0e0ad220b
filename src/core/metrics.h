// Image error metrics (DESIGN.md section 6): RMSE, PSNR (peak 1) and max abs error over the
// RGB channels of two images of equal size.
//
// The compared values are the premultiplied RGB stored in Image (the image composited over
// black, as shown), clamped to [0, 1]; alpha is not compared. A NaN in either image makes
// the metrics NaN, so a broken render is never mistaken for a good one.
#pragma once

#include "core/image.h"

namespace vvis {

struct ImageError {
    double rmse = 0;
    double psnr = 0;  // 10 log10(1 / MSE); +infinity for identical images
    double max_abs = 0;
};

// Throws InputError (field "size") when the sizes differ.
ImageError compare_images(const Image& a, const Image& b);
double rmse(const Image& a, const Image& b);
double psnr(const Image& a, const Image& b);
double max_abs_error(const Image& a, const Image& b);

}  // namespace vvis
