// 8-point Gauss-Legendre quadrature on [0, 1] (nodes and weights from Abramowitz & Stegun,
// table 25.4), shared by the pre-integration tables and the segment integrator.
#pragma once

namespace vvis {

struct GaussNode {
    double s;  // position in [0, 1]
    double w;  // weight; the weights sum to 1
};

inline GaussNode gauss8(int i) {
    constexpr double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                             0.9602898564975363};
    constexpr double w[4] = {0.3626837833783620, 0.3137066661518959, 0.2223810344533745,
                             0.1012285362903763};
    const double node = i < 4 ? -x[3 - i] : x[i - 4];
    const double weight = i < 4 ? w[3 - i] : w[i - 4];
    return {0.5 * (node + 1), 0.5 * weight};
}

}  // namespace vvis
