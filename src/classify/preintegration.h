// Pre-integration table (Engel, Kraus, Ertl 2001) over (front density, back density) for a
// segment of length delta (world units).
//
// The 1D transfer function behind it: at each density bin the first enabled item whose
// density range contains it, ignoring gradient ranges (as vvis did, manual 6.2.1);
// extinction and the three source components (emission, diffuse weight, specular weight)
// are linear between bin centres. Opacity is exact for that model, from integral functions
// of extinction accumulated in double: alpha = 1 - exp(-delta (T(s_b) - T(s_f))/(s_b - s_f)),
// the diagonal s_f = s_b taken as its limit 1 - exp(-tau(s) delta). Colour is integrated with
// self-attenuation inside the segment, C = int_0^delta q(t) exp(-int_0^t tau) dt, by
// Gauss-Legendre quadrature in double on every bin interval (the optical depth is a
// quadratic there and is evaluated exactly at the nodes; intervals of large optical depth
// are subdivided). The vvis "mean value" colour (plain mean of q times delta) is kept as an
// option for comparison.
//
// Delta is fixed per table: a renderer with another step asks Classification for another
// table (cached by delta), which keeps the lookup a single fetch.
#pragma once

#include <array>
#include <vector>

#include "classify/transfer_function.h"

namespace vvis {

enum class PreIntegrationColor { Attenuated, MeanValue, None };

struct PreIntegrationOptions {
    int bins = 256;
    double delta = 1.0;  // segment length, world units
    PreIntegrationColor color = PreIntegrationColor::Attenuated;
    bool double_precision = true;  // false: integral functions in float (for comparison)
};

// Premultiplied segment contribution: opacity and the three colour components. The lit
// colour is emission + diffuse*|n.l| + specular*|n.h|^glossiness.
struct PreIntegrated {
    float alpha = 0;
    Rgb emission, diffuse, specular;
};

// The 1D material profile the table integrates: bin k at density k/(bins-1).
struct DensityProfile {
    std::vector<double> tau;
    std::vector<Rgb> emission, diffuse, specular;
    std::vector<float> glossiness;
};
DensityProfile density_profile(const TransferFunction& tf, double sx, int bins);

class PreIntegrationTable {
  public:
    PreIntegrationTable() = default;
    PreIntegrationTable(const TransferFunction& tf, double sx, const PreIntegrationOptions& o);
    // From an explicit profile (o.bins is taken from the profile's size).
    PreIntegrationTable(DensityProfile profile, const PreIntegrationOptions& o);

    int bins() const { return bins_; }
    double delta() const { return options_.delta; }
    const PreIntegrationOptions& options() const { return options_; }

    PreIntegrated at(int front_bin, int back_bin) const {
        const size_t i = size_t(front_bin) * size_t(bins_) + size_t(back_bin);
        PreIntegrated e;
        e.alpha = alpha_[i];
        if (!colors_.empty()) {
            e.emission = colors_[i][0];
            e.diffuse = colors_[i][1];
            e.specular = colors_[i][2];
        }
        return e;
    }
    int bin(float density) const {
        const float x = density * float(bins_ - 1) + 0.5f;
        if (!(x > 0)) return 0;
        const int i = int(x);
        return i < bins_ ? i : bins_ - 1;
    }
    PreIntegrated lookup(float front, float back) const { return at(bin(front), bin(back)); }
    float glossiness(float density) const { return profile_.glossiness[size_t(bin(density))]; }

    const DensityProfile& profile() const { return profile_; }

  private:
    int bins_ = 0;
    PreIntegrationOptions options_;
    DensityProfile profile_;
    std::vector<float> alpha_;                // bins x bins
    std::vector<std::array<Rgb, 3>> colors_;  // emission, diffuse, specular; empty for None
};

// The attenuated colour and opacity of one segment from density s_f to s_b over the
// piecewise-linear profile, by the same quadrature the table uses (exposed for tests).
PreIntegrated integrate_segment_profile(const DensityProfile& p, double front, double back,
                                        double delta);

}  // namespace vvis
