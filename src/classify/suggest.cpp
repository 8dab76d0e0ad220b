#include "classify/suggest.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/progress.h"

namespace vvis {

double LaplacianHistogram::edge(int bin) const {
    const int bins = int(laplacian_sum.size());
    return value_min + (value_max - value_min) * double(bin) / double(bins);
}

LaplacianHistogram laplacian_histogram(const Volume& vol, int bins) {
    LaplacianHistogram h;
    h.value_min = vol.value_min();
    h.value_max = vol.value_max();
    h.laplacian_sum.assign(size_t(bins), 0.0);
    h.flux.assign(size_t(bins), 0.0);

    if (vol.empty() || !(h.value_max > h.value_min)) return h;
    const Dims d = vol.dims();
    const Spacing s = vol.spacing();
    const double range = h.value_max - h.value_min;
    std::vector<double> per_slice(size_t(bins) * size_t(d.z), 0.0);
    std::vector<double> grad_sum(size_t(bins) * size_t(d.z), 0.0);
    std::vector<double> grad_count(size_t(bins) * size_t(d.z), 0.0);
    visit_voxels(vol, [&](const auto* v) {
        const auto at = [&](int64_t i, int64_t j, int64_t k) {
            i = std::clamp<int64_t>(i, 0, d.x - 1);
            j = std::clamp<int64_t>(j, 0, d.y - 1);
            k = std::clamp<int64_t>(k, 0, d.z - 1);
            const double x = double(v[size_t(i + d.x * (j + d.y * k))]);
            return std::isfinite(x) ? x : h.value_min;
        };
        // Repeated central differences: d2f/dx2 = (f(x+2h) - 2 f(x) + f(x-2h)) / (2h)^2.
        const double wx = 1.0 / (4 * s.x * s.x), wy = 1.0 / (4 * s.y * s.y),
                     wz = 1.0 / (4 * s.z * s.z);
        // One voxel's terms; f(di, dj, dk) reads the neighbour at that offset.
        const auto add = [&](double* hist, double* gsum, double* gcount, const auto& f) {
            const double c = f(0, 0, 0);
            const double lap = wx * (f(2, 0, 0) - 2 * c + f(-2, 0, 0)) +
                               wy * (f(0, 2, 0) - 2 * c + f(0, -2, 0)) +
                               (d.z > 1 ? wz * (f(0, 0, 2) - 2 * c + f(0, 0, -2)) : 0.0);
            int b = int((c - h.value_min) / range * bins);
            b = std::clamp(b, 0, bins - 1);
            hist[b] += lap / range;  // in density units
            const double gx = (f(1, 0, 0) - f(-1, 0, 0)) / (2 * s.x);
            const double gy = (f(0, 1, 0) - f(0, -1, 0)) / (2 * s.y);
            const double gz = d.z > 1 ? (f(0, 0, 1) - f(0, 0, -1)) / (2 * s.z) : 0;
            gsum[b] += std::sqrt(gx * gx + gy * gy + gz * gz) / range;
            gcount[b] += 1;
        };
        const int64_t sy = d.x, sz = d.x * d.y;
        Progress progress("isovalues", vol.voxel_count());
        tbb::parallel_for(int64_t(0), d.z, [&](int64_t k) {
            double* hist = per_slice.data() + size_t(k) * size_t(bins);
            double* gsum = grad_sum.data() + size_t(k) * size_t(bins);
            double* gcount = grad_count.data() + size_t(k) * size_t(bins);
            const bool k_inside = d.z == 1 || (k >= 2 && k + 2 < d.z);
            for (int64_t j = 0; j < d.y; ++j) {
                // Rows two voxels from every face read their neighbours directly (the same
                // values and arithmetic as the clamped reads: the result is unchanged, four
                // times faster); the others clamp at the faces.
                const bool row_inside = k_inside && j >= 2 && j + 2 < d.y;
                const int64_t i_lo = row_inside ? std::min<int64_t>(2, d.x) : d.x;
                const int64_t i_hi = row_inside ? std::max<int64_t>(i_lo, d.x - 2) : d.x;
                for (int64_t i = 0; i < i_lo; ++i)
                    add(hist, gsum, gcount,
                        [&](int di, int dj, int dk) { return at(i + di, j + dj, k + dk); });
                const auto* row = v + size_t(d.x * (j + d.y * k));
                for (int64_t i = i_lo; i < i_hi; ++i) {
                    const auto* p = row + i;
                    add(hist, gsum, gcount, [&](int di, int dj, int dk) {
                        const double x = double(p[di + dj * sy + dk * sz]);
                        return std::isfinite(x) ? x : h.value_min;
                    });
                }
                for (int64_t i = std::max(i_lo, i_hi); i < d.x; ++i)
                    add(hist, gsum, gcount,
                        [&](int di, int dj, int dk) { return at(i + di, j + dj, k + dk); });
            }
            progress.advance(sz);
        });
        progress.finish();
    });
    h.mean_gradient.assign(size_t(bins), 0.0);
    std::vector<double> counts(size_t(bins), 0.0);
    for (int64_t k = 0; k < d.z; ++k) {
        for (int b = 0; b < bins; ++b) {
            h.laplacian_sum[size_t(b)] += per_slice[size_t(k) * size_t(bins) + size_t(b)];
            h.mean_gradient[size_t(b)] += grad_sum[size_t(k) * size_t(bins) + size_t(b)];
            counts[size_t(b)] += grad_count[size_t(k) * size_t(bins) + size_t(b)];
        }
    }
    for (int b = 0; b < bins; ++b)
        if (counts[size_t(b)] > 0) h.mean_gradient[size_t(b)] /= counts[size_t(b)];
    double cumulative = 0;
    for (int b = bins - 1; b >= 0; --b) {
        cumulative += h.laplacian_sum[size_t(b)];
        h.flux[size_t(b)] = -cumulative;  // flux through the surface at the lower edge of b
    }
    return h;
}

// The mean gradient length per bin peaks where a boundary is steepest. Near a flux maximum
// it is flat and, for integer data, noisy; the centroid of the bins within 10 % of its peak
// is a stable estimate of the boundary centre.
static double refine_threshold(const LaplacianHistogram& h, int b, int window) {
    const int bins = int(h.flux.size());
    const int lo = std::max(0, b - window), hi = std::min(bins - 1, b + window);
    int peak = -1;
    for (int n = lo; n <= hi; ++n)
        if (peak < 0 || h.mean_gradient[size_t(n)] > h.mean_gradient[size_t(peak)]) peak = n;
    const double top = h.mean_gradient[size_t(peak)];
    if (!(top > 0)) return h.edge(b);
    double sum = 0, weight = 0;
    const auto visit = [&](int n) {  // false once the run ends
        const double m = h.mean_gradient[size_t(n)];
        if (m == 0) return true;  // an empty bin: skip, do not end the run
        if (m < 0.9 * top) return false;
        sum += m * 0.5 * (h.edge(n) + h.edge(n + 1));
        weight += m;
        return true;
    };
    for (int n = peak; n >= lo && visit(n); --n) {
    }
    for (int n = peak + 1; n <= hi && visit(n); ++n) {
    }
    return weight > 0 ? sum / weight : h.edge(b);
}

std::vector<IsovalueSuggestion> suggest_isovalues(const Volume& vol, int count, int bins) {
    const LaplacianHistogram h = laplacian_histogram(vol, bins);
    std::vector<int> order;
    const int window = std::max(1, bins / 32);
    for (int b = 1; b < bins; ++b) {
        const double f = h.flux[size_t(b)];
        if (!(f > 0)) continue;
        bool is_max = true;
        for (int o = -window; o <= window && is_max; ++o) {
            const int n = b + o;
            if (o == 0 || n < 1 || n >= bins) continue;
            // Ties go to the lower bin so a plateau yields one maximum.
            is_max = o < 0 ? f > h.flux[size_t(n)] : f >= h.flux[size_t(n)];
        }
        if (is_max) order.push_back(b);
    }
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return h.flux[size_t(a)] > h.flux[size_t(b)]; });
    std::vector<IsovalueSuggestion> out;
    const double best = order.empty() ? 1.0 : h.flux[size_t(order.front())];
    const double bin_width = h.edge(1) - h.edge(0);
    for (int b : order) {
        if (int(out.size()) >= count) break;
        const double score = h.flux[size_t(b)];
        const double refined = refine_threshold(h, b, std::max(2, bins / 8));
        // Two maxima refined onto the same boundary are one suggestion (the better one).
        bool seen = false;
        for (const IsovalueSuggestion& o : out)
            seen = seen || std::fabs(o.stored - refined) < bin_width;
        if (seen) continue;
        IsovalueSuggestion s;
        s.stored = refined;
        s.data = vol.to_data_units(s.stored);
        s.density = std::clamp(s.stored * vol.density_scale() + vol.density_offset(), 0.0, 1.0);
        s.score = score / best;
        out.push_back(s);
    }
    return out;
}

TransferFunction transfer_function_from_suggestions(const std::vector<IsovalueSuggestion>& s) {
    static const Rgb palette[] = {{0.95f, 0.85f, 0.75f}, {0.85f, 0.3f, 0.25f},
                                  {0.35f, 0.55f, 0.95f}, {0.4f, 0.85f, 0.4f},
                                  {0.95f, 0.8f, 0.2f},   {0.7f, 0.4f, 0.9f}};
    std::vector<IsovalueSuggestion> sorted = s;
    std::sort(sorted.begin(), sorted.end(),
              [](const IsovalueSuggestion& a, const IsovalueSuggestion& b) {
                  return a.density < b.density;
              });
    TransferFunction tf;
    const double half = 0.02;
    for (size_t i = 0; i < sorted.size(); ++i) {
        const double d = sorted[i].density;
        const double opacity =
            sorted.size() == 1 ? 0.3 : 0.05 + 0.55 * double(i) / double(sorted.size() - 1);
        const Rgb c = palette[i % 6];
        TfItem item;
        char name[64];
        std::snprintf(name, sizeof name, "isovalue %.6g", sorted[i].data);
        item.description = name;
        CurveItem curve;
        curve.points = {
            {std::max(0.0, d - half), c, 0.0}, {d, c, opacity}, {std::min(1.0, d + half), c, 0.0}};
        curve.shading = {0.2, 0.7, 0.3, 20};
        item.shape = curve;
        tf.items.push_back(item);
    }
    return tf;
}

TransferFunction automatic_transfer_function(const Volume& vol) {
    return transfer_function_from_suggestions(suggest_isovalues(vol, 3));
}

}  // namespace vvis
