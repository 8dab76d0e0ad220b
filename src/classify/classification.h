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

namespace vvis {

class Classification {
  public:
    // sx: the volume's X spacing (absorptivity and opacity are per step-1 length);
    // bits_per_voxel picks the material-table resolution (default_density_bins).
    Classification(TransferFunction tf, double sx, int bits_per_voxel = 8);

    const TransferFunction& transfer_function() const { return *tf_; }
    double sx() const { return sx_; }
    const MaterialTable& materials() const { return materials_; }
    const Visibility& visibility() const { return visibility_; }
    const SegmentIntegrator& segments() const { return *segments_; }
    bool needs_gradients() const { return visibility_.needs_gradients(); }
    bool needs_normals() const { return tf_->needs_normals(); }

    // The pre-integration table for segments of length delta (world units); built on first
    // use and cached (thread-safe). bins 0 = 256.
    const PreIntegrationTable& preintegration(
        double delta, int bins = 0,
        PreIntegrationColor color = PreIntegrationColor::Attenuated) const;

  private:
    std::shared_ptr<const TransferFunction> tf_;
    double sx_;
    MaterialTable materials_;
    Visibility visibility_;
    std::unique_ptr<SegmentIntegrator> segments_;
    mutable std::mutex cache_mutex_;
    mutable std::map<std::tuple<double, int, int>, std::unique_ptr<PreIntegrationTable>> cache_;
};

}  // namespace vvis
