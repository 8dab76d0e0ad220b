#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/bricks.h"
#include "core/generators.h"
#include "core/gradient.h"
#include "core/progress.h"

namespace vvis {

namespace {
// Relative comparison for gradient components: exact up to the field's half storage,
// which rounds a component to within 2^-11 of itself (gradient.h), and float rounding.
void expect_close(float actual, double expected) {
    EXPECT_NEAR(actual, expected, 5e-4 * std::fabs(expected) + 1e-12);
}

GradientField gradients_with_threads(const Volume& vol, int threads) {
    tbb::task_arena arena(threads);
    GradientField g;
    arena.execute([&] { g = compute_gradients(vol); });
    return g;
}
}  // namespace

TEST(Gradient, HalvesRoundTripAndRoundToNearestEven) {
    // Every finite half decodes and encodes back to itself (normals and subnormals).
    for (uint32_t h = 0; h < 0x10000; ++h) {
        if ((h & 0x7c00) == 0x7c00) continue;  // infinities and NaN: never stored
        const float f = half_to_float(uint16_t(h));
        ASSERT_EQ(float_to_half(f), h == 0x8000 ? 0x8000 : h) << h;
    }
    EXPECT_EQ(half_to_float(0x3c00), 1.0f);
    EXPECT_EQ(half_to_float(0x0001), std::ldexp(1.0f, -24));  // the smallest subnormal
    EXPECT_EQ(half_to_float(0xc000), -2.0f);
#ifdef __FLT16_MAX__
    // Arbitrary floats round as the compiler's own _Float16 conversion does.
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> exponent(-30, 5);
    for (int n = 0; n < 200000; ++n) {
        const float f =
            std::ldexp(1.0f + float(rng() % (1u << 23)) / float(1u << 23), int(exponent(rng))) *
            (rng() % 2 ? 1.0f : -1.0f);
        const _Float16 ref = static_cast<_Float16>(f);
        uint16_t bits = 0;
        std::memcpy(&bits, &ref, 2);
        ASSERT_EQ(float_to_half(f), bits) << f;
    }
#endif
}

TEST(Gradient, AnisotropicLinearRampIsExactEverywhere) {
    // value = x + 0.5 y + 0.25 z in world units; all values are multiples of 1/8, exact in
    // float. Density = value / 11 (float data maps its min 0 .. max 11 to [0, 1]).
    const Spacing spacing{0.5, 2, 3};
    const Volume vol = make_ramp({7, 6, 5}, VoxelType::Float32, spacing, 1.0, 0.5, 0.25);
    ASSERT_EQ(vol.value_min(), 0.0);
    ASSERT_EQ(vol.value_max(), 3.0 + 5.0 + 3.0);
    const GradientField g = compute_gradients(vol);
    const double gx = 1.0 / 11, gy = 0.5 / 11, gz = 0.25 / 11;
    const double len = std::sqrt(gx * gx + gy * gy + gz * gz);
    for (int64_t k = 0; k < 5; ++k)
        for (int64_t j = 0; j < 6; ++j)
            for (int64_t i = 0; i < 7; ++i) {
                SCOPED_TRACE(testing::Message() << i << " " << j << " " << k);
                expect_close(g.at(i, j, k).x, gx);
                expect_close(g.at(i, j, k).y, gy);
                expect_close(g.at(i, j, k).z, gz);
                expect_close(g.length_at(i, j, k), len);
            }
    expect_close(g.max_length, len);
}

TEST(Gradient, EachAxisSeparatelyUInt8) {
    // value = 10 * index along one axis: density step 10/255 per voxel of spacing s.
    const Spacing spacing{0.5, 2, 3};
    for (int axis = 0; axis < 3; ++axis) {
        SCOPED_TRACE(axis);
        const double a[3] = {axis == 0 ? 10 / spacing.x : 0, axis == 1 ? 10 / spacing.y : 0,
                             axis == 2 ? 10 / spacing.z : 0};
        const Volume vol = make_ramp({6, 6, 6}, VoxelType::UInt8, spacing, a[0], a[1], a[2]);
        const GradientField g = compute_gradients(vol);
        const double s[3] = {spacing.x, spacing.y, spacing.z};
        const double expected = 10.0 / 255.0 / s[axis];
        for (size_t v = 0; v < g.count(); ++v) {
            const float c[3] = {g.at(v).x, g.at(v).y, g.at(v).z};
            for (int other = 0; other < 3; ++other) {
                if (other == axis) {
                    expect_close(c[other], expected);
                } else {
                    EXPECT_EQ(c[other], 0.0f);
                }
            }
            expect_close(g.length_at(v), expected);
        }
        expect_close(g.max_length, expected);
    }
}

TEST(Gradient, QuadraticShowsCentralAndOneSidedDifferences) {
    // value = i^2: central differences are exact for a parabola (2 i / s in voxel steps),
    // and so are the second-order one-sided ones at the borders: 0 and 18 / s.
    Volume vol({10, 1, 1}, VoxelType::UInt8, {0.5, 1, 1});
    for (int i = 0; i < 10; ++i) vol.voxels<uint8_t>()[i] = uint8_t(i * i);
    vol.update_value_range();
    const GradientField g = compute_gradients(vol);
    const double s = 0.5, unit = 1.0 / 255.0;
    expect_close(g.at(0, 0, 0).x, 0.0);
    for (int i = 1; i < 9; ++i) expect_close(g.at(i, 0, 0).x, 2.0 * i * unit / s);
    expect_close(g.at(9, 0, 0).x, 18 * unit / s);
    expect_close(g.max_length, 18 * unit / s);
    EXPECT_EQ(g.at(4, 0, 0).y, 0.0f);  // single voxel along y and z: derivative 0
    EXPECT_EQ(g.at(4, 0, 0).z, 0.0f);
}

TEST(Gradient, NegativeSlopeAndLength) {
    Volume vol({3, 3, 1}, VoxelType::UInt8);
    // density falls along x by 51/255 = 0.2 per voxel and rises along y by 0.2.
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i)
            vol.voxels<uint8_t>()[vol.index(i, j, 0)] = uint8_t(102 - 51 * i + 51 * j);
    vol.update_value_range();
    const GradientField g = compute_gradients(vol);
    expect_close(g.at(1, 1, 0).x, -0.2);
    expect_close(g.at(1, 1, 0).y, 0.2);
    expect_close(g.length_at(1, 1, 0), std::sqrt(0.08));
    expect_close(g.length_at(0, 2, 0), std::sqrt(0.08));
}

TEST(Gradient, ConstantVolumeHasZeroGradient) {
    const GradientField g = compute_gradients(make_constant({4, 5, 6}, VoxelType::UInt16, 1234));
    for (size_t v = 0; v < g.count(); ++v) EXPECT_EQ(g.length_at(v), 0.0f);
    EXPECT_EQ(g.max_length, 0.0f);
    EXPECT_EQ(g.byte_count(), (size_t(4 * 5 * 6) * 3 + 1) * 2) << "6 bytes per voxel";
}

TEST(Gradient, OneAndTwoThreadsGiveIdenticalResults) {
    set_progress_enabled(false);
    const Volume vol = make_marschner_lobb(41, VoxelType::UInt16);
    const GradientField one = gradients_with_threads(vol, 1);
    const GradientField two = gradients_with_threads(vol, 2);
    ASSERT_EQ(one.count(), two.count());
    EXPECT_EQ(
        std::memcmp(one.packed.data(), two.packed.data(), one.packed.size() * sizeof(uint16_t)), 0);
    EXPECT_EQ(one.max_length, two.max_length);
    EXPECT_GT(one.max_length, 0.0f);
    set_progress_enabled(true);
}

TEST(Gradient, NaNVoxelsCountAsDensityZero) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    Volume vol({3, 1, 1}, VoxelType::Float32);
    float* p = vol.voxels<float>();
    p[0] = 1, p[1] = nan, p[2] = 3;  // densities 0, 0 (NaN), 1
    vol.update_value_range();
    const GradientField g = compute_gradients(vol);
    // Second-order one-sided at the borders: (-3*0 + 4*0 - 1)/2 and (3*1 - 4*0 + 0)/2.
    expect_close(g.at(0, 0, 0).x, -0.5);
    expect_close(g.at(1, 0, 0).x, 0.5);
    expect_close(g.at(2, 0, 0).x, 1.5);

    // Scattered NaN in a larger field: every component finite.
    Volume big = make_marschner_lobb(16, VoxelType::Float32);
    std::mt19937 rng(3);
    for (int n = 0; n < 200; ++n) big.voxels<float>()[rng() % big.voxel_count()] = nan;
    big.update_value_range();
    const GradientField gb = compute_gradients(big);
    for (size_t v = 0; v < gb.count(); ++v) {
        ASSERT_TRUE(std::isfinite(gb.at(v).x) && std::isfinite(gb.at(v).y) &&
                    std::isfinite(gb.at(v).z) && std::isfinite(gb.length_at(v)))
            << v;
    }
    EXPECT_TRUE(std::isfinite(gb.max_length));
}

TEST(Bricks, KnownCaseExact) {
    // value = i + j + k on 16^3, bricks of 8: the apron reaches one voxel past each side.
    Volume vol({16, 16, 16}, VoxelType::UInt8);
    for (int k = 0; k < 16; ++k)
        for (int j = 0; j < 16; ++j)
            for (int i = 0; i < 16; ++i)
                vol.voxels<uint8_t>()[vol.index(i, j, k)] = uint8_t(i + j + k);
    vol.update_value_range();
    const BrickGrid grid = build_bricks(vol, nullptr, 8);
    ASSERT_EQ(grid.brick_dims(), (Dims{2, 2, 2}));
    EXPECT_FALSE(grid.has_gradients());
    const auto density = [](int v) { return float(double(v) * (1.0 / 255.0)); };
    // Brick (0,0,0): voxels 0..8 on each axis -> 0 .. 24.
    EXPECT_EQ(grid.brick(0, 0, 0).density_min, density(0));
    EXPECT_EQ(grid.brick(0, 0, 0).density_max, density(24));
    // Brick (1,0,0): i in 7..15, j, k in 0..8 -> 7 .. 31.
    EXPECT_EQ(grid.brick(1, 0, 0).density_min, density(7));
    EXPECT_EQ(grid.brick(1, 0, 0).density_max, density(31));
    // Brick (1,1,1): 7..15 on each axis -> 21 .. 45.
    EXPECT_EQ(grid.brick(1, 1, 1).density_min, density(21));
    EXPECT_EQ(grid.brick(1, 1, 1).density_max, density(45));
    EXPECT_EQ(grid.brick(1, 1, 1).density_max, vol.density(vol.index(15, 15, 15)));
    EXPECT_EQ(grid.brick(1, 1, 1).gradient_max, 0.0f);
    // Accessors by voxel.
    EXPECT_EQ(grid.brick_index_of_voxel(7, 0, 0), grid.brick_index(0, 0, 0));
    EXPECT_EQ(grid.brick_index_of_voxel(8, 15, 0), grid.brick_index(1, 1, 0));
    EXPECT_EQ(&grid.brick_at_voxel(9, 9, 9), &grid.brick(1, 1, 1));
}

TEST(Bricks, BoundEveryVoxelOfBrickAndApron) {
    // 21^3 with bricks of 8: the last brick on each axis has 5 voxels.
    const Volume vol = make_marschner_lobb(21, VoxelType::UInt8);
    const GradientField g = compute_gradients(vol);
    const BrickGrid grid = build_bricks(vol, &g, 8);
    ASSERT_EQ(grid.brick_dims(), (Dims{3, 3, 3}));
    EXPECT_TRUE(grid.has_gradients());
    const Dims n = vol.dims();
    for (int64_t bz = 0; bz < 3; ++bz)
        for (int64_t by = 0; by < 3; ++by)
            for (int64_t bx = 0; bx < 3; ++bx) {
                const BrickRange& b = grid.brick(bx, by, bz);
                float dmin = 2, dmax = -1, gmin = 1e30f, gmax = -1;
                for (int64_t k = grid.apron_begin(bz); k < grid.apron_end(bz, n.z); ++k)
                    for (int64_t j = grid.apron_begin(by); j < grid.apron_end(by, n.y); ++j)
                        for (int64_t i = grid.apron_begin(bx); i < grid.apron_end(bx, n.x); ++i) {
                            const float d = vol.density(vol.index(i, j, k));
                            const float l = g.length_at(i, j, k);
                            ASSERT_GE(d, b.density_min);
                            ASSERT_LE(d, b.density_max);
                            ASSERT_GE(l, b.gradient_min);
                            ASSERT_LE(l, b.gradient_max);
                            dmin = std::min(dmin, d), dmax = std::max(dmax, d);
                            gmin = std::min(gmin, l), gmax = std::max(gmax, l);
                        }
                // The bounds are tight: attained by some voxel.
                EXPECT_EQ(b.density_min, dmin);
                EXPECT_EQ(b.density_max, dmax);
                EXPECT_EQ(b.gradient_min, gmin);
                EXPECT_EQ(b.gradient_max, gmax);
            }
    EXPECT_EQ(grid.apron_begin(0), 0);
    EXPECT_EQ(grid.apron_end(2, 21), 21);
    EXPECT_EQ(grid.apron_begin(1), 7);
    EXPECT_EQ(grid.apron_end(1, 21), 17);
}

TEST(Bricks, TrilinearSamplesInsideBrickCellsAreBounded) {
    const Volume vol = make_marschner_lobb(20, VoxelType::Float32);
    const BrickGrid grid = build_bricks(vol, nullptr, 4);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto d = [&](int64_t i, int64_t j, int64_t k) {
        return double(vol.density(vol.index(i, j, k)));
    };
    for (int s = 0; s < 20000; ++s) {
        // A sample in the cells of brick (bx, by, bz): owned voxels up to the next brick's
        // first voxel.
        const double p[3] = {u(rng) * 19, u(rng) * 19, u(rng) * 19};
        const int64_t c[3] = {int64_t(p[0]), int64_t(p[1]), int64_t(p[2])};
        const double f[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
        double v = 0;
        for (int corner = 0; corner < 8; ++corner) {
            const int dx = corner & 1, dy = (corner >> 1) & 1, dz = corner >> 2;
            const double w =
                (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]);
            v += w * d(c[0] + dx, c[1] + dy, c[2] + dz);
        }
        const BrickRange& b = grid.brick_at_voxel(c[0], c[1], c[2]);
        ASSERT_GE(v, b.density_min - 1e-9);
        ASSERT_LE(v, b.density_max + 1e-9);
    }
}

}  // namespace vvis
