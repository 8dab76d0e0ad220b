// MaterialTable: the transfer function sampled on a (density x gradient length) grid, for
// fast lookup by the renderers. Bin k of n lies at density k/(n-1) (bin centres on the
// 8-bit voxel values for n = 256); lookup takes the nearest bin. A TF that does not depend
// on the gradient length gets a single gradient bin.
#pragma once

#include <vector>

#include "classify/transfer_function.h"

namespace vvis {

class MaterialTable {
  public:
    MaterialTable() = default;
    MaterialTable(const TransferFunction& tf, double sx, int density_bins, int gradient_bins);

    int density_bins() const { return density_bins_; }
    int gradient_bins() const { return gradient_bins_; }

    int density_bin(float density) const { return bin(density, density_bins_); }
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
    bool needs_normals_ = false;
    std::vector<Material> cells_;
};

// Default bin counts: 256 density bins for 8-bit data; for deeper data as many as the TF's
// finest feature needs (at least two bins across its narrowest item), up to 4096.
int default_density_bins(const TransferFunction& tf, int bits_per_voxel);
int default_gradient_bins(const TransferFunction& tf);

}  // namespace vvis
