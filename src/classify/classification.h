// Classification: a transfer function compiled for one volume (its X spacing and bit
// depth). Everything a renderer needs to know about the TF comes from here: material
// lookups, exact segment integrals, pre-integration tables (cached by segment length) and
// visibility for skipping. Renderers never evaluate a TF themselves.
#pragma once

#include <map>
#include <memory>
#include <mutex>

#include "classify/material_table.h"
#include "classify/preintegration.h"
#include "classify/segment.h"
#include "classify/transfer_function.h"
#include "classify/visibility.h"
#include "core/volume.h"

namespace vvis {

class Classification {
  public:
    // sx: the volume's X spacing (absorptivity and opacity are per step-1 length);
    // domain: the densities the volume's voxels take (density_domain), which the material
    // table's bins span (default_density_bins).
    Classification(TransferFunction tf, double sx, DensityDomain domain = {});

    const TransferFunction& transfer_function() const { return *tf_; }
    double sx() const { return sx_; }
    const MaterialTable& materials() const { return materials_; }
    const Visibility& visibility() const { return visibility_; }
    const SegmentIntegrator& segments() const { return *segments_; }
    bool needs_gradients() const { return visibility_.needs_gradients(); }
    bool needs_normals() const { return tf_->needs_normals(); }

    // The pre-integration table for segments of length delta (world units); built on first
    // use and cached (thread-safe). Its bins span the same densities as the material
    // table's; bins 0: eight across the TF's narrowest item there, 256 to 512 (the table
    // has bins^2 entries), but no more than the data's stored levels (8-bit data: 256).
    const PreIntegrationTable& preintegration(
        double delta, int bins = 0,
        PreIntegrationColor color = PreIntegrationColor::Attenuated) const;

  private:
    std::shared_ptr<const TransferFunction> tf_;
    double sx_;
    DensityDomain domain_;
    MaterialTable materials_;
    Visibility visibility_;
    std::unique_ptr<SegmentIntegrator> segments_;
    mutable std::mutex cache_mutex_;
    mutable std::map<std::tuple<double, int, int>, std::unique_ptr<PreIntegrationTable>> cache_;
};

// The densities a volume's voxels map to: 8-bit data [0, 1] with 256 levels; 16-bit integer
// data the density range of its actual minimum..maximum, one level per stored value between
// them; float data [0, 1], continuous (levels 0). Constant data gets [0, 1].
DensityDomain density_domain(const Volume& volume);

}  // namespace vvis
