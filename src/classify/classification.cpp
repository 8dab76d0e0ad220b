#include "classify/classification.h"

#include <tbb/task_arena.h>

#include <tuple>

#include "core/error.h"

namespace vvis {

Classification::Classification(TransferFunction tf, double sx, int bits_per_voxel)
    : tf_(std::make_shared<const TransferFunction>(std::move(tf))), sx_(sx) {
    VVIS_CHECK(sx > 0);
    materials_ = MaterialTable(*tf_, sx, default_density_bins(*tf_, bits_per_voxel),
                               default_gradient_bins(*tf_));
    visibility_ = Visibility(*tf_, 256, 256);
    segments_ = std::make_unique<SegmentIntegrator>(*tf_, sx);
}

const PreIntegrationTable& Classification::preintegration(double delta, int bins,
                                                          PreIntegrationColor color) const {
    if (bins <= 0) bins = 256;
    const auto key = std::make_tuple(delta, bins, int(color));
    std::lock_guard<std::mutex> lock(cache_mutex_);
    auto it = cache_.find(key);
    if (it == cache_.end()) {
        PreIntegrationOptions o;
        o.bins = bins;
        o.delta = delta;
        o.color = color;
        // Built under the lock with tbb inside: isolate it, so this thread never picks up
        // another task that asks the cache again while it waits.
        std::unique_ptr<PreIntegrationTable> table;
        tbb::this_task_arena::isolate(
            [&] { table = std::make_unique<PreIntegrationTable>(*tf_, sx_, o); });
        it = cache_.emplace(key, std::move(table)).first;
    }
    return *it->second;
}

}  // namespace vvis
