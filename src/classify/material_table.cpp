#include "classify/material_table.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace vvis {

MaterialTable::MaterialTable(const TransferFunction& tf, double sx, int density_bins,
                             int gradient_bins, double density_lo, double density_hi)
    : density_bins_(density_bins), gradient_bins_(gradient_bins), lo_(density_lo), hi_(density_hi) {
    VVIS_CHECK(density_bins >= 2 && gradient_bins >= 1 && sx > 0);
    VVIS_CHECK(density_lo >= 0 && density_hi <= 1 && density_hi > density_lo);
    const double scale = double(density_bins - 1) / (hi_ - lo_);
    scale_ = float(scale);
    offset_ = float(0.5 - lo_ * scale);
    cells_.resize(size_t(density_bins) * size_t(gradient_bins));
    needs_normals_ = tf.needs_normals();
    tbb::parallel_for(0, gradient_bins, [&](int j) {
        const double g = gradient_bins == 1 ? 0.5 : double(j) / double(gradient_bins - 1);
        for (int i = 0; i < density_bins; ++i)
            cells_[size_t(j) * size_t(density_bins) + size_t(i)] =
                tf.evaluate(bin_density(i), g, sx);
    });
}

static double narrowest_feature(const TransferFunction& tf) {
    double w = 1.0;
    for (const TfItem& item : tf.items) {
        if (!item.enabled) continue;
        if (const auto* b = std::get_if<BoxItem>(&item.shape)) {
            w = std::min(w, b->density.max - b->density.min);
        } else if (const auto* c = std::get_if<CurveItem>(&item.shape)) {
            for (size_t k = 1; k < c->points.size(); ++k) {
                const double span = c->points[k].density - c->points[k - 1].density;
                if (span > 0) w = std::min(w, span);
            }
        } else {
            const auto& t = std::get<TriangleItem>(item.shape);
            if (t.half_width > 0) w = std::min(w, 2 * t.half_width);
        }
    }
    return w;
}

int feature_density_bins(const TransferFunction& tf, const DensityDomain& domain, int max_bins) {
    const double span = domain.hi - domain.lo;
    if (!(span > 0)) return 256;
    // Eight bins across the finest feature (nearest-bin lookup errs by half a bin, so a ramp
    // is then within 1/16 of its height), as a part of the domain.
    const double w = narrowest_feature(tf) / span;
    int n = 256;
    while (n < max_bins && w * double(n - 1) < 8.0) n *= 2;
    return n;
}

int default_density_bins(const TransferFunction& tf, const DensityDomain& domain) {
    constexpr int64_t kMaxBins = 4096;
    const int64_t n = feature_density_bins(tf, domain, int(kMaxBins));
    const int64_t levels = domain.levels;
    if (levels >= 2 && levels <= kMaxBins && (default_gradient_bins(tf) == 1 || levels <= n))
        return int(levels);  // one bin per stored level: exact
    return int(n);
}

int default_gradient_bins(const TransferFunction& tf) {
    return tf.needs_gradient_length() ? 256 : 1;
}

}  // namespace vvis
