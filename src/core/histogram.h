// Density histograms (vvis manual 4.2, DESIGN.md section 3).
//
// 1D: counts of voxels per density bin over [0, 1]; bin b holds densities in
//     [b/bins, (b+1)/bins), density 1 in the last bin. NaN voxels have density 0 (bin 0),
//     as everywhere else in vvis.
// 2D: density (y axis, linear) against gradient length (x axis, through a square root:
//     x = sqrt(g / g_max), manual 4.2.1); gradient bin c holds x in [c/n, (c+1)/n).
// Counts are 64-bit and accumulated per thread, then summed: integer sums do not depend on
// the order, so the result is the same for any thread count. Counts sum to the voxel count.
//
// Pictures (write_*_png): the 2D histogram as in the manual — origin at the lower left, one
// pixel per cell, grey = 255 * (1 - log(1 + count) / log(1 + max count)): white for an
// empty cell, black for the fullest. The 1D histogram as a bar plot (black bars on white),
// bar height linear in the count or, by default, in log(1 + count).
//
// CSV (write_*_csv): 1D, one row per bin, all bins:
//     bin,density_low,density_high,data_low,data_high,count
//   data_* are the bin edges in data units (Volume::to_data_units of the stored values that
//   map to the density edges). 2D, only the non-zero cells (a 256x256 grid is mostly empty):
//     density_bin,gradient_bin,density_low,density_high,gradient_low,gradient_high,count
//   gradient_* are the cell's edges in gradient length (1/world unit): g_max * (c/n)^2.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/gradient.h"
#include "core/image.h"
#include "core/volume.h"

namespace vvis {

struct Histogram1D {
    std::vector<int64_t> counts;  // one per bin
    int64_t total = 0;            // sum of counts = voxel count
    // Data units of density 0 and 1 (linear in between), for labels and CSV.
    double data_at_density0 = 0, data_at_density1 = 1;

    int bins() const { return int(counts.size()); }
    int64_t max_count() const;
    double density_low(int bin) const { return double(bin) / bins(); }
    double density_high(int bin) const { return double(bin + 1) / bins(); }
    double to_data_units(double density) const {
        return data_at_density0 + density * (data_at_density1 - data_at_density0);
    }
};

struct Histogram2D {
    int density_bins = 0, gradient_bins = 0;
    std::vector<int64_t> counts;  // index gradient_bin + gradient_bins * density_bin
    int64_t total = 0;
    float gradient_max = 0;  // the GradientField's max_length the x axis is normalised by

    int64_t count(int density_bin, int gradient_bin) const {
        return counts[size_t(gradient_bin) + size_t(gradient_bins) * size_t(density_bin)];
    }
    int64_t max_count() const;
    // Gradient length at the lower edge of gradient bin c (c == gradient_bins: g_max).
    double gradient_edge(int c) const {
        const double x = double(c) / gradient_bins;
        return double(gradient_max) * x * x;
    }
};

// Bin of a density in [0, 1] (values outside are clamped).
inline int density_bin(double density, int bins) {
    const int b = int(density * bins);
    return b < 0 ? 0 : (b >= bins ? bins - 1 : b);
}
// Bin of a gradient length on the sqrt axis; everything is bin 0 when g_max is 0.
int gradient_bin(double gradient_length, double gradient_max, int bins);

Histogram1D compute_histogram(const Volume& vol, int bins = 256);
// gradients must have the volume's dims (from compute_gradients(vol)).
Histogram2D compute_histogram_2d(const Volume& vol, const GradientField& gradients,
                                 int density_bins = 256, int gradient_bins = 256);

// Pictures; see the top of this file.
Grey8Image render_histogram(const Histogram1D& h, int width = 512, int height = 200,
                            bool log_scale = true);
Grey8Image render_histogram_2d(const Histogram2D& h);

void write_histogram_png(const Histogram1D& h, const std::string& path, bool log_scale = true);
void write_histogram_2d_png(const Histogram2D& h, const std::string& path);
void write_histogram_csv(const Histogram1D& h, const std::string& path);
void write_histogram_2d_csv(const Histogram2D& h, const std::string& path);

}  // namespace vvis
