#include <gtest/gtest.h>

#include <cmath>

#include "classify/suggest.h"
#include "core/generators.h"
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

// Two flux maxima whose refinement lands on the same boundary gave the same isovalue twice
// (the 8^3 test sphere: 22.4121 ranked 1 and 2); now they are one suggestion.
TEST(ClassifySuggest, SuggestionsAreDistinct) {
    for (int n : {8, 16, 32}) {
        const std::vector<IsovalueSuggestion> s = suggest_isovalues(make_test_sphere(n), 4);
        ASSERT_FALSE(s.empty()) << n;
        for (size_t i = 0; i < s.size(); ++i)
            for (size_t j = i + 1; j < s.size(); ++j)
                EXPECT_GT(std::fabs(s[i].stored - s[j].stored), 255.0 / 256.0) << n;
    }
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
