// The viewer's background renderer (src/app/render_worker.h): while the mouse drags, a
// preview in progress is not cancelled by the next preview, so slow renderers still show
// frames; a full-quality frame is cancelled by any newer request and never shown stale.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

#include "app/render_worker.h"
#include "core/generators.h"
#include "cpu/registry.h"
#include "render_test_util.h"

namespace vvis {
namespace {

using Clock = std::chrono::steady_clock;

struct WorkerScene {
    std::shared_ptr<const Volume> volume;
    std::shared_ptr<const Scene> scene;
};

WorkerScene worker_scene() {
    register_cpu_renderers();
    auto v = std::make_shared<const Volume>(make_marschner_lobb(32));
    TransferFunction tf;
    tf.items.push_back(test::box_item(0.3, 1.0, {0.2f, 0.15f, 0.1f}, 0.3, {0.5f, 0.5f, 0.5f}));
    SceneOptions so;
    so.need_gradients = true;
    auto scene = std::make_shared<const Scene>(prepare_scene(*v, tf, so));
    return {v, scene};
}

app::RenderRequest request(const WorkerScene& w, uint64_t generation, bool preview, int size = 40) {
    app::RenderRequest r;
    r.volume = w.volume;
    r.scene = w.scene;
    r.renderer = "reference";  // slow on purpose: ~0.1 s per frame, far more than 2 ms
    r.view.width = r.view.height = size;
    r.view.azimuth = double(generation);
    r.preview = preview;
    r.generation = generation;
    return r;
}

// The last result shown once the worker is idle (within a minute).
std::optional<app::RenderResult> last_result(app::RenderWorker& worker) {
    std::optional<app::RenderResult> last;
    const Clock::time_point t0 = Clock::now();
    while ((worker.busy() || !last) && Clock::now() - t0 < std::chrono::seconds(60)) {
        if (std::optional<app::RenderResult> r = worker.take()) last = std::move(r);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (std::optional<app::RenderResult> r = worker.take()) last = std::move(r);
    return last;
}

TEST(RenderWorker, PreviewsShowWhileNewerPreviewsKeepComing) {
    const WorkerScene w = worker_scene();
    app::RenderWorker worker;
    // A drag: a new preview every 2 ms. Each used to cancel the one in progress, so none
    // finished until the drag stopped.
    int shown = 0;
    uint64_t generation = 0, last_shown = 0;
    const Clock::time_point t0 = Clock::now();
    while (shown < 3 && Clock::now() - t0 < std::chrono::seconds(60)) {
        worker.submit(request(w, ++generation, true));
        if (std::optional<app::RenderResult> r = worker.take()) {
            EXPECT_TRUE(r->error.empty()) << r->error;
            EXPECT_TRUE(r->preview);
            EXPECT_FALSE(r->stats.cancelled);
            EXPECT_GT(r->generation, last_shown) << "results come in order";
            last_shown = r->generation;
            ++shown;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    EXPECT_EQ(shown, 3) << "previews shown during a drag of " << generation << " moves";
    EXPECT_GT(generation, 10u) << "the drag outpaced the renderer, as the test intends";
}

TEST(RenderWorker, AFullFrameInProgressIsCancelledByANewerOneAndNeverShown) {
    const WorkerScene w = worker_scene();
    app::RenderWorker worker;
    worker.submit(request(w, 1, false));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    worker.submit(request(w, 2, false));
    const std::optional<app::RenderResult> last = last_result(worker);
    ASSERT_TRUE(last.has_value());
    EXPECT_EQ(last->generation, 2u);
    EXPECT_FALSE(last->stats.cancelled);
    EXPECT_EQ(worker.dropped(), 1u) << "frame 1, cancelled or finished stale, was dropped";
}

TEST(RenderWorker, ReleasingTheMouseCancelsThePreviewInProgress) {
    const WorkerScene w = worker_scene();
    app::RenderWorker worker;
    worker.submit(request(w, 1, true, 160));  // 16 times the full frame's work
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const Clock::time_point t_full = Clock::now();
    worker.submit(request(w, 2, false));
    const std::optional<app::RenderResult> last = last_result(worker);
    ASSERT_TRUE(last.has_value());
    EXPECT_EQ(last->generation, 2u);
    EXPECT_FALSE(last->preview);
    // The full frame did not wait for the preview to finish: it took one frame's time.
    const double waited = std::chrono::duration<double, std::milli>(Clock::now() - t_full).count();
    EXPECT_LT(waited, 4 * last->stats.total_ms + 50) << "ms after the release";
}

TEST(RenderWorker, ThePreviewSizeFollowsTheRenderersSpeed) {
    // 200 ms at full preview size: half the sides, a quarter of the pixels, ~50 ms.
    EXPECT_DOUBLE_EQ(app::next_preview_fraction(1, 200), 0.5);
    EXPECT_DOUBLE_EQ(app::next_preview_fraction(0.5, 12.5), 1.0);  // fast again: back up
    EXPECT_DOUBLE_EQ(app::next_preview_fraction(1, 60), 1.0);      // near the target: kept
    EXPECT_DOUBLE_EQ(app::next_preview_fraction(0.7, 40), 0.7);
    EXPECT_DOUBLE_EQ(app::next_preview_fraction(1, 1e4), 0.25);  // never below a quarter
    EXPECT_DOUBLE_EQ(app::next_preview_fraction(1, 1), 1.0);     // never above the preference
    EXPECT_DOUBLE_EQ(app::next_preview_fraction(0.3, 0), 0.3);   // no time measured
    // Converges: a renderer whose time goes with the pixel count settles within the band.
    double f = 1;
    for (int i = 0; i < 4; ++i) f = app::next_preview_fraction(f, 400 * f * f);
    EXPECT_NEAR(400 * f * f, 50, 25);
}

}  // namespace
}  // namespace vvis
