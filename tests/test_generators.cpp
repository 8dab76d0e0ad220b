#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>

#include "core/generators.h"

namespace vvis {

namespace {
constexpr double kPi = 3.14159265358979323846;

template <class T>
int64_t count_equal(const Volume& vol, T value) {
    int64_t n = 0;
    const T* p = vol.voxels<T>();
    for (int64_t v = 0; v < vol.voxel_count(); ++v) n += p[v] == value;
    return n;
}
}  // namespace

TEST(Generators, MarschnerLobbExactValues) {
    // Origin: r = 0, cos(2 pi 6 cos 0) = 1, sin 0 = 0 -> (1 + 0.25 * 2) / 2.5 = 0.6.
    EXPECT_DOUBLE_EQ(marschner_lobb(0, 0, 0), 0.6);
    // z = 1: 1 - sin(pi/2) = 0 -> 0.5 / 2.5 = 0.2; z = -1: (2 + 0.5) / 2.5 = 1.
    EXPECT_NEAR(marschner_lobb(0, 0, 1), 0.2, 1e-15);
    EXPECT_NEAR(marschner_lobb(0, 0, -1), 1.0, 1e-15);
    // r = 1: cos(pi/2) = 0 -> rho_r = 1 as at the origin.
    EXPECT_NEAR(marschner_lobb(1, 0, 0), 0.6, 1e-12);
    EXPECT_NEAR(marschner_lobb(0.6, 0.8, 0), 0.6, 1e-12);
    // cos(pi r / 2) = 1/12 makes rho_r = cos(pi) = -1: (1 + 0) / 2.5 = 0.4.
    const double r = 2.0 / kPi * std::acos(1.0 / 12.0);
    EXPECT_NEAR(marschner_lobb(r, 0, 0), 0.4, 1e-12);
}

TEST(Generators, MarschnerLobbRangeAndSamples) {
    const Volume u8 = make_marschner_lobb(41, VoxelType::UInt8);
    EXPECT_EQ(u8.dims(), (Dims{41, 41, 41}));
    // Voxel 20 is at coordinate 0, voxel 0 at -1, voxel 40 at +1.
    EXPECT_EQ(u8.voxels<uint8_t>()[u8.index(20, 20, 20)], 153);  // round(0.6 * 255)
    EXPECT_EQ(u8.voxels<uint8_t>()[u8.index(20, 20, 0)], 255);   // z = -1: rho = 1
    EXPECT_EQ(u8.voxels<uint8_t>()[u8.index(20, 20, 40)], 51);   // z = 1: rho = 0.2
    EXPECT_GE(u8.value_min(), 0);
    EXPECT_LE(u8.value_max(), 255);
    EXPECT_GT(u8.value_max() - u8.value_min(), 200);

    const Volume f = make_marschner_lobb(17, VoxelType::Float32);
    EXPECT_GE(f.value_min(), 0.0);
    EXPECT_LE(f.value_max(), 1.0);
    for (int64_t k = 0; k < 17; k += 3)
        for (int64_t j = 0; j < 17; j += 5)
            for (int64_t i = 0; i < 17; i += 2) {
                const double x = -1 + 2.0 * i / 16, y = -1 + 2.0 * j / 16, z = -1 + 2.0 * k / 16;
                EXPECT_FLOAT_EQ(f.voxels<float>()[f.index(i, j, k)],
                                float(marschner_lobb(x, y, z)));
            }
    const Volume u16 = make_marschner_lobb(9, VoxelType::UInt16);
    EXPECT_EQ(u16.voxels<uint16_t>()[u16.index(4, 4, 4)], 39321);  // round(0.6 * 65535)
}

TEST(Generators, SmoothBall) {
    EXPECT_EQ(smooth_ball(0, 10, 0), 1.0);
    EXPECT_EQ(smooth_ball(10, 10, 0), 1.0);
    EXPECT_EQ(smooth_ball(10.01, 10, 0), 0.0);
    EXPECT_DOUBLE_EQ(smooth_ball(10, 10, 2), 0.5);
    EXPECT_DOUBLE_EQ(smooth_ball(10.5, 10, 2), 0.25);
    EXPECT_EQ(smooth_ball(11, 10, 2), 0.0);
    EXPECT_EQ(smooth_ball(9, 10, 2), 1.0);
}

TEST(Generators, SphereVoxelCountIsPlausible) {
    const double radius = 20;
    const Volume s = make_sphere({64, 64, 64}, VoxelType::UInt8, radius, 200, 10);
    const int64_t inside = count_equal<uint8_t>(s, 200);
    const double ball = 4.0 / 3.0 * kPi * radius * radius * radius;  // 33510
    EXPECT_NEAR(double(inside), ball, 0.01 * ball);
    EXPECT_EQ(inside + count_equal<uint8_t>(s, 10), s.voxel_count());

    // Smooth: centre and corners exact, intermediate values only within the shell.
    const Volume sm = make_sphere({33, 33, 33}, VoxelType::Float32, 10, 1.0, 0.0, 4.0);
    const float* p = sm.voxels<float>();
    EXPECT_EQ(p[sm.index(16, 16, 16)], 1.0f);
    EXPECT_EQ(p[sm.index(0, 0, 0)], 0.0f);
    EXPECT_FLOAT_EQ(p[sm.index(26, 16, 16)], 0.5f);  // r = 10 exactly
    EXPECT_FLOAT_EQ(p[sm.index(27, 16, 16)], 0.25f);
}

TEST(Generators, NestedSpheres) {
    const Volume v = make_nested_spheres({48, 48, 48}, VoxelType::UInt16, 20, 10, 1000, 3000, 0);
    const int64_t inner = count_equal<uint16_t>(v, 3000);
    const int64_t shell = count_equal<uint16_t>(v, 1000);
    const double ball_inner = 4.0 / 3.0 * kPi * 1000, ball_outer = 4.0 / 3.0 * kPi * 8000;
    EXPECT_NEAR(double(inner), ball_inner, 0.03 * ball_inner);
    EXPECT_NEAR(double(shell), ball_outer - ball_inner, 0.02 * (ball_outer - ball_inner));
    EXPECT_EQ(inner + shell + count_equal<uint16_t>(v, 0), v.voxel_count());
    EXPECT_EQ(v.voxels<uint16_t>()[v.index(24, 24, 24)], 3000);
    EXPECT_EQ(v.value_max(), 3000);
}

TEST(Generators, ConstantAndRamp) {
    const Volume c = make_constant({3, 4, 5}, VoxelType::Int16, -7, {1, 2, 3});
    EXPECT_EQ(count_equal<int16_t>(c, -7), 60);
    EXPECT_EQ(c.spacing(), (Spacing{1, 2, 3}));
    const Volume clamped = make_constant({2, 2, 2}, VoxelType::UInt8, 300);
    EXPECT_EQ(clamped.value_max(), 255);

    const Volume r = make_ramp({4, 3, 2}, VoxelType::Float32, {0.5, 2, 3}, 1, 0.5, 0.25, 10);
    EXPECT_EQ(r.voxels<float>()[r.index(3, 2, 1)], 10 + 1.5f + 2.0f + 0.75f);
    EXPECT_EQ(r.voxels<float>()[0], 10.0f);
}

TEST(Generators, NoiseIsReproducibleBySeed) {
    const Dims d{32, 16, 8};
    const Volume a = make_noise(d, VoxelType::UInt8, 42);
    const Volume b = make_noise(d, VoxelType::UInt8, 42);
    const Volume c = make_noise(d, VoxelType::UInt8, 43);
    EXPECT_EQ(std::memcmp(a.bytes(), b.bytes(), a.byte_count()), 0);
    EXPECT_NE(std::memcmp(a.bytes(), c.bytes(), a.byte_count()), 0);
    // Independent of the thread count (one stream per slice).
    Volume one, two;
    tbb::task_arena(1).execute([&] { one = make_noise(d, VoxelType::Float32, 7, -1, 1); });
    tbb::task_arena(2).execute([&] { two = make_noise(d, VoxelType::Float32, 7, -1, 1); });
    EXPECT_EQ(std::memcmp(one.bytes(), two.bytes(), one.byte_count()), 0);
    EXPECT_GE(one.value_min(), -1.0);
    EXPECT_LE(one.value_max(), 1.0);
    double mean = 0;
    for (int64_t v = 0; v < one.voxel_count(); ++v) mean += one.voxels<float>()[v];
    mean /= double(one.voxel_count());
    EXPECT_NEAR(mean, 0.0, 0.05);  // 4096 uniforms: standard error 0.009
    // Slices differ from each other.
    EXPECT_NE(std::memcmp(a.bytes(), a.bytes() + 32 * 16, 32 * 16), 0);
}

}  // namespace vvis
