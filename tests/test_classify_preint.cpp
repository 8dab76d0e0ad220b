#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "classify/preintegration.h"

namespace vvis {

static DensityProfile make_profile(int bins, double (*tau)(double), Rgb (*color)(double)) {
    DensityProfile p;
    for (int k = 0; k < bins; ++k) {
        const double d = double(k) / (bins - 1);
        p.tau.push_back(tau(d));
        p.emission.push_back(color(d));
        p.diffuse.push_back({0.5f * color(d).g, 0, 0});
        p.specular.push_back({0, 0, 0.25f * color(d).r});
        p.glossiness.push_back(10);
    }
    return p;
}

// 10^6-sub-step midpoint reference in double over the same piecewise-linear profile.
static void reference(const DensityProfile& p, double front, double back, double delta,
                      double* alpha, double rgb[3]) {
    const int n = 1000000;
    const int bins = int(p.tau.size());
    const double h = delta / n;
    double transmittance = 1, c[3] = {0, 0, 0};
    for (int s = 0; s < n; ++s) {
        const double d = front + (back - front) * (s + 0.5) / n;
        const double x = d * (bins - 1);
        const int k = std::min(int(x), bins - 2);
        const double f = x - k;
        const double tau = p.tau[size_t(k)] + f * (p.tau[size_t(k + 1)] - p.tau[size_t(k)]);
        const double e =
            p.emission[size_t(k)].r + f * (p.emission[size_t(k + 1)].r - p.emission[size_t(k)].r);
        const double g =
            p.emission[size_t(k)].g + f * (p.emission[size_t(k + 1)].g - p.emission[size_t(k)].g);
        const double dr =
            p.diffuse[size_t(k)].r + f * (p.diffuse[size_t(k + 1)].r - p.diffuse[size_t(k)].r);
        const double w = tau * h < 1e-9 ? h : -std::expm1(-tau * h) / tau;
        c[0] += transmittance * e * w;
        c[1] += transmittance * g * w;
        c[2] += transmittance * dr * w;
        transmittance *= std::exp(-tau * h);
    }
    *alpha = 1 - transmittance;
    for (int i = 0; i < 3; ++i) rgb[i] = c[i];
}

TEST(ClassifyPreIntegration, ConstantExtinctionGivesExactAlpha) {
    const DensityProfile p = make_profile(
        64, [](double) { return 2.5; },
        [](double) {
            return Rgb{1, 1, 1};
        });
    PreIntegrationOptions o;
    o.delta = 0.7;
    const PreIntegrationTable t(p, o);
    const double expect = 1 - std::exp(-2.5 * 0.7);
    for (int i = 0; i < 64; i += 3)
        for (int j = 0; j < 64; j += 5) EXPECT_NEAR(t.at(i, j).alpha, expect, 1e-6);
    // Colour: q (1 - e^{-tau delta}) / tau.
    EXPECT_NEAR(t.at(3, 40).emission.r, (1 - std::exp(-2.5 * 0.7)) / 2.5, 1e-6);
}

TEST(ClassifyPreIntegration, LinearExtinctionGivesTrapezoidAlpha) {
    const DensityProfile p = make_profile(
        256, [](double d) { return 4.0 * d; },
        [](double) {
            return Rgb{1, 1, 1};
        });
    PreIntegrationOptions o;
    o.delta = 1.3;
    const PreIntegrationTable t(p, o);
    for (int i = 0; i < 256; i += 17) {
        for (int j = 0; j < 256; j += 13) {
            const double tf = 4.0 * i / 255.0, tb = 4.0 * j / 255.0;
            EXPECT_NEAR(t.at(i, j).alpha, 1 - std::exp(-1.3 * (tf + tb) / 2), 1e-6)
                << i << " " << j;
        }
    }
}

TEST(ClassifyPreIntegration, AttenuatedColourMatchesFineReference) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    DensityProfile p;
    const int bins = 64;
    for (int k = 0; k < bins; ++k) {
        p.tau.push_back(k > 20 && k < 45 ? 6.0 * u(rng) : 0.3 * u(rng));
        p.emission.push_back({float(u(rng)), float(u(rng)), 0});
        p.diffuse.push_back({float(u(rng)), 0, 0});
        p.specular.push_back({0, 0, 0});
        p.glossiness.push_back(1);
    }
    PreIntegrationOptions o;
    o.delta = 1.0;
    const PreIntegrationTable t(p, o);
    const int pairs[][2] = {{0, 63},  {63, 0}, {10, 30}, {30, 10},
                            {22, 44}, {5, 6},  {40, 41}, {50, 20}};
    for (const auto& ij : pairs) {
        const double f = ij[0] / 63.0, b = ij[1] / 63.0;
        double alpha, rgb[3];
        reference(p, f, b, o.delta, &alpha, rgb);
        const PreIntegrated& e = t.at(ij[0], ij[1]);
        EXPECT_NEAR(e.alpha, alpha, 1e-6 * std::max(alpha, 1e-3)) << ij[0] << "," << ij[1];
        EXPECT_NEAR(e.emission.r, rgb[0], 1e-6 * rgb[0]) << ij[0] << "," << ij[1];
        EXPECT_NEAR(e.emission.g, rgb[1], 1e-6 * rgb[1]) << ij[0] << "," << ij[1];
        EXPECT_NEAR(e.diffuse.r, rgb[2], 1e-6 * rgb[2]) << ij[0] << "," << ij[1];
    }
}

TEST(ClassifyPreIntegration, DiagonalIsTheLimit) {
    const DensityProfile p = make_profile(
        128, [](double d) { return 1 + 3 * d * d; },
        [](double d) {
            return Rgb{float(d), 1, 0};
        });
    PreIntegrationOptions o;
    o.delta = 0.8;
    const PreIntegrationTable t(p, o);
    for (int i = 1; i < 127; i += 9) {
        const double d = i / 127.0;
        const PreIntegrated near = integrate_segment_profile(p, d, d + 1e-7, o.delta);
        EXPECT_NEAR(t.at(i, i).alpha, near.alpha, 1e-6);
        EXPECT_NEAR(t.at(i, i).emission.r, near.emission.r, 1e-6);
        EXPECT_NEAR(t.at(i, i).emission.g, near.emission.g, 1e-6);
    }
}

TEST(ClassifyPreIntegration, FloatIntegralFunctionsFailAt4096BinsDoubleDoesNot) {
    // Dense material at low densities makes the integral function large; at high densities
    // neighbouring bins then differ by little, which float cannot resolve.
    const DensityProfile p = make_profile(
        4096, [](double d) { return d < 0.5 ? 5000.0 : 0.7; },
        [](double) {
            return Rgb{1, 1, 1};
        });
    PreIntegrationOptions o;
    o.delta = 2.0;
    o.color = PreIntegrationColor::None;
    const PreIntegrationTable exact(p, o);
    o.double_precision = false;
    const PreIntegrationTable single(p, o);
    double worst_double = 0, worst_float = 0;
    for (int i = 2100; i < 4095; i += 7) {
        const double expect = 1 - std::exp(-0.7 * 2.0);  // tau = 0.7 on both sides
        worst_double = std::max(worst_double, std::fabs(exact.at(i, i + 1).alpha - expect));
        worst_float = std::max(worst_float, std::fabs(single.at(i, i + 1).alpha - expect));
    }
    EXPECT_LT(worst_double, 1e-6);
    EXPECT_GT(worst_float, 1.0 / 255.0);  // visible in an 8-bit image
}

TEST(ClassifyPreIntegration, MeanValueModeOverestimatesColour) {
    // Constant tau with alpha = 0.5: the plain mean gives q*delta, the exact colour
    // q*delta*0.5/ln 2 -- the mean is 39 % too bright.
    const DensityProfile p = make_profile(
        16, [](double) { return std::log(2.0); },
        [](double) {
            return Rgb{1, 1, 1};
        });
    PreIntegrationOptions o;
    o.delta = 1.0;
    const PreIntegrationTable exact(p, o);
    o.color = PreIntegrationColor::MeanValue;
    const PreIntegrationTable mean(p, o);
    EXPECT_NEAR(exact.at(2, 9).alpha, 0.5, 1e-6);
    EXPECT_NEAR(mean.at(2, 9).emission.r / exact.at(2, 9).emission.r, 2 * std::log(2.0), 1e-5);
}

}  // namespace vvis

namespace vvis {

// The O(n^2) diagonal sweep of the table against the direct per-entry integration, for
// every entry of a 256-bin profile with opaque and transparent stretches.
TEST(ClassifyPreIntegration, DiagonalSweepMatchesDirectIntegrationEverywhere) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    DensityProfile p;
    const int bins = 256;
    for (int k = 0; k < bins; ++k) {
        const double d = double(k) / (bins - 1);
        p.tau.push_back(d > 0.3 && d < 0.4 ? 400 * u(rng) : (d > 0.7 ? 3 * u(rng) : 0.01 * u(rng)));
        p.emission.push_back({float(u(rng)), float(d), 0.1f});
        p.diffuse.push_back({float(u(rng)), 0, 0});
        p.specular.push_back({0, 0, float(u(rng))});
        p.glossiness.push_back(5);
    }
    PreIntegrationOptions o;
    o.delta = 1.7;
    const PreIntegrationTable t(p, o);
    double worst = 0;
    for (int i = 0; i < bins; i += 3) {
        for (int j = 0; j < bins; j += 5) {
            if (i == j) continue;
            const PreIntegrated direct =
                integrate_segment_profile(p, i / 255.0, j / 255.0, o.delta);
            const PreIntegrated e = t.at(i, j);
            const float got[] = {e.emission.r, e.emission.g, e.diffuse.r, e.specular.b};
            const float want[] = {direct.emission.r, direct.emission.g, direct.diffuse.r,
                                  direct.specular.b};
            for (int c = 0; c < 4; ++c)
                worst = std::max(
                    worst, std::fabs(double(got[c]) - want[c]) / std::max(1e-6, double(want[c])));
        }
    }
    EXPECT_LT(worst, 1e-5);
}

}  // namespace vvis
