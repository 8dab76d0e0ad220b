#include <gtest/gtest.h>

#include <cmath>

#include "classify/suggest.h"
#include "test_util.h"

namespace vvis {

using test::nested_spheres_volume;

TEST(ClassifySuggest, NestedSpheresGiveBothBoundaries) {
    const Volume v = nested_spheres_volume();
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
    const Volume v = nested_spheres_volume();
    const TransferFunction tf = automatic_transfer_function(v);
    EXPECT_GE(tf.items.size(), 2u);
    EXPECT_NO_THROW(tf.validate("auto"));
}

}  // namespace vvis
