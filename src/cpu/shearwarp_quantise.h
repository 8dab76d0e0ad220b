// Internals of the shear-warp renderer's run-length encodings (shearwarp_rle.h), shared by
// shearwarp_rle.cpp and shearwarp_voxels.cpp: how voxels become the quantised samples that
// the voxel field and the encodings store.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "classify/material_table.h"
#include "core/gradient.h"
#include "core/volume.h"
#include "cpu/shearwarp_rle.h"

namespace vvis {
namespace sw_quantise {

// lround for |q| < 2^31 without the libm call (half away from zero).
inline int round_away(double q) {
    return q >= 0 ? int(q + 0.5) : -int(0.5 - q);
}

// The quantised gradient of a voxel: g / max length * 32767, rounded half away from zero
// as round_away, without its branch (q - 0.5 is exactly -(0.5 - q), and a truncation of a
// negation is the negation of the truncation): the gradients' signs are random, and the
// branch was mispredicted about every other component (this and the clones: voxel field of
// the bundled sample 22.9 -> 4.7 ms).
inline void quantise_gradient(const float3& g, double inv_gmax, SwSample* s) {
    const double q[3] = {g.x * inv_gmax, g.y * inv_gmax, g.z * inv_gmax};
    for (int a = 0; a < 3; ++a) {
        const double c = std::clamp(q[a], -32767.0, 32767.0);
        s->g[a] = int16_t(int(c + std::copysign(0.5, c)));
    }
}

// The material-table gradient bin of a quantised sample (its gradient g / max * 32767): the
// one definition for planning the runs (shearwarp_rle.cpp) and for the bin field (SwBins),
// as density_bin_of (below) is for the density bin.
inline uint16_t gradient_bin_of(const MaterialTable& table, const SwSample& s) {
    const float gx = s.g[0], gy = s.g[1], gz = s.g[2];
    const float length = std::sqrt(gx * gx + gy * gy + gz * gz) * (1.0f / 32767.0f);
    return uint16_t(table.gradient_bin(length));
}

// Per stored value of 8- and 16-bit data: the quantised density and its density bin, so
// each voxel costs one lookup (the same values as computing them per voxel).
struct DensityLut {
    std::vector<uint16_t> density, bin;
};

template <class T>
size_t lut_key(T value) {
    if constexpr (std::is_integral_v<T>)
        return size_t(std::make_unsigned_t<T>(value));
    else
        return 0;
}

// The material-table density bin of a voxel (its stored value) and its quantised sample s:
// through the LUT where it has bins (8- and 16-bit data, density_lut with the table), else
// from the quantised density. With gradient_bin_of, the planning's and the bin field's one
// definition.
template <class T>
inline uint16_t density_bin_of(const MaterialTable& table, const DensityLut& lut, T voxel,
                               const SwSample& s) {
    return !lut.bin.empty() ? lut.bin[lut_key(voxel)]
                            : uint16_t(table.density_bin(float(s.density) * (1.0f / 65535.0f)));
}

template <class T>
DensityLut density_lut(const Volume& volume, const MaterialTable* table) {
    DensityLut lut;
    if constexpr (std::is_integral_v<T> && sizeof(T) <= 2) {
        const size_t n = size_t(1) << (8 * sizeof(T));
        lut.density.resize(n);
        if (table) lut.bin.resize(n);
        const double scale = volume.density_scale(), offset = volume.density_offset();
        for (size_t k = 0; k < n; ++k) {
            const T value = T(std::is_signed_v<T> ? int64_t(k) - int64_t(n / 2) : int64_t(k));
            const size_t at = size_t(std::make_unsigned_t<T>(value));
            const double density = density_of(value, scale, offset);
            lut.density[at] = uint16_t(std::lround(density * 65535.0));
            if (table)
                lut.bin[at] =
                    uint16_t(table->density_bin(float(lut.density[at]) * (1.0f / 65535.0f)));
        }
    }
    return lut;
}

// Quantised samples of the voxels, as the encodings store them: density round(density *
// 65535) (through the LUT for 8- and 16-bit data), gradient as quantise_gradient (0 without
// gradients). One definition for the voxel field and for encodings built without it.
template <class T>
struct Quantiser {
    const T* voxels = nullptr;
    const DensityLut* lut = nullptr;
    double scale = 1, offset = 0;
    const GradientField* gradient = nullptr;  // null: no gradients
    double inv_gmax = 0;                      // 32767 / max gradient length
    Quantiser(const Volume& volume, const GradientField* gradients, const T* v, const DensityLut& l)
        : voxels(v), lut(&l), scale(volume.density_scale()), offset(volume.density_offset()) {
        if (gradients && !gradients->empty()) {
            gradient = gradients;
            inv_gmax = gradients->max_length > 0 ? 32767.0 / gradients->max_length : 0.0;
        }
    }
    uint16_t density(size_t idx) const {
        if (!lut->density.empty()) return lut->density[lut_key(voxels[idx])];
        return uint16_t(round_away(density_of(voxels[idx], scale, offset) * 65535.0));
    }
    SwSample at(size_t idx) const {
        SwSample s{};
        s.density = density(idx);
        if (gradient) quantise_gradient(gradient->at(idx), inv_gmax, &s);
        return s;
    }
};

}  // namespace sw_quantise
}  // namespace vvis
