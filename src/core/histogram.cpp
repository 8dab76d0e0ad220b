#include "core/histogram.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/io/io_util.h"
#include "core/progress.h"

namespace vvis {

namespace {

using Counts = std::vector<int64_t>;

// Runs body(voxels, begin, end, counts) over z-slabs in parallel, each thread into its own
// counts, and returns their sum (exact, so independent of the thread count).
template <class Body>
Counts accumulate(const Volume& vol, size_t cells, const char* label, Body&& body) {
    tbb::enumerable_thread_specific<Counts> local(Counts(cells, 0));
    const Dims n = vol.dims();
    Progress progress(label, vol.voxel_count());
    visit_voxels(vol, [&](const auto* voxels) {
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, n.z, 1),
                          [&](const tbb::blocked_range<int64_t>& r) {
                              Counts& counts = local.local();
                              const size_t begin = vol.index(0, 0, r.begin());
                              const size_t end = begin + size_t(n.x * n.y) * r.size();
                              body(voxels, begin, end, counts);
                              progress.advance(n.x * n.y * int64_t(r.size()));
                          });
    });
    progress.finish();
    Counts total(cells, 0);
    local.combine_each([&](const Counts& c) {
        for (size_t i = 0; i < cells; ++i) total[i] += c[i];
    });
    return total;
}

// density_bin(d, range, bins) with one multiplication per voxel.
struct BinOf {
    double lo, per_density;
    int bins;
    BinOf(const DensityRange& r, int n) : lo(r.lo), per_density(n / (r.hi - r.lo)), bins(n) {}
    int operator()(double density) const {
        const double x = (density - lo) * per_density;
        if (!(x >= 0)) return 0;
        return x >= bins ? bins - 1 : int(x);
    }
};

int64_t max_of(const Counts& counts) {
    return counts.empty() ? 0 : *std::max_element(counts.begin(), counts.end());
}

// Darkness of a count on the log scale: 0 for an empty cell, 1 for the fullest.
double log_fraction(int64_t count, int64_t max_count) {
    if (count <= 0 || max_count <= 0) return 0;
    return std::log1p(double(count)) / std::log1p(double(max_count));
}

void check_written(std::FILE* f, const std::string& path) {
    if (std::ferror(f)) throw InputError(path, "output", "write error");
}

}  // namespace

int64_t Histogram1D::max_count() const {
    return max_of(counts);
}
int64_t Histogram2D::max_count() const {
    return max_of(counts);
}

int gradient_bin(double gradient_length, double gradient_max, int bins) {
    if (!(gradient_max > 0) || !(gradient_length > 0)) return 0;  // also NaN
    const int b = int(std::sqrt(gradient_length / gradient_max) * bins);
    return b >= bins ? bins - 1 : b;
}

DensityRange data_density_range(const Volume& vol, int bins) {
    DensityRange r;
    if (vol.type() != VoxelType::UInt16 && vol.type() != VoxelType::Int16) return r;
    const double scale = vol.density_scale(), offset = vol.density_offset();
    if (!(scale > 0) || bins < 1) return r;
    // The stored values that map into [0, 1] (a 12-bit scan's stray 60000 is density 1).
    const double vmin = std::max(vol.value_min(), vol.density_low()),
                 vmax = std::min(vol.value_max(), vol.density_high());
    if (!(vmax > vmin)) return r;
    const double levels = std::round(vmax - vmin) + 1;
    r.lo = (vmin - 0.5) * scale + offset;
    // Whole levels per bin where that widens the range by at most a quarter; else (fewer
    // levels than bins, or a little more) the range of the levels themselves: with at most
    // as many levels as bins each level then has a bin of its own.
    const double per_bin = std::ceil(levels / bins);
    r.hi = r.lo + (per_bin * bins <= 1.25 * levels ? per_bin * bins : levels) * scale;
    return r;
}

Histogram1D compute_histogram(const Volume& vol, int bins, DensityRange range) {
    VVIS_CHECK(bins >= 1);
    VVIS_CHECK(range.hi > range.lo);
    Histogram1D h;
    h.range = range;
    h.data_at_density0 = vol.to_data_units(vol.density_low());
    h.data_at_density1 = vol.to_data_units(vol.density_high());
    if (vol.empty()) {
        h.counts.assign(size_t(bins), 0);
        return h;
    }
    const double scale = vol.density_scale(), offset = vol.density_offset();
    const BinOf bin_of(range, bins);
    h.counts = accumulate(vol, size_t(bins), "histogram",
                          [&](const auto* voxels, size_t begin, size_t end, Counts& counts) {
                              for (size_t v = begin; v < end; ++v)
                                  ++counts[size_t(bin_of(density_of(voxels[v], scale, offset)))];
                          });
    h.total = vol.voxel_count();
    return h;
}

Histogram2D compute_histogram_2d(const Volume& vol, const GradientField& gradients,
                                 int density_bins, int gradient_bins, DensityRange range) {
    VVIS_CHECK(density_bins >= 1 && gradient_bins >= 1);
    VVIS_CHECK(range.hi > range.lo);
    VVIS_CHECK_EQ(gradients.count(), size_t(vol.voxel_count()));
    Histogram2D h;
    h.range = range;
    h.density_bins = density_bins;
    h.gradient_bins = gradient_bins;
    h.gradient_max = gradients.max_length;
    const size_t cells = size_t(density_bins) * size_t(gradient_bins);
    if (vol.empty()) {
        h.counts.assign(cells, 0);
        return h;
    }
    const double scale = vol.density_scale(), offset = vol.density_offset();
    const double g_max = gradients.max_length;
    const BinOf bin_of(range, density_bins);
    h.counts = accumulate(vol, cells, "2D histogram",
                          [&](const auto* voxels, size_t begin, size_t end, Counts& counts) {
                              for (size_t v = begin; v < end; ++v) {
                                  const int d = bin_of(density_of(voxels[v], scale, offset));
                                  const int g =
                                      gradient_bin(gradients.length_at(v), g_max, gradient_bins);
                                  ++counts[size_t(g) + size_t(gradient_bins) * size_t(d)];
                              }
                          });
    h.total = vol.voxel_count();
    return h;
}

Grey8Image render_histogram(const Histogram1D& h, int width, int height, bool log_scale) {
    VVIS_CHECK(width >= 1 && height >= 1 && h.bins() >= 1);
    Grey8Image img(width, height, 255);
    const int64_t max_count = h.max_count();
    const int64_t bins = h.bins();
    for (int x = 0; x < width; ++x) {
        // Column x shows the fullest of the bins it covers.
        const int64_t b0 = int64_t(x) * bins / width;
        const int64_t b1 = std::max(b0 + 1, int64_t(x + 1) * bins / width);
        int64_t count = 0;
        for (int64_t b = b0; b < b1 && b < bins; ++b) count = std::max(count, h.counts[size_t(b)]);
        if (count == 0) continue;
        const double f =
            log_scale ? log_fraction(count, max_count) : double(count) / double(max_count);
        const int bar = std::clamp(int(std::lround(f * height)), 1, height);  // visible if > 0
        for (int y = height - bar; y < height; ++y) img.at(x, y) = 0;
    }
    return img;
}

Grey8Image render_histogram_2d(const Histogram2D& h) {
    VVIS_CHECK(h.density_bins >= 1 && h.gradient_bins >= 1);
    Grey8Image img(h.gradient_bins, h.density_bins, 255);
    const int64_t max_count = h.max_count();
    for (int d = 0; d < h.density_bins; ++d) {
        const int y = h.density_bins - 1 - d;  // origin at the lower left
        for (int g = 0; g < h.gradient_bins; ++g) {
            const double darkness = log_fraction(h.count(d, g), max_count);
            img.at(g, y) = uint8_t(std::lround(255.0 * (1.0 - darkness)));
        }
    }
    return img;
}

void write_histogram_png(const Histogram1D& h, const std::string& path, bool log_scale) {
    write_png_grey8(render_histogram(h, 512, 200, log_scale), path);
}

void write_histogram_2d_png(const Histogram2D& h, const std::string& path) {
    write_png_grey8(render_histogram_2d(h), path);
}

void write_histogram_csv(const Histogram1D& h, const std::string& path) {
    io::write_file_atomic(path, [&](std::FILE* f) {
        std::fprintf(f, "bin,density_low,density_high,data_low,data_high,count\n");
        for (int b = 0; b < h.bins(); ++b) {
            const double lo = h.density_low(b), hi = h.density_high(b);
            std::fprintf(f, "%d,%.9g,%.9g,%.9g,%.9g,%lld\n", b, lo, hi, h.to_data_units(lo),
                         h.to_data_units(hi), static_cast<long long>(h.counts[size_t(b)]));
        }
        check_written(f, path);
    });
}

void write_histogram_2d_csv(const Histogram2D& h, const std::string& path) {
    io::write_file_atomic(path, [&](std::FILE* f) {
        std::fprintf(f,
                     "density_bin,gradient_bin,density_low,density_high,gradient_low,"
                     "gradient_high,count\n");
        for (int d = 0; d < h.density_bins; ++d) {
            for (int g = 0; g < h.gradient_bins; ++g) {
                const int64_t c = h.count(d, g);
                if (c == 0) continue;
                std::fprintf(f, "%d,%d,%.9g,%.9g,%.9g,%.9g,%lld\n", d, g,
                             h.range.at(double(d) / h.density_bins),
                             h.range.at(double(d + 1) / h.density_bins), h.gradient_edge(g),
                             h.gradient_edge(g + 1), static_cast<long long>(c));
            }
        }
        check_written(f, path);
    });
}

}  // namespace vvis
