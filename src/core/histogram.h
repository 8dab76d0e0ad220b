// Density histograms (vvis manual 4.2, DESIGN.md section 3).
//
// 1D: counts of voxels per density bin over a density range [lo, hi], by default [0, 1];
//     bin b holds densities in [lo + b w, lo + (b+1) w), w = (hi - lo) / bins; densities
//     outside go to the first or last bin. NaN voxels have density 0, as everywhere else
//     in vvis. data_density_range gives the range of the data's own values, so that a
//     16-bit scan whose values use 0..2149 of 0..65535 fills the bins instead of nine of
//     256 (its bins hold whole numbers of stored levels: no comb of 8- and 9-level bins).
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
//   density_* are the density edges of the 2D histogram's range, as in 1D.
//   gradient_* are the cell's edges in gradient length (1/world unit): g_max * (c/n)^2.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/gradient.h"
#include "core/image.h"
#include "core/volume.h"

namespace vvis {

// The densities a histogram's bins span.
struct DensityRange {
    double lo = 0, hi = 1;
    double at(double fraction) const { return lo + fraction * (hi - lo); }
    double fraction(double density) const { return (density - lo) / (hi - lo); }
};

// [0, 1] for 8-bit and float data (float densities span the data's min..max already); for
// 16-bit data the stored values' min..max (of those the density map does not clamp), their
// edges half a level from the values, widened where that costs at most a quarter of the
// range so that each of `bins` bins holds the same whole number of levels.
DensityRange data_density_range(const Volume& vol, int bins);

struct Histogram1D {
    std::vector<int64_t> counts;  // one per bin
    int64_t total = 0;            // sum of counts = voxel count
    DensityRange range;           // the densities the bins span
    // Data units of density 0 and 1 (linear in between), for labels and CSV.
    double data_at_density0 = 0, data_at_density1 = 1;

    int bins() const { return int(counts.size()); }
    int64_t max_count() const;
    double density_low(int bin) const { return range.at(double(bin) / bins()); }
    double density_high(int bin) const { return range.at(double(bin + 1) / bins()); }
    double to_data_units(double density) const {
        return data_at_density0 + density * (data_at_density1 - data_at_density0);
    }
};

struct Histogram2D {
    int density_bins = 0, gradient_bins = 0;
    std::vector<int64_t> counts;  // index gradient_bin + gradient_bins * density_bin
    int64_t total = 0;
    float gradient_max = 0;  // the GradientField's max_length the x axis is normalised by
    DensityRange range;      // the densities the density bins span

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
    const double x = density * bins;
    if (!(x >= 0)) return 0;  // also NaN
    return x >= bins ? bins - 1 : int(x);
}
inline int density_bin(double density, const DensityRange& r, int bins) {
    return density_bin(r.fraction(density), bins);
}
// Bin of a gradient length on the sqrt axis; everything is bin 0 when g_max is 0.
int gradient_bin(double gradient_length, double gradient_max, int bins);

Histogram1D compute_histogram(const Volume& vol, int bins = 256, DensityRange range = {});
// gradients must have the volume's dims (from compute_gradients(vol)).
Histogram2D compute_histogram_2d(const Volume& vol, const GradientField& gradients,
                                 int density_bins = 256, int gradient_bins = 256,
                                 DensityRange range = {});

// Pictures; see the top of this file.
Grey8Image render_histogram(const Histogram1D& h, int width = 512, int height = 200,
                            bool log_scale = true);
Grey8Image render_histogram_2d(const Histogram2D& h);

void write_histogram_png(const Histogram1D& h, const std::string& path, bool log_scale = true);
void write_histogram_2d_png(const Histogram2D& h, const std::string& path);
void write_histogram_csv(const Histogram1D& h, const std::string& path);
void write_histogram_2d_csv(const Histogram2D& h, const std::string& path);

}  // namespace vvis
