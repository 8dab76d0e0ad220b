#include "core/metrics.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace vvis {

namespace {
double clamp01(float v) {
    if (v != v) return std::numeric_limits<double>::quiet_NaN();
    return v < 0 ? 0.0 : (v > 1 ? 1.0 : double(v));
}
}  // namespace

ImageError compare_images(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height)
        throw InputError("", "size",
                         "images differ in size: " + std::to_string(a.width) + "x" +
                             std::to_string(a.height) + " vs " + std::to_string(b.width) + "x" +
                             std::to_string(b.height));
    ImageError e;
    const size_t n = a.pixel_count();
    if (n == 0) return {0, std::numeric_limits<double>::infinity(), 0};
    double sum = 0, max_abs = 0;
    bool has_nan = false;
    for (size_t p = 0; p < n; ++p) {
        for (int c = 0; c < 3; ++c) {
            const double d = clamp01(a.rgba[4 * p + c]) - clamp01(b.rgba[4 * p + c]);
            if (d != d) has_nan = true;
            sum += d * d;
            max_abs = std::fmax(max_abs, std::fabs(d));
        }
    }
    const double mse = sum / double(3 * n);
    if (has_nan) {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        return {nan, nan, nan};
    }
    e.rmse = std::sqrt(mse);
    e.psnr = mse > 0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
    e.max_abs = max_abs;
    return e;
}

double rmse(const Image& a, const Image& b) {
    return compare_images(a, b).rmse;
}
double psnr(const Image& a, const Image& b) {
    return compare_images(a, b).psnr;
}
double max_abs_error(const Image& a, const Image& b) {
    return compare_images(a, b).max_abs;
}

}  // namespace vvis
