// Visibility: which (density x gradient length) ranges can produce any opacity or emission,
// for empty-space skipping, run-length encodings and deciding whether gradients are needed.
//
// Conservative by construction: the plane is cut into cells around the bin centres, and a
// cell is marked visible when any enabled, non-transparent item's region intersects it
// (exact region-rectangle tests, not sampling, so a narrow item between bin centres is never
// missed). Earlier items that hide later ones are ignored, which only errs on the visible
// side. A summed-area table answers any rectangle query in O(1).
#pragma once

#include <cstdint>
#include <vector>

#include "classify/transfer_function.h"

namespace vvis {

class Visibility {
  public:
    Visibility() = default;
    Visibility(const TransferFunction& tf, int density_bins = 256, int gradient_bins = 256);

    // Could any sample with density in [dmin, dmax] and gradient length in [gmin, gmax]
    // (normalised) be visible?
    bool any_visible(float dmin, float dmax, float gmin, float gmax) const;
    // Exact for one sample: does the first-fit material produce opacity or emission?
    bool visible(float density, float gradient) const;

    bool nothing_visible() const { return visible_cells_ == 0; }
    bool needs_gradients() const { return needs_gradients_; }
    int density_bins() const { return nd_; }
    int gradient_bins() const { return ng_; }

  private:
    int cell(float v, int n, bool upper) const;
    const TransferFunction* tf_ = nullptr;
    int nd_ = 0, ng_ = 0;
    int64_t visible_cells_ = 0;
    bool needs_gradients_ = false;
    std::vector<int32_t> sat_;  // (nd+1) x (ng+1) summed-area table of visible cells
};

// Can this item ever produce opacity or emission (somewhere in its region)?
bool item_can_be_visible(const TfItem& item);

}  // namespace vvis
