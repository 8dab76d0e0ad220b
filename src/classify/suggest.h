// Suggested isovalues from the Laplacian-weighted histogram (Pekar, Wiemker, Hempel 2001,
// as presented in Gasser's survey, seeds/001): the Laplacian of every voxel is added into
// the bin of the voxel's value and accumulated from the top bin down. By the divergence
// theorem, the sum of the Laplacian over the region {f >= t} equals minus the flux of the
// gradient magnitude through the isosurface f = t, so the thresholds where the negated
// cumulative curve has its maxima are the isovalues of strongest boundaries.
#pragma once

#include <vector>

#include "classify/transfer_function.h"
#include "core/volume.h"

namespace vvis {

struct IsovalueSuggestion {
    double stored = 0;   // threshold in stored voxel values
    double data = 0;     // in data units (rescale slope/intercept)
    double density = 0;  // normalised density (DESIGN section 3)
    double score = 0;    // gradient flux through the isosurface (relative to the best = 1)
};

struct LaplacianHistogram {
    double value_min = 0, value_max = 0;  // stored-value range the bins cover
    std::vector<double> laplacian_sum;    // per bin
    std::vector<double> flux;             // -(cumulative from the top), per bin lower edge
    std::vector<double> mean_gradient;    // mean gradient length of the voxels in each bin
    double edge(int bin) const;           // stored value at the lower edge of bin
};

LaplacianHistogram laplacian_histogram(const Volume& vol, int bins = 256);

// The `count` best thresholds, best first: local maxima of the total gradient flux at least
// bins/32 apart, ranked by flux. The total flux is biased towards the larger, outer side
// of a curved boundary (the area grows outwards), so each threshold is then refined to the
// centre of the peak of the mean gradient length per value within bins/8 of it (Pekar et
// al. also report the mean gradient; Kindlmann's boundary model puts the boundary at its
// maximum).
std::vector<IsovalueSuggestion> suggest_isovalues(const Volume& vol, int count = 4, int bins = 256);

// A TF with one item per suggestion: a curve tent of half-width 0.02 in density around
// each isovalue; the lowest isovalue (usually the outermost surface) gets opacity 0.05,
// higher ones up to 0.6, colours from a fixed palette, Phong 0.2/0.7/0.3/20.
TransferFunction transfer_function_from_suggestions(const std::vector<IsovalueSuggestion>& s);

// The TF `vvis render` uses without --tf: the three best suggestions as above (an empty
// TF when the volume is constant).
TransferFunction automatic_transfer_function(const Volume& vol);

}  // namespace vvis
