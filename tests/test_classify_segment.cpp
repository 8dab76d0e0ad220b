#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "classify/optics.h"
#include "classify/segment.h"

namespace vvis {

// Brute force: 10^6 sub-steps, each classified at its midpoint by first fit.
static RgbaD brute_force(const TransferFunction& tf, const SegmentSample& f, const SegmentSample& b,
                         double length, const LightDirections& L, double sx) {
    const int n = 1000000;
    const double h = length / n;
    double transmittance = 1, c[3] = {0, 0, 0};
    for (int s = 0; s < n; ++s) {
        const double u = (s + 0.5) / n;
        const double d = f.density + u * (double(b.density) - f.density);
        const double g = f.gradient + u * (double(b.gradient) - f.gradient);
        const Material m = tf.evaluate(d, g, sx);
        if (m.transparent()) continue;
        const double nx = f.normal.x + u * (b.normal.x - f.normal.x);
        const double ny = f.normal.y + u * (b.normal.y - f.normal.y);
        const double nz = f.normal.z + u * (b.normal.z - f.normal.z);
        const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
        float nl = 0, nh = 0;
        if (len > 1e-12) {
            nl = float(std::fabs(nx * L.light.x + ny * L.light.y + nz * L.light.z) / len);
            nh = float(std::fabs(nx * L.half.x + ny * L.half.y + nz * L.half.z) / len);
        }
        const Rgb q = shade(m, nl, nh);
        const double w = segment_emission_weight(m.tau, h);
        c[0] += transmittance * q.r * w;
        c[1] += transmittance * q.g * w;
        c[2] += transmittance * q.b * w;
        transmittance *= std::exp(-double(m.tau) * h);
    }
    return {c[0], c[1], c[2], 1 - transmittance};
}

static TransferFunction random_boxes(std::mt19937& rng, bool lit) {
    std::uniform_real_distribution<double> u(0, 1);
    TransferFunction tf;
    for (int i = 0; i < 5; ++i) {
        TfItem it;
        BoxItem b;
        const double d0 = u(rng) * 0.8, g0 = u(rng) * 0.6;
        b.density = {d0, d0 + 0.05 + 0.4 * u(rng)};
        b.gradient = {g0, g0 + 0.2 + 0.4 * u(rng)};
        b.emissive = {0.5f * float(u(rng)), 0.5f * float(u(rng)), 0.5f * float(u(rng))};
        if (lit) {
            b.diffuse = {0.5f * float(u(rng)), 0.5f * float(u(rng)), 0.25f};
            b.specular = {0.2f, 0.2f, 0.2f};
            b.glossiness = 1 + 10 * u(rng);
        }
        b.absorptivity = 2.0 * u(rng);
        it.enabled = i != 3;
        it.shape = b;
        tf.items.push_back(it);
    }
    return tf;
}

TEST(ClassifySegment, AgreesWithBruteForceOnRandomOverlappingBoxes) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0, 1);
    LightDirections L;
    const float s = 1 / std::sqrt(3.0f);
    L.light = {s, s, s};
    L.half = {0, 0, 1};
    for (int trial = 0; trial < 12; ++trial) {
        const bool lit = trial % 2;
        const TransferFunction tf = random_boxes(rng, lit);
        const SegmentIntegrator integrator(tf, 1.0);
        SegmentSample f{u(rng), u(rng), {u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f}};
        SegmentSample b{u(rng), u(rng), {u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f}};
        const double length = 0.3 + 0.7 * u(rng);
        const RgbaD exact = integrator.integrate(f, b, length, L);
        const RgbaD brute = brute_force(tf, f, b, length, L, 1.0);
        EXPECT_NEAR(exact.a, brute.a, 1e-6) << trial;
        EXPECT_NEAR(exact.r, brute.r, 1e-6) << trial;
        EXPECT_NEAR(exact.g, brute.g, 1e-6) << trial;
        EXPECT_NEAR(exact.b, brute.b, 1e-6) << trial;
    }
}

TEST(ClassifySegment, FirstFitOrderIsRespected) {
    TransferFunction tf;
    for (float e : {1.0f, 0.0f}) {
        TfItem it;
        BoxItem b;
        b.density = {0.0, 1.0};
        b.gradient = {0.0, 1.0};
        b.emissive = {e, 1 - e, 0};
        b.absorptivity = 0.5;
        it.shape = b;
        tf.items.push_back(it);
    }
    const SegmentSample f{0.2f, 0.5f, {}}, b{0.8f, 0.5f, {}};
    const RgbaD first = SegmentIntegrator(tf, 1.0).integrate(f, b, 1.0, {});
    EXPECT_GT(first.r, 0.0);
    EXPECT_EQ(first.g, 0.0);
    std::swap(tf.items[0], tf.items[1]);
    const RgbaD second = SegmentIntegrator(tf, 1.0).integrate(f, b, 1.0, {});
    EXPECT_EQ(second.r, 0.0);
    EXPECT_GT(second.g, 0.0);
}

TEST(ClassifySegment, ConstantSlabIsExact) {
    TransferFunction tf;
    TfItem it;
    BoxItem b;
    b.density = {0.4, 0.6};
    b.gradient = {0, 1};
    b.emissive = {0.3f, 0.3f, 0.3f};
    b.absorptivity = 1.7;
    it.shape = b;
    tf.items.push_back(it);
    const SegmentSample s{0.5f, 0.1f, {}};
    const double sx = 0.5, L = 3.0, tau = 1.7 / sx, q = 0.3 / sx;
    const RgbaD r = SegmentIntegrator(tf, sx).integrate(s, s, L, {});
    EXPECT_NEAR(r.a, 1 - std::exp(-tau * L), 1e-9);  // tau is stored in float
    EXPECT_NEAR(r.r, q * (1 - std::exp(-tau * L)) / tau, 1e-7);
}

}  // namespace vvis
