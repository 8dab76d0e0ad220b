#include "classify/classification.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <tuple>

#include "core/error.h"

namespace vvis {

Classification::Classification(TransferFunction tf, double sx, DensityDomain domain)
    : tf_(std::make_shared<const TransferFunction>(std::move(tf))), sx_(sx) {
    VVIS_CHECK(sx > 0);
    if (!(domain.hi > domain.lo)) domain = DensityDomain{};
    domain_ = domain;
    materials_ = MaterialTable(*tf_, sx, default_density_bins(*tf_, domain),
                               default_gradient_bins(*tf_), domain.lo, domain.hi);
    visibility_ = Visibility(*tf_, 256, 256);
    segments_ = std::make_unique<SegmentIntegrator>(*tf_, sx);
}

const PreIntegrationTable& Classification::preintegration(double delta, int bins,
                                                          PreIntegrationColor color) const {
    if (bins <= 0) {
        // No more bins than stored levels (8-bit data: 256).
        bins = feature_density_bins(*tf_, domain_, 512);
        if (domain_.levels > 0)
            bins = int(std::min<int64_t>(bins, std::max<int64_t>(256, domain_.levels)));
    }
    const auto key = std::make_tuple(delta, bins, int(color));
    std::lock_guard<std::mutex> lock(cache_mutex_);
    auto it = cache_.find(key);
    if (it == cache_.end()) {
        PreIntegrationOptions o;
        o.bins = bins;
        o.delta = delta;
        o.color = color;
        o.density_lo = materials_.density_lo(), o.density_hi = materials_.density_hi();
        // Built under the lock with tbb inside: isolate it, so this thread never picks up
        // another task that asks the cache again while it waits.
        std::unique_ptr<PreIntegrationTable> table;
        tbb::this_task_arena::isolate(
            [&] { table = std::make_unique<PreIntegrationTable>(*tf_, sx_, o); });
        it = cache_.emplace(key, std::move(table)).first;
    }
    return *it->second;
}

DensityDomain density_domain(const Volume& volume) {
    DensityDomain d;  // [0, 1], 256 levels: 8-bit data
    switch (volume.type()) {
        case VoxelType::UInt8:
            break;
        case VoxelType::Float32:
            d.levels = 0;  // continuous; the density map spans min..max already
            break;
        case VoxelType::UInt16:
        case VoxelType::Int16: {
            const double lo = volume.value_min(), hi = volume.value_max();
            if (!(hi > lo)) break;
            const auto density = [&](double v) {
                return std::clamp(v * volume.density_scale() + volume.density_offset(), 0.0, 1.0);
            };
            d.lo = density(lo), d.hi = density(hi);
            d.levels = int64_t(hi - lo) + 1;
            if (!(d.hi > d.lo)) d = DensityDomain{};
            break;
        }
    }
    return d;
}

}  // namespace vvis
