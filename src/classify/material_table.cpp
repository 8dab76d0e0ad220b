#include "classify/material_table.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace vvis {

MaterialTable::MaterialTable(const TransferFunction& tf, double sx, int density_bins,
                             int gradient_bins)
    : density_bins_(density_bins), gradient_bins_(gradient_bins) {
    VVIS_CHECK(density_bins >= 2 && gradient_bins >= 1 && sx > 0);
    cells_.resize(size_t(density_bins) * size_t(gradient_bins));
    needs_normals_ = tf.needs_normals();
    tbb::parallel_for(0, gradient_bins, [&](int j) {
        const double g = gradient_bins == 1 ? 0.5 : double(j) / double(gradient_bins - 1);
        for (int i = 0; i < density_bins; ++i) {
            const double d = double(i) / double(density_bins - 1);
            cells_[size_t(j) * size_t(density_bins) + size_t(i)] = tf.evaluate(d, g, sx);
        }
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

int default_density_bins(const TransferFunction& tf, int bits_per_voxel) {
    if (bits_per_voxel <= 8) return 256;
    const double w = narrowest_feature(tf);
    int n = 256;
    while (n < 4096 && w * double(n - 1) < 2.0) n *= 2;
    return n;
}

int default_gradient_bins(const TransferFunction& tf) {
    return tf.needs_gradient_length() ? 256 : 1;
}

}  // namespace vvis
