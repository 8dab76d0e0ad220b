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
// table (cached by delta), which keeps the lookup a fetch of the entries around (front,
// back) (lookup: the nearest; lookup_bilinear: the four around it, as raycast-preint and a
// GPU's filtered fetch take them; ML 128^3 at 512^2: raycast-preint's rays 432 -> 484 ms,
// the bundled sample +0.05..0.07 dB against the reference).
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include "classify/transfer_function.h"

namespace vvis {

enum class PreIntegrationColor { Attenuated, MeanValue, None };

struct PreIntegrationOptions {
    int bins = 256;
    // The densities the bins span (the volume's DensityDomain: bin k at lo + k (hi - lo) /
    // (bins - 1)); densities outside take the nearest end.
    double density_lo = 0, density_hi = 1;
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

// The 1D material profile the table integrates: bin k at density lo + k (hi - lo)/(bins-1).
struct DensityProfile {
    std::vector<double> tau;
    std::vector<Rgb> emission, diffuse, specular;
    std::vector<float> glossiness;
    double lo = 0, hi = 1;
};
DensityProfile density_profile(const TransferFunction& tf, double sx, int bins, double lo = 0,
                               double hi = 1);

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
        const float x = density * scale_ + offset_;
        if (!(x > 0)) return 0;
        const int i = int(x);
        return i < bins_ ? i : bins_ - 1;
    }
    PreIntegrated lookup(float front, float back) const { return at(bin(front), bin(back)); }
    // Bilinear between the four entries around (front, back), as a GPU's filtered fetch of
    // the table (Engel, Kraus, Ertl 2001): a density between two bins takes its share of
    // both, so a TF that ramps within a few bins is followed instead of stepping.
    PreIntegrated lookup_bilinear(float front, float back) const {
        const auto coord = [&](float d, int* k, float* f) {
            float x = (d * scale_ + offset_) - 0.5f;                           // the bin coordinate
            x = x > 0 ? (x < float(bins_ - 1) ? x : float(bins_ - 1)) : 0.0f;  // also NaN
            *k = std::min(int(x), bins_ - 2);
            *f = x - float(*k);
        };
        int i = 0, j = 0;
        float fi = 0, fj = 0;
        coord(front, &i, &fi);
        coord(back, &j, &fj);
        const float w[4] = {(1 - fi) * (1 - fj), (1 - fi) * fj, fi * (1 - fj), fi * fj};
        const size_t n = size_t(bins_),
                     c[4] = {size_t(i) * n + size_t(j), size_t(i) * n + size_t(j) + 1,
                             (size_t(i) + 1) * n + size_t(j), (size_t(i) + 1) * n + size_t(j) + 1};
        PreIntegrated e;
        for (int k = 0; k < 4; ++k) e.alpha += w[k] * alpha_[c[k]];
        if (!colors_.empty()) {
            Rgb* out[3] = {&e.emission, &e.diffuse, &e.specular};
            for (int m = 0; m < 3; ++m)
                for (int k = 0; k < 4; ++k) {
                    const Rgb& v = colors_[c[k]][size_t(m)];
                    out[m]->r += w[k] * v.r, out[m]->g += w[k] * v.g, out[m]->b += w[k] * v.b;
                }
        }
        return e;
    }
    float glossiness(float density) const { return profile_.glossiness[size_t(bin(density))]; }

    const DensityProfile& profile() const { return profile_; }

  private:
    int bins_ = 0;
    float scale_ = 0, offset_ = 0.5f;  // bin: int(density * scale_ + offset_)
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
