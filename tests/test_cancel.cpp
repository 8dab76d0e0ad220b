// Cooperative cancellation (RenderSettings::cancel): a raised flag stops every CPU renderer
// at its next tile or scanline and says so in the stats; an unraised one changes nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>

#include "core/generators.h"
#include "cpu/registry.h"
#include "render_test_util.h"

namespace vvis {
namespace {

TEST(Cancel, ARaisedFlagStopsEveryRendererAndAnUnraisedOneChangesNothing) {
    register_cpu_renderers();
    const Volume v = make_marschner_lobb(24);
    TransferFunction tf;
    tf.items.push_back(test::box_item(0.3, 1.0, {0.2f, 0.15f, 0.1f}, 0.3, {0.5f, 0.5f, 0.5f}));
    SceneOptions so;
    so.need_gradients = true;
    const Scene scene = prepare_scene(v, tf, so);
    View view;
    view.width = view.height = 48;
    view.azimuth = 20;
    for (const std::string& name : renderer_names("cpu")) {
        if (name == "reference") continue;  // slow; it shares raycast.h's loop
        SCOPED_TRACE(name);
        std::unique_ptr<Renderer> r = create_renderer(name);
        RenderSettings s;
        RenderStats plain_stats, flag_stats, stopped_stats;
        const Image plain = r->render(scene, view, s, &plain_stats);
        s.cancel = std::make_shared<std::atomic<bool>>(false);
        const Image with_flag = r->render(scene, view, s, &flag_stats);
        EXPECT_FALSE(plain_stats.cancelled);
        EXPECT_FALSE(flag_stats.cancelled);
        EXPECT_EQ(plain.rgba, with_flag.rgba);
        s.cancel = std::make_shared<std::atomic<bool>>(true);
        const Image stopped = r->render(scene, view, s, &stopped_stats);
        EXPECT_TRUE(stopped_stats.cancelled);
        double sum = 0;
        for (float x : stopped.rgba) sum += x;
        EXPECT_EQ(sum, 0.0) << "nothing is rendered once cancelled";
    }
}

}  // namespace
}  // namespace vvis
