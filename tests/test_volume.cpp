#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/volume.h"

namespace vvis {

TEST(Volume, IndexIsXFastest) {
    Volume v({4, 3, 2}, VoxelType::UInt8);
    EXPECT_EQ(v.index(0, 0, 0), 0u);
    EXPECT_EQ(v.index(1, 0, 0), 1u);
    EXPECT_EQ(v.index(0, 1, 0), 4u);
    EXPECT_EQ(v.index(0, 0, 1), 12u);
    EXPECT_EQ(v.index(3, 2, 1), 23u);
    EXPECT_EQ(v.byte_count(), 24u);
}

TEST(Volume, IndexMathIs64Bit) {
    // A 2048^3 grid has 2^33 voxels; the index of its last voxel must not wrap.
    const Dims d{2048, 2048, 2048};
    const int64_t count = checked_voxel_count(d, VoxelType::UInt8, "f", "dims");
    EXPECT_EQ(count, int64_t(1) << 33);
}

TEST(Volume, DensityUInt8) {
    Volume v({2, 1, 1}, VoxelType::UInt8);
    v.voxels<uint8_t>()[0] = 0;
    v.voxels<uint8_t>()[1] = 255;
    v.update_value_range();
    EXPECT_FLOAT_EQ(v.density(0), 0.0f);
    EXPECT_FLOAT_EQ(v.density(1), 1.0f);
}

TEST(Volume, DensityUInt16BitsStored) {
    Volume v({2, 1, 1}, VoxelType::UInt16);
    v.voxels<uint16_t>()[0] = 4095;
    v.voxels<uint16_t>()[1] = 2048;
    v.set_bits_stored(12);
    v.update_value_range();
    EXPECT_FLOAT_EQ(v.density(0), 1.0f);
    EXPECT_NEAR(v.density(1), 2048.0 / 4095.0, 1e-7);
    EXPECT_EQ(v.density_high(), 4095.0);
}

TEST(Volume, DensitySignedUsesActualRange) {
    Volume v({3, 1, 1}, VoxelType::Int16);
    v.voxels<int16_t>()[0] = -1000;
    v.voxels<int16_t>()[1] = 0;
    v.voxels<int16_t>()[2] = 1000;
    v.update_value_range();
    EXPECT_EQ(v.value_min(), -1000);
    EXPECT_EQ(v.value_max(), 1000);
    EXPECT_FLOAT_EQ(v.density(0), 0.0f);
    EXPECT_FLOAT_EQ(v.density(1), 0.5f);
    EXPECT_FLOAT_EQ(v.density(2), 1.0f);
}

TEST(Volume, FloatIgnoresNaN) {
    Volume v({3, 1, 1}, VoxelType::Float32);
    v.voxels<float>()[0] = -2.0f;
    v.voxels<float>()[1] = std::numeric_limits<float>::quiet_NaN();
    v.voxels<float>()[2] = 2.0f;
    v.update_value_range();
    EXPECT_EQ(v.nan_count(), 1);
    EXPECT_EQ(v.value_min(), -2.0);
    EXPECT_EQ(v.value_max(), 2.0);
    EXPECT_EQ(v.density(1), 0.0f);
    EXPECT_FLOAT_EQ(v.density(2), 1.0f);
}

TEST(Volume, ConstantDataHasFiniteDensity) {
    Volume v({2, 2, 2}, VoxelType::Float32);
    for (int i = 0; i < 8; ++i) v.voxels<float>()[i] = 7.0f;
    v.update_value_range();
    EXPECT_TRUE(std::isfinite(v.density(0)));
}

TEST(Volume, CheckedCountRefusesOverflowAndNonPositive) {
    EXPECT_THROW(checked_voxel_count({100000, 100000, 100000}, VoxelType::UInt8, "f", "dims"),
                 InputError);
    EXPECT_THROW(checked_voxel_count({0, 1, 1}, VoxelType::UInt8, "f", "dims"), InputError);
    EXPECT_THROW(checked_voxel_count({-5, 1, 1}, VoxelType::UInt8, "f", "dims"), InputError);
    EXPECT_THROW(
        checked_voxel_count({int64_t(1) << 62, int64_t(1) << 62, 4}, VoxelType::UInt8, "f", "dims"),
        InputError);
    try {
        checked_voxel_count({100000, 100000, 100000}, VoxelType::UInt8, "head.dat", "Resolution");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("head.dat: Resolution"), std::string::npos);
    }
}

TEST(Volume, SpacingMustBeFinitePositive) {
    EXPECT_NO_THROW(check_spacing({1, 2, 3.5}, "f", "spacing"));
    EXPECT_THROW(check_spacing({1, 0, 1}, "f", "spacing"), InputError);
    EXPECT_THROW(check_spacing({1, -1, 1}, "f", "spacing"), InputError);
    EXPECT_THROW(check_spacing({1, std::nan(""), 1}, "f", "spacing"), InputError);
}

}  // namespace vvis
