// MaterialTable: the transfer function sampled on a (density x gradient length) grid, for
// fast lookup by the renderers. The density bins span the densities the volume's data can
// take, [lo, hi] (DensityDomain; [0, 1] by default): bin k of n lies at density
// lo + k (hi - lo) / (n - 1), and lookup takes the nearest bin. For integer data with at most
// 4096 distinct levels there is one bin per stored level, so every voxel value is classified
// exactly, as 8-bit data always was: a 16-bit MRI whose values use 0..2149 of 0..65535 gets
// 2150 bins over its own range instead of the 9 of 256 bins over [0, 1] it used to fall in.
// A TF that does not depend on the gradient length gets a single gradient bin.
#pragma once

#include <cstdint>
#include <vector>

#include "classify/transfer_function.h"

namespace vvis {

// The densities a volume's voxels map to (Volume's density map): [lo, hi], and for integer
// data the number of equally spaced stored levels in it (max - min + 1), 0 for float data.
struct DensityDomain {
    double lo = 0, hi = 1;
    int64_t levels = 256;
};

class MaterialTable {
  public:
    MaterialTable() = default;
    MaterialTable(const TransferFunction& tf, double sx, int density_bins, int gradient_bins,
                  double density_lo = 0, double density_hi = 1);

    int density_bins() const { return density_bins_; }
    int gradient_bins() const { return gradient_bins_; }
    // The densities of the first and the last bin, and of bin k.
    double density_lo() const { return lo_; }
    double density_hi() const { return hi_; }
    double bin_density(int k) const {
        return lo_ + (hi_ - lo_) * double(k) / double(density_bins_ - 1);
    }
    // The distance between neighbouring density bins.
    double density_bin_width() const { return (hi_ - lo_) / double(density_bins_ - 1); }

    int density_bin(float density) const {
        const float x = density * scale_ + offset_;
        if (!(x > 0)) return 0;  // also NaN
        const int i = int(x);
        return i < density_bins_ ? i : density_bins_ - 1;
    }
    int gradient_bin(float gradient) const { return bin(gradient, gradient_bins_); }

    const Material& at_bins(int density_bin, int gradient_bin) const {
        return cells_[size_t(gradient_bin) * size_t(density_bins_) + size_t(density_bin)];
    }
    const Material& lookup(float density, float gradient) const {
        return at_bins(density_bin(density), gradient_bin(gradient));
    }
    // Opacity over a sample distance, from the cell's extinction.
    bool needs_normals() const { return needs_normals_; }

  private:
    static int bin(float v, int n) {
        const float x = v * float(n - 1) + 0.5f;
        if (!(x > 0)) return 0;  // also NaN
        const int i = int(x);
        return i < n ? i : n - 1;
    }

    int density_bins_ = 0, gradient_bins_ = 0;
    double lo_ = 0, hi_ = 1;
    float scale_ = 0, offset_ = 0.5f;  // density_bin: int(density * scale_ + offset_)
    bool needs_normals_ = false;
    std::vector<Material> cells_;
};

// Default bin counts over a domain: one bin per stored level where the data has 2..4096
// levels and the TF has no gradient bins (with gradient bins, where that is no more than
// the TF's finest feature asks for); otherwise as many as the TF's finest feature needs (at
// least eight bins across its narrowest item within the domain), 256 to 4096. 8-bit data:
// 256 over [0, 1].
int default_density_bins(const TransferFunction& tf, const DensityDomain& domain);
// The power of two in 256..max_bins that puts eight bins across the TF's narrowest item
// within the domain (or max_bins).
int feature_density_bins(const TransferFunction& tf, const DensityDomain& domain, int max_bins);
int default_gradient_bins(const TransferFunction& tf);

}  // namespace vvis
