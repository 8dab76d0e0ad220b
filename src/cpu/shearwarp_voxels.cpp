// The shear-warp renderer's voxel field (shearwarp_rle.h, SwVoxels): the volume's voxels as
// quantised samples, made once per volume and gradients, and for 8- and 16-bit data an
// x-major copy of the stored values; and from it the bin field (SwBins), once per table size.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <type_traits>

#include "core/cpu_dispatch.h"
#include "core/progress.h"
#include "cpu/shearwarp_quantise.h"
#include "cpu/shearwarp_rle.h"

namespace vvis {

namespace {

using sw_quantise::density_lut;
using sw_quantise::DensityLut;
using sw_quantise::Quantiser;

// The voxel field's samples [b, e) (compiled for x86-64-v3 and the baseline).
template <class T>
VVIS_CPU_CLONES __attribute__((flatten)) void quantise_voxels(const Quantiser<T>& quantiser,
                                                              size_t b, size_t e, SwSample* out) {
    for (size_t i = b; i != e; ++i) out[i] = quantiser.at(i);
}

// The bin field's voxels [b, e): as pass 1 of an encoding's build bins them from the voxel
// field (gather_rows, shearwarp_rle.cpp): the density bin through the LUT for 8- and 16-bit
// data, else from the quantised density; the gradient bin from the quantised gradient.
template <class T>
VVIS_CPU_CLONES __attribute__((flatten)) void bin_voxels(const MaterialTable& table,
                                                         const DensityLut& lut, const T* voxels,
                                                         const SwSample* samples, size_t b,
                                                         size_t e, uint16_t* out) {
    for (size_t i = b; i != e; ++i) {
        out[2 * i] = sw_quantise::density_bin_of(table, lut, voxels[i], samples[i]);
        out[2 * i + 1] = sw_quantise::gradient_bin_of(table, samples[i]);
    }
}

}  // namespace

SwBins build_shearwarp_bins(const Volume& volume, const SwVoxels& field,
                            const MaterialTable& table) {
    const auto start = std::chrono::steady_clock::now();
    SwBins bins;
    bins.density_bins = table.density_bins();
    bins.gradient_bins = table.gradient_bins();
    const size_t n = size_t(volume.dims().count());
    if (field.samples.size() != n) return bins;  // not this volume's: empty, never used
    bins.bins.resize(2 * n);
    visit_voxels(volume, [&](const auto* voxels) {
        using T = std::remove_cv_t<std::remove_pointer_t<decltype(voxels)>>;
        const DensityLut lut = density_lut<T>(volume, &table);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, size_t(1) << 16),
                          [&](const tbb::blocked_range<size_t>& r) {
                              bin_voxels(table, lut, voxels, field.samples.data(), r.begin(),
                                         r.end(), bins.bins.data());
                          });
    });
    bins.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return bins;
}

SwVoxels build_shearwarp_voxels(const Volume& volume, const GradientField* gradients) {
    const auto start = std::chrono::steady_clock::now();
    SwVoxels field;
    field.samples.resize(size_t(volume.dims().count()));
    visit_voxels(volume, [&](const auto* voxels) {
        using T = std::remove_cv_t<std::remove_pointer_t<decltype(voxels)>>;
        const DensityLut lut = density_lut<T>(volume, nullptr);
        const Quantiser<T> quantiser(volume, gradients, voxels, lut);
        SwSample* out = field.samples.data();
        Progress progress("shear-warp voxels", volume.dims().count());
        tbb::parallel_for(tbb::blocked_range<size_t>(0, field.samples.size(), size_t(1) << 16),
                          [&](const tbb::blocked_range<size_t>& r) {
                              quantise_voxels(quantiser, r.begin(), r.end(), out);
                              progress.advance(int64_t(r.size()));
                          });
        progress.finish();
        if constexpr (std::is_integral_v<T> && sizeof(T) <= 2) {
            // x_major[y + ny (z + nz x)] = voxel (x, y, z), in 32 x 32 tiles of each z plane.
            const Dims d = volume.dims();
            field.x_major.resize(size_t(d.count()) * sizeof(T));
            T* xm = reinterpret_cast<T*>(field.x_major.data());
            constexpr int64_t kTile = 32;
            tbb::parallel_for(tbb::blocked_range<int64_t>(0, d.z), [&](const auto& r) {
                for (int64_t z = r.begin(); z != r.end(); ++z)
                    for (int64_t y0 = 0; y0 < d.y; y0 += kTile)
                        for (int64_t x0 = 0; x0 < d.x; x0 += kTile) {
                            const int64_t y1 = std::min(y0 + kTile, d.y);
                            const int64_t x1 = std::min(x0 + kTile, d.x);
                            for (int64_t x = x0; x < x1; ++x) {
                                T* o = xm + size_t(d.y * (z + d.z * x));
                                const T* in = voxels + size_t(x + d.x * d.y * z);
                                for (int64_t y = y0; y < y1; ++y) o[y] = in[size_t(y * d.x)];
                            }
                        }
            });
        }
    });
    field.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return field;
}

}  // namespace vvis
