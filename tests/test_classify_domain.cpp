// The material table's density domain: its bins span the densities the data takes, one bin per
// stored level for integer data with up to 4096 levels, so that a 16-bit scan whose values
// use a small part of 0..65535 is classified as exactly as 8-bit data. Then every renderer
// that reads the tables (raycast-1, raycast-preint, shearwarp) agrees with the exact
// `reference` on such data; before, its voxels fell into the first few of 256 bins over
// [0, 1], and a TF ramping within them rendered transparent.
#include <gtest/gtest.h>

#include <cmath>

#include "classify/classification.h"
#include "core/generators.h"
#include "core/metrics.h"
#include "cpu/registry.h"
#include "render_test_util.h"

namespace vvis {
namespace {

// The automatic TF's shape (vvis tf suggest) for an isovalue at density 0.0087: a lit
// ramp from 0 at density 0 to 0.3 there, back to 0 at 0.0287.
TransferFunction low_ramp_tf() {
    TfItem it;
    CurveItem c;
    c.points = {{0.0, {0.95f, 0.85f, 0.75f}, 0.0},
                {0.0087, {0.95f, 0.85f, 0.75f}, 0.3},
                {0.0287, {0.95f, 0.85f, 0.75f}, 0.0}};
    c.shading = {0.2, 0.7, 0.3, 20};
    it.shape = c;
    TransferFunction tf;
    tf.items = {it};
    return tf;
}

TEST(DensityDomain, FollowsTheStoredValues) {
    const Volume u8 = make_constant({2, 2, 2}, VoxelType::UInt8, 10);
    const DensityDomain d8 = density_domain(u8);
    EXPECT_EQ(d8.lo, 0.0);
    EXPECT_EQ(d8.hi, 1.0);
    EXPECT_EQ(d8.levels, 256);

    Volume u16 = make_constant({4, 2, 2}, VoxelType::UInt16, 600);
    u16.voxels<uint16_t>()[0] = 0;
    u16.voxels<uint16_t>()[1] = 2149;
    u16.update_value_range();
    const DensityDomain d16 = density_domain(u16);
    EXPECT_EQ(d16.lo, 0.0);
    EXPECT_DOUBLE_EQ(d16.hi, 2149.0 / 65535.0);
    EXPECT_EQ(d16.levels, 2150);

    const Volume f = make_noise({4, 4, 4}, VoxelType::Float32, 7, -1, 1);
    EXPECT_EQ(density_domain(f).levels, 0);
    // Constant 16-bit data has no span: the default domain.
    EXPECT_EQ(density_domain(make_constant({2, 2, 2}, VoxelType::UInt16, 5)).levels, 256);
}

TEST(DensityDomain, OneBinPerStoredLevelClassifiesEachValueExactly) {
    Volume v = make_constant({4, 2, 2}, VoxelType::UInt16, 600);
    v.voxels<uint16_t>()[0] = 0;
    v.voxels<uint16_t>()[1] = 2149;
    v.update_value_range();
    const TransferFunction tf = low_ramp_tf();
    const Classification c(tf, 1.0, density_domain(v));
    const MaterialTable& t = c.materials();
    ASSERT_EQ(t.density_bins(), 2150);
    for (int value = 0; value <= 2149; value += 7) {
        const float density = float(value / 65535.0);
        ASSERT_EQ(t.density_bin(density), value);
        const Material exact = tf.evaluate(double(value) / 65535.0, 0.5, 1.0);
        EXPECT_NEAR(t.lookup(density, 0).tau, exact.tau, 1e-6 * (1 + exact.tau)) << value;
    }
    // 8-bit data keeps 256 bins over [0, 1], one per value as before.
    EXPECT_EQ(Classification(tf, 1.0, DensityDomain{}).materials().density_bins(), 256);
}

TEST(DensityDomain, RenderersAgreeWithTheReferenceOnLowRange16BitData) {
    // A smooth 16-bit ball of values 0..60 of 0..65535 (densities 0..0.0009, all within the
    // first of 256 bins over [0, 1]) under the low ramp: a faint haze, alpha up to ~0.4.
    const Volume v = make_sphere({24, 24, 24}, VoxelType::UInt16, 8.0, 60, 0, 3.0);
    const Scene scene = prepare_scene(v, low_ramp_tf());
    register_cpu_renderers();
    const View view = test::view_at(30, 20, 48);
    RenderSettings s;
    const Image ref = create_renderer("reference")->render(scene, view, s, nullptr);
    double coverage = 0;
    for (size_t i = 3; i < ref.rgba.size(); i += 4) coverage += ref.rgba[i];
    ASSERT_GT(coverage, 100.0);  // the shell is in the picture
    // Measured: raycast-1 58.4, raycast-preint 49.4, shearwarp 50.2 dB. With the domain of
    // 8-bit data (256 bins over [0, 1], as 16-bit data had) raycast-1 and shearwarp give
    // 25.9 dB, the haze transparent; raycast-preint 47.0, as its table lookup is now
    // bilinear.
    for (const char* name : {"raycast-1", "raycast-preint", "shearwarp"}) {
        const Image img = create_renderer(name)->render(scene, view, s, nullptr);
        EXPECT_GT(psnr(img, ref), 38.0) << name;
    }
}

}  // namespace
}  // namespace vvis
