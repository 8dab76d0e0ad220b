// Empty-space leaping (Scene::brick_leap): the chessboard distance transform against brute
// force, and raycast-1 images that leaping must leave exactly as they are.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>

#include "core/metrics.h"
#include "cpu/registry.h"
#include "render_test_util.h"

namespace vvis {
namespace {

TEST(CpuLeap, ChessboardDistancesMatchBruteForce) {
    const Dims dims{9, 7, 5};
    std::mt19937 rng(7);
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<uint8_t> visible(size_t(dims.count()));
        const int every = 2 + trial * 3;  // from dense to a handful of visible bricks
        for (uint8_t& v : visible) v = rng() % unsigned(every) == 0;
        const std::vector<uint8_t> d = chessboard_distances(visible, dims);
        ASSERT_EQ(d.size(), visible.size());
        for (int64_t z = 0; z < dims.z; ++z)
            for (int64_t y = 0; y < dims.y; ++y)
                for (int64_t x = 0; x < dims.x; ++x) {
                    int best = 255;
                    for (int64_t k = 0; k < dims.z; ++k)
                        for (int64_t j = 0; j < dims.y; ++j)
                            for (int64_t i = 0; i < dims.x; ++i)
                                if (visible[size_t(i + dims.x * (j + dims.y * k))])
                                    best = std::min<int>(
                                        best, int(std::max({std::abs(i - x), std::abs(j - y),
                                                            std::abs(k - z)})));
                    ASSERT_EQ(int(d[size_t(x + dims.x * (y + dims.y * z))]), best)
                        << "brick " << x << "," << y << "," << z << " trial " << trial;
                }
    }
    const std::vector<uint8_t> none(size_t(dims.count()), 0);
    for (uint8_t v : chessboard_distances(none, dims)) EXPECT_EQ(v, 255);
}

// Three small balls far apart in a large empty volume: rays leap many bricks between them.
TEST(CpuLeap, LeapingLeavesRaycast1ImagesExactlyAsTheyAre) {
    Volume v({120, 96, 88}, VoxelType::UInt8);
    uint8_t* p = v.voxels<uint8_t>();
    const double centres[3][3] = {{15, 12, 10}, {100, 80, 70}, {60, 20, 75}};
    for (int64_t k = 0; k < 88; ++k)
        for (int64_t j = 0; j < 96; ++j)
            for (int64_t i = 0; i < 120; ++i) {
                double value = 0;
                for (const auto& c : centres) {
                    const double r = std::sqrt((i - c[0]) * (i - c[0]) + (j - c[1]) * (j - c[1]) +
                                               (k - c[2]) * (k - c[2]));
                    value = std::max(value, std::clamp(6.0 - r, 0.0, 1.0));
                }
                p[size_t(i + 120 * (j + 96 * k))] = uint8_t(std::lround(value * 250));
            }
    v.update_value_range();
    TransferFunction tf;
    tf.items = {test::box_item(0.3, 1.0, {0.5f, 0.4f, 0.3f}, 0.8, {0.5f, 0.5f, 0.5f})};
    const Scene scene = prepare_scene(v, tf);
    const int far = *std::max_element(scene.brick_leap.begin(), scene.brick_leap.end());
    EXPECT_GE(far, 5) << "the scene must have room to leap";
    register_cpu_renderers();
    const auto renderer = create_renderer("raycast-1");
    const double views[][3] = {{0, 0, 0},    {90, 0, 0},      {0, 90, 0},
                               {45, 0, 0},   {45, 35.264, 0}, {17, -23, 0},
                               {200, 61, 0}, {30, 10, 1},     {-120, -40, 1}};
    for (const auto& w : views) {
        View view;
        view.width = 64;
        view.height = 56;
        view.azimuth = w[0];
        view.elevation = w[1];
        view.perspective = w[2] != 0;
        if (view.perspective) view.zoom = 2.5;  // the camera close to, or inside, the box
        for (double step : {0.37, 1.0, 2.5}) {
            RenderSettings s;
            s.step = step;
            RenderStats with, without;
            s.empty_space_skipping = true;
            const Image a = renderer->render(scene, view, s, &with);
            s.empty_space_skipping = false;
            const Image b = renderer->render(scene, view, s, &without);
            EXPECT_EQ(max_abs_error(a, b), 0.0)
                << "azimuth " << w[0] << " elevation " << w[1] << " step " << step;
            EXPECT_LT(with.samples, without.samples / 4);
        }
    }
}

}  // namespace
}  // namespace vvis
