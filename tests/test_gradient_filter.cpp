// The fourth-order gradient filter (core/gradient.h) against polynomials it must differentiate
// exactly, the central stencils it falls back to, and the Marschner-Lobb signal's own normals.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "classify/tf_presets.h"
#include "classify/tf_xml.h"
#include "core/generators.h"
#include "core/gradient.h"
#include "core/metrics.h"
#include "core/progress.h"
#include "cpu/registry.h"

namespace vvis {

namespace {

struct double3 {
    double x = 0, y = 0, z = 0;
};

// c0 + c1 t + ... + c4 t^4 and its derivative.
struct Quartic {
    double c[5];
    double at(double t) const { return c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * c[4]))); }
    double slope(double t) const { return c[1] + t * (2 * c[2] + t * (3 * c[3] + t * 4 * c[4])); }
};

// Float volume of value p(i) + q(j) + r(k) over voxel indices (small integers and quarters:
// exact in float); density = (value - min) / (max - min).
Volume quartic_volume(const Dims& n, const Spacing& sp, const Quartic q[3]) {
    Volume vol(n, VoxelType::Float32, sp);
    for (int64_t k = 0; k < n.z; ++k)
        for (int64_t j = 0; j < n.y; ++j)
            for (int64_t i = 0; i < n.x; ++i)
                vol.voxels<float>()[vol.index(i, j, k)] =
                    float(q[0].at(double(i)) + q[1].at(double(j)) + q[2].at(double(k)));
    vol.update_value_range();
    return vol;
}

// The Marschner-Lobb function's gradient at voxel (i, j, k) of an n^3 grid (make_marschner_lobb
// samples unit coordinates -1 + 2 i / (n - 1)), by central differences of the function itself
// with h = 1e-5: only its direction is compared.
double3 marschner_lobb_gradient(int64_t n, int64_t i, int64_t j, int64_t k) {
    const auto u = [&](int64_t t) { return -1.0 + 2.0 * double(t) / double(n - 1); };
    const double x = u(i), y = u(j), z = u(k), h = 1e-5;
    return {(marschner_lobb(x + h, y, z) - marschner_lobb(x - h, y, z)) / (2 * h),
            (marschner_lobb(x, y + h, z) - marschner_lobb(x, y - h, z)) / (2 * h),
            (marschner_lobb(x, y, z + h) - marschner_lobb(x, y, z - h)) / (2 * h)};
}

}  // namespace

// Fourth-order gradients of p(i) + q(j) + r(k) against the polynomials' derivatives: exact
// (up to the half storage) at every voxel, or at every voxel off the faces when faces = false;
// returns the worst error of central differences at the same voxels.
double expect_fourth_order_exact(const Quartic q[3], bool faces) {
    const Dims n{7, 6, 8};
    const Spacing sp{0.5, 2, 1.5};
    const Volume vol = quartic_volume(n, sp, q);
    const double range = vol.value_max() - vol.value_min();
    const GradientField g = compute_gradients(vol, GradientFilter::FourthOrder);
    const GradientField c = compute_gradients(vol);
    EXPECT_EQ(g.filter, GradientFilter::FourthOrder);
    EXPECT_EQ(c.filter, GradientFilter::Central);
    const auto inside = [&](int64_t t, int64_t len) { return faces || (t > 0 && t < len - 1); };
    double central_worst = 0;
    for (int64_t k = 0; k < n.z; ++k)
        for (int64_t j = 0; j < n.y; ++j)
            for (int64_t i = 0; i < n.x; ++i) {
                SCOPED_TRACE(testing::Message() << i << " " << j << " " << k);
                const double e[3] = {q[0].slope(double(i)) / range / sp.x,
                                     q[1].slope(double(j)) / range / sp.y,
                                     q[2].slope(double(k)) / range / sp.z};
                const float3 a = g.at(i, j, k), b = c.at(i, j, k);
                const float got[3] = {a.x, a.y, a.z}, central[3] = {b.x, b.y, b.z};
                const bool in[3] = {inside(i, n.x), inside(j, n.y), inside(k, n.z)};
                for (int axis = 0; axis < 3; ++axis) {
                    if (!in[axis]) continue;
                    // Up to the field's half storage (within 2^-11 of the value, gradient.h).
                    EXPECT_NEAR(got[axis], e[axis], 5e-4 * std::fabs(e[axis]) + 1e-9) << axis;
                    central_worst = std::max(central_worst, std::fabs(central[axis] - e[axis]));
                }
            }
    return central_worst;
}

TEST(GradientFilter, FourthOrderIsExactForQuarticsInsideAndCubicsOnTheFaces) {
    // The five-point formulas (inside and one voxel from a face) are exact for polynomials of
    // degree 4, the four-point one on the faces for degree 3. Central differences are not
    // (inside they miss h^2/6 of the third derivative, more at the faces), so the test tells
    // the two apart.
    const Quartic quartic[3] = {{{0, 3, -2, 1, 1}}, {{5, 0, 4, -1, 0.5}}, {{0, -7, 0, 2, -0.25}}};
    EXPECT_GT(expect_fourth_order_exact(quartic, false), 0.01)
        << "central differences miss the cubic and quartic terms";
    const Quartic cubic[3] = {{{0, 3, -2, 1, 0}}, {{5, 0, 4, -1, 0}}, {{0, -7, 0, 2, 0}}};
    EXPECT_GT(expect_fourth_order_exact(cubic, true), 1e-3);
}

TEST(GradientFilter, FourthOrderFallsBackToCentralOnShortAxes) {
    // Axes of 1..4 voxels have no five-point stencil: the central ones, bit for bit.
    const Volume ml = make_marschner_lobb(9, VoxelType::UInt8);
    for (int64_t len = 1; len <= 4; ++len) {
        SCOPED_TRACE(len);
        Volume cut({len, 9, len == 4 ? 9 : 1}, VoxelType::UInt8, {1, 0.5, 2});
        for (int64_t k = 0; k < cut.dims().z; ++k)
            for (int64_t j = 0; j < 9; ++j)
                for (int64_t i = 0; i < len; ++i)
                    cut.voxels<uint8_t>()[cut.index(i, j, k)] =
                        ml.voxels<uint8_t>()[ml.index(i, j, k)];
        cut.update_value_range();
        const GradientField four = compute_gradients(cut, GradientFilter::FourthOrder);
        const GradientField central = compute_gradients(cut);
        bool y_differs = false;
        for (size_t v = 0; v < four.count(); ++v) {
            EXPECT_EQ(four.at(v).x, central.at(v).x) << v;
            if (cut.dims().z == 1) {
                EXPECT_EQ(four.at(v).z, 0.0f) << v;
            }
            y_differs |= four.at(v).y != central.at(v).y;
        }
        EXPECT_TRUE(y_differs) << "along y (9 voxels) the five-point stencils apply";
    }
}

TEST(GradientFilter, FourthOrderAtLeastHalvesTheNormalErrorOnMarschnerLobb) {
    // Normals at the voxels of a float 64^3 Marschner-Lobb grid (no quantisation) against the
    // function's own: the mean angle where |grad| exceeds 10 % of its maximum. Central
    // differences err most at the finest rings and on the faces (the three-point one-sided
    // stencil); the five-point formulas much less.
    const int64_t n = 64;
    const Volume vol = make_marschner_lobb(n, VoxelType::Float32);
    const GradientField f[2] = {compute_gradients(vol),
                                compute_gradients(vol, GradientFilter::FourthOrder)};
    std::vector<double3> exact(size_t(n * n * n));
    double emax = 0;
    for (int64_t k = 0; k < n; ++k)
        for (int64_t j = 0; j < n; ++j)
            for (int64_t i = 0; i < n; ++i) {
                const double3 e = marschner_lobb_gradient(n, i, j, k);
                exact[vol.index(i, j, k)] = e;
                emax = std::max(emax, std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z));
            }
    double angle[2] = {0, 0};
    long count = 0;
    for (size_t v = 0; v < exact.size(); ++v) {
        const double3 e = exact[v];
        const double el = std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z);
        if (el < 0.1 * emax) continue;
        ++count;
        for (int m = 0; m < 2; ++m) {
            const float3 g = f[m].at(v);
            const double dot = (g.x * e.x + g.y * e.y + g.z * e.z) / (f[m].length_at(v) * el);
            angle[m] += std::acos(std::clamp(dot, -1.0, 1.0));
        }
    }
    ASSERT_GT(count, 10000);
    const double central = angle[0] / double(count), fourth = angle[1] / double(count);
    std::printf("mean normal error on ML 64^3: central %.4f rad, fourth order %.4f rad\n", central,
                fourth);
    EXPECT_LT(fourth, 0.5 * central);
}

TEST(GradientFilter, ConstantVolumeAndThreadInvariance) {
    const GradientField g = compute_gradients(make_constant({7, 5, 6}, VoxelType::UInt16, 1234),
                                              GradientFilter::FourthOrder);
    for (size_t v = 0; v < g.count(); ++v) EXPECT_EQ(g.length_at(v), 0.0f);
    EXPECT_EQ(g.max_length, 0.0f);
    set_progress_enabled(false);
    const Volume vol = make_marschner_lobb(41, VoxelType::UInt16);
    GradientField one, two;
    tbb::task_arena(1).execute([&] { one = compute_gradients(vol, GradientFilter::FourthOrder); });
    tbb::task_arena(2).execute([&] { two = compute_gradients(vol, GradientFilter::FourthOrder); });
    set_progress_enabled(true);
    ASSERT_EQ(one.count(), two.count());
    EXPECT_EQ(
        std::memcmp(one.packed.data(), two.packed.data(), one.packed.size() * sizeof(uint16_t)), 0);
    EXPECT_EQ(one.max_length, two.max_length);
    EXPECT_GT(one.max_length, 0.0f);
}

TEST(GradientFilter, Names) {
    GradientFilter f = GradientFilter::Central;
    ASSERT_TRUE(parse_gradient_filter("fourth-order", &f));
    EXPECT_EQ(f, GradientFilter::FourthOrder);
    EXPECT_STREQ(gradient_filter_name(f), "fourth-order");
    ASSERT_TRUE(parse_gradient_filter("central", &f));
    EXPECT_EQ(f, GradientFilter::Central);
    EXPECT_STREQ(gradient_filter_name(f), "central");
    EXPECT_FALSE(parse_gradient_filter("sobel", &f));
    EXPECT_EQ(f, GradientFilter::Central);
    EXPECT_NE(std::string(gradient_filter_names()).find("fourth-order"), std::string::npos);
}

TEST(GradientFilter, FourthOrderBringsTheReferenceCloserToTheSignal) {
    // Marschner-Lobb 64^3 (uint8) under the bench's lit ramp TF, against the reference that
    // samples the continuous function and its gradient (reference --analytic ml). The shading
    // error dominates the exact reference on the grid, so better voxel normals bring it closer
    // to the signal. Measured here (96^2, azimuth 30): 22.22 -> 23.99 dB; at 128^3 and 256^2,
    // azimuth 0 / 30 / 60 / 135: 27.06 -> 33.28, 25.33 -> 31.38, 26.47 -> 28.09, 25.99 -> 26.80.
    // The shear-warp gains only at some views (bench/results/shearwarp-512.md, session 10),
    // so it is printed, not asserted.
    register_cpu_renderers();
    set_progress_enabled(false);
    const Volume vol = make_marschner_lobb(64);
    const TransferFunction tf = parse_transfer_function(marschner_lobb_ramp_tf_xml(), "ramp");
    View view;
    view.width = view.height = 96;
    view.elevation = 20;
    view.azimuth = 30;
    RenderSettings analytic;
    analytic.analytic = "ml";
    SceneOptions so;
    const Scene central = prepare_scene(vol, tf, so);
    so.gradient_filter = GradientFilter::FourthOrder;
    const Scene fourth = prepare_scene(vol, tf, so);
    ASSERT_TRUE(central.gradients && fourth.gradients);
    EXPECT_EQ(fourth.gradients->filter, GradientFilter::FourthOrder);
    // Gradients of another filter are not reused.
    so.gradients = central.gradients;
    EXPECT_NE(prepare_scene(vol, tf, so).gradients, central.gradients);
    so.gradients = fourth.gradients;
    EXPECT_EQ(prepare_scene(vol, tf, so).gradients, fourth.gradients);

    const Image truth = create_renderer("reference")->render(central, view, analytic, nullptr);
    double gain[2];
    const char* names[2] = {"reference", "shearwarp"};
    for (int r = 0; r < 2; ++r) {
        const double c = psnr(create_renderer(names[r])->render(central, view, {}, nullptr), truth);
        const double f = psnr(create_renderer(names[r])->render(fourth, view, {}, nullptr), truth);
        std::printf("%s against the signal: central %.2f dB, fourth order %.2f dB\n", names[r], c,
                    f);
        gain[r] = f - c;
    }
    set_progress_enabled(true);
    EXPECT_GT(gain[0], 1.0);
}

}  // namespace vvis
