#include <gtest/gtest.h>

#include <cmath>

#include "classify/suggest.h"

namespace vvis {

// Two nested spheres, background 0, outer shell 100, core 200, with smooth (tanh) edges
// of width 1 voxel, radii 26 and 13 voxels in a 64^3 volume.
static Volume nested_spheres() {
    Volume v({64, 64, 64}, VoxelType::UInt8);
    uint8_t* p = v.voxels<uint8_t>();
    for (int k = 0; k < 64; ++k)
        for (int j = 0; j < 64; ++j)
            for (int i = 0; i < 64; ++i) {
                const double r = std::sqrt((i - 31.5) * (i - 31.5) + (j - 31.5) * (j - 31.5) +
                                           (k - 31.5) * (k - 31.5));
                const double outer = 0.5 * (1 - std::tanh((r - 26) / 1.0));
                const double inner = 0.5 * (1 - std::tanh((r - 13) / 1.0));
                p[v.index(i, j, k)] = uint8_t(std::lround(100 * outer + 100 * inner));
            }
    v.update_value_range();
    return v;
}

TEST(ClassifySuggest, NestedSpheresGiveBothBoundaries) {
    const Volume v = nested_spheres();
    ASSERT_EQ(v.value_max(), 200);
    const int bins = 64;  // 3.125 stored values per bin
    const double bin_width = 200.0 / bins;
    const std::vector<IsovalueSuggestion> s = suggest_isovalues(v, 2, bins);
    ASSERT_EQ(s.size(), 2u);
    std::vector<double> values = {s[0].stored, s[1].stored};
    std::sort(values.begin(), values.end());
    // The boundaries lie half way between the materials: 50 and 150.
    EXPECT_NEAR(values[0], 50, bin_width);
    EXPECT_NEAR(values[1], 150, bin_width);
    EXPECT_EQ(s[0].score, 1.0);
}

TEST(ClassifySuggest, ConstantVolumeHasNoSuggestion) {
    Volume v({8, 8, 8}, VoxelType::UInt8);
    v.update_value_range();
    EXPECT_TRUE(suggest_isovalues(v).empty());
    EXPECT_TRUE(automatic_transfer_function(v).items.empty());
}

TEST(ClassifySuggest, TransferFunctionHasOneItemPerSuggestion) {
    const Volume v = nested_spheres();
    const TransferFunction tf = automatic_transfer_function(v);
    EXPECT_GE(tf.items.size(), 2u);
    EXPECT_NO_THROW(tf.validate("auto"));
}

}  // namespace vvis
