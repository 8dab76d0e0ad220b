#include <gtest/gtest.h>

#include <cmath>

#include "classify/material_table.h"
#include "classify/optics.h"
#include "classify/transfer_function.h"
#include "classify/visibility.h"

namespace vvis {

static TfItem box(double d0, double d1, double g0, double g1, float emissive, double absorb) {
    TfItem it;
    BoxItem b;
    b.density = {d0, d1};
    b.gradient = {g0, g1};
    b.emissive = {emissive, emissive, emissive};
    b.absorptivity = absorb;
    it.shape = b;
    return it;
}

TEST(ClassifyOptics, CorrectedHalfStepsComposeToOneStep) {
    for (double alpha : {0.0, 1e-9, 0.01, 0.3, 0.5, 0.9, 0.999999}) {
        const double half = correct_opacity(alpha, 1.0, 0.5);
        const double composed = 1 - (1 - half) * (1 - half);
        EXPECT_NEAR(composed, alpha, 1e-15) << alpha;
    }
    EXPECT_EQ(correct_opacity(1.0, 1.0, 0.25), 1.0);
}

TEST(ClassifyOptics, EmissionWeightIsStableAndExact) {
    EXPECT_DOUBLE_EQ(segment_emission_weight(0.0, 2.0), 2.0);
    EXPECT_NEAR(segment_emission_weight(1e-12, 1.0), 1.0, 1e-12);
    EXPECT_NEAR(segment_emission_weight(2.0, 0.5), (1 - std::exp(-1.0)) / 2.0, 1e-15);
    // 1 - x/2 + x^2/6 for x = 1e-5 (the naive (1 - exp(-x))/x loses 11 digits here).
    EXPECT_NEAR(segment_emission_weight(1e-5, 1.0), 1 - 0.5e-5 + 1e-10 / 6, 1e-15);
    // Never negative, never above delta, even for huge extinction.
    EXPECT_GT(segment_emission_weight(1e6, 1.0), 0.0);
    EXPECT_LE(segment_emission_weight(1e6, 1.0), 1.0);
    EXPECT_GE(segment_alpha(1e6, 1.0), 0.0);
    EXPECT_LE(segment_alpha(1e6, 1.0), 1.0);
}

// The inline float opacity agrees with -expm1(-x) to float precision everywhere: across both
// branches (the series below 1/2, the range reduction above), at the branch point, for tiny
// and huge x, infinity (1) and NaN (NaN).
TEST(ClassifyOptics, FastSegmentAlphaMatchesExpm1) {
    double worst = 0, worst_x = 0;
    for (double e = -30; e <= 10; e += 0.001) {
        const float x = float(std::exp2(e));
        const double exact = -std::expm1(-double(x));
        const double rel = std::fabs(double(fast_segment_alpha(x)) - exact) / exact;
        if (rel > worst) worst = rel, worst_x = x;
    }
    // The exact value rounded to float is within 2^-24 = 5.96e-8 of it.
    EXPECT_LT(worst, 6.5e-8) << "at x = " << worst_x;
    for (float x : {0.5f, std::nextafter(0.5f, 0.0f), 1e-30f, 0.0f, 88.0f, 699.0f, 1e30f})
        EXPECT_NEAR(fast_segment_alpha(x), -std::expm1(-double(x)),
                    6.5e-8 * -std::expm1(-double(x)))
            << x;
    EXPECT_EQ(fast_segment_alpha(INFINITY), 1.0f);
    EXPECT_TRUE(std::isnan(fast_segment_alpha(NAN)));
}

TEST(ClassifyModel, FirstEnabledMatchWins) {
    TransferFunction tf;
    tf.items = {box(0.2, 0.6, 0, 1, 1.0f, 0.5), box(0.4, 0.8, 0, 1, 0.25f, 2.0)};
    EXPECT_FLOAT_EQ(tf.evaluate(0.5, 0.5, 1.0).emission.r, 1.0f);
    EXPECT_FLOAT_EQ(tf.evaluate(0.7, 0.5, 1.0).emission.r, 0.25f);
    EXPECT_TRUE(tf.evaluate(0.9, 0.5, 1.0).transparent());
    tf.items[0].enabled = false;
    EXPECT_FLOAT_EQ(tf.evaluate(0.5, 0.5, 1.0).emission.r, 0.25f);
}

TEST(ClassifyModel, UnitsArePerStepOneLength) {
    TransferFunction tf;
    tf.items = {box(0, 1, 0, 1, 0.5f, 0.8)};
    const Material m = tf.evaluate(0.5, 0.5, 0.25);  // sx = 0.25 world units
    EXPECT_FLOAT_EQ(m.tau, 3.2f);
    EXPECT_FLOAT_EQ(m.emission.r, 2.0f);
    // Opacity over one step (length sx) is the same whatever the spacing.
    EXPECT_NEAR(segment_alpha(m.tau, 0.25), 1 - std::exp(-0.8), 1e-7);
}

TEST(ClassifyModel, CurveIsOpacityWeighted) {
    TfItem it;
    CurveItem c;
    c.points = {{0.4, {1, 0.5f, 0}, 0.0}, {0.6, {1, 0.5f, 0}, 0.5}};
    c.shading = {0.2, 0.7, 0.3, 20};
    it.shape = c;
    TransferFunction tf;
    tf.items = {it};
    const Material m = tf.evaluate(0.6, 0.0, 1.0);
    const double tau = -std::log(0.5);
    EXPECT_NEAR(m.tau, tau, 1e-6);
    EXPECT_NEAR(m.emission.r, tau * 0.2, 1e-6);
    EXPECT_NEAR(m.diffuse.g, tau * 0.7 * 0.5, 1e-6);
    EXPECT_NEAR(m.specular.b, tau * 0.3, 1e-6);
    // Half way the opacity is interpolated linearly.
    EXPECT_NEAR(tf.evaluate(0.5, 0, 1.0).tau, -std::log(1 - 0.25), 1e-6);
    // Outside the first..last point range: not contained.
    EXPECT_TRUE(tf.evaluate(0.3, 0, 1.0).transparent());
    // Opacity 1 stays finite.
    std::get<CurveItem>(tf.items[0].shape).points[1].opacity = 1.0;
    EXPECT_TRUE(std::isfinite(tf.evaluate(0.6, 0, 1.0).tau));
}

TEST(ClassifyModel, TriangleContainmentAndRamp) {
    TfItem it;
    TriangleItem t;
    t.density = 0.5;
    t.half_width = 0.1;
    t.gradient_min = 0.1;
    t.gradient_max = 1.0;
    t.ramp = true;
    t.opacity = 0.8;
    it.shape = t;
    EXPECT_TRUE(item_contains(it, 0.5, 0.5));
    EXPECT_TRUE(item_contains(it, 0.549, 0.5));  // width at g = 0.5 is 0.05
    EXPECT_FALSE(item_contains(it, 0.56, 0.5));
    EXPECT_FALSE(item_contains(it, 0.5, 0.05));  // below gradient_min
    const double centre = -std::log(1 - 0.8), halfway = -std::log(1 - 0.4);
    EXPECT_NEAR(item_material(it, 0.5, 1.0, 1.0).tau, centre, 1e-6);
    EXPECT_NEAR(item_material(it, 0.55, 1.0, 1.0).tau, halfway, 1e-5);
}

TEST(ClassifyModel, GradientNeeds) {
    TransferFunction tf;
    tf.items = {box(0, 1, 0, 1, 1.0f, 0.5)};
    EXPECT_FALSE(tf.needs_gradient_length());
    EXPECT_FALSE(tf.needs_normals());
    tf.items[0] = box(0, 1, 0.2, 1, 1.0f, 0.5);
    EXPECT_TRUE(tf.needs_gradient_length());
    std::get<BoxItem>(tf.items[0].shape).diffuse = {0.5f, 0.5f, 0.5f};
    EXPECT_TRUE(tf.needs_normals());
}

TEST(ClassifyMaterialTable, MatchesExactEvaluationAtBinCentres) {
    TransferFunction tf;
    tf.items = {box(0.2, 0.6, 0.1, 0.9, 1.0f, 0.5), box(0.4, 0.8, 0, 1, 0.25f, 2.0)};
    const MaterialTable t(tf, 1.0, 256, 256);
    for (int i = 0; i < 256; i += 5) {
        for (int j = 0; j < 256; j += 7) {
            const Material exact = tf.evaluate(i / 255.0, j / 255.0, 1.0);
            const Material& m = t.lookup(float(i / 255.0), float(j / 255.0));
            EXPECT_EQ(m.tau, exact.tau);
            EXPECT_EQ(m.emission.r, exact.emission.r);
        }
    }
    // A TF without gradient dependence gets one gradient bin.
    TransferFunction flat;
    flat.items = {box(0.2, 0.6, 0, 1, 1.0f, 0.5)};
    EXPECT_EQ(default_gradient_bins(flat), 1);
    EXPECT_EQ(default_density_bins(flat, DensityDomain{}), 256);
}

TEST(ClassifyModel, ACurveOfManyPointsEvaluatesAsItsFewPointTwin) {
    // The hat 0 at 0.3, 0.8 at 0.5, 0 at 0.7, once as 3 points and once sampled at 20001
    // points on it (and zero outside): the binary searches over the points find the same
    // segment a linear scan would, so both classify alike.
    TfItem few, many;
    CurveItem a, b;
    a.points = {CurvePoint{0.3, {1, 1, 1}, 0}, CurvePoint{0.5, {1, 1, 1}, 0.8},
                CurvePoint{0.7, {1, 1, 1}, 0}};
    const auto hat = [](double d) {
        return d <= 0.3 || d >= 0.7 ? 0.0 : 0.8 * (1 - std::fabs(d - 0.5) / 0.2);
    };
    const int n = 20001;
    for (int i = 0; i < n; ++i) {
        const double d = double(i) / (n - 1);
        b.points.push_back(CurvePoint{d, {1, 1, 1}, hat(d)});
    }
    few.shape = a;
    many.shape = b;
    TransferFunction tf_few, tf_many;
    tf_few.items = {few};
    tf_many.items = {many};
    for (int i = 0; i <= 1000; ++i) {
        const double d = i / 1000.0;
        EXPECT_NEAR(tf_many.evaluate(d, 0.5, 1.0).tau, tf_few.evaluate(d, 0.5, 1.0).tau, 1e-4) << d;
    }
    const Visibility vf(tf_few), vm(tf_many);
    for (int i = 0; i < 100; ++i) {
        const float d0 = float(i) / 100.0f, d1 = d0 + 0.01f;
        EXPECT_EQ(vm.any_visible(d0, d1, 0.0f, 1.0f), vf.any_visible(d0, d1, 0.0f, 1.0f)) << d0;
    }
    EXPECT_EQ(b.first_at_or_above(-1.0), 0u);
    EXPECT_EQ(b.first_at_or_above(0.5), size_t(n / 2));
    EXPECT_EQ(b.first_at_or_above(2.0), size_t(n));
}

TEST(ClassifyVisibility, RectangleQueries) {
    TransferFunction tf;
    tf.items = {box(0.30, 0.301, 0.5, 0.6, 0.0f, 1.0),  // narrow, between bin centres
                box(0.7, 0.8, 0, 1, 0.0f, 0.0)};        // transparent: never visible
    const Visibility v(tf);
    EXPECT_TRUE(v.any_visible(0.2f, 0.4f, 0.0f, 1.0f));
    EXPECT_TRUE(v.any_visible(0.3005f, 0.3005f, 0.55f, 0.55f));
    EXPECT_FALSE(v.any_visible(0.0f, 0.25f, 0.0f, 1.0f));
    EXPECT_FALSE(v.any_visible(0.2f, 0.4f, 0.7f, 1.0f));
    EXPECT_FALSE(v.any_visible(0.65f, 0.85f, 0.0f, 1.0f));
    EXPECT_TRUE(v.visible(0.3005f, 0.55f));
    EXPECT_FALSE(v.visible(0.75f, 0.5f));
    // Conservative: every exactly visible sample lies in a visible rectangle around it.
    for (int i = 0; i <= 1000; ++i) {
        const float d = float(i) / 1000.0f;
        for (int j = 0; j <= 20; ++j) {
            const float g = float(j) / 20.0f;
            if (v.visible(d, g)) {
                EXPECT_TRUE(v.any_visible(d, d, g, g)) << d << " " << g;
            }
        }
    }
    TransferFunction none;
    EXPECT_TRUE(Visibility(none).nothing_visible());
}

}  // namespace vvis
