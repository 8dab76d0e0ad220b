#include "app/render_worker.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "cpu/registry.h"

namespace vvis::app {

RenderWorker::RenderWorker() : thread_([this] { loop(); }) {}

RenderWorker::~RenderWorker() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
        pending_.reset();
        if (running_cancel_) running_cancel_->store(true);  // quitting waits for no frame
    }
    wake_.notify_all();
    thread_.join();
}

void RenderWorker::submit(RenderRequest request) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        newest_ = std::max(newest_, request.generation);
        const bool keep =
            request.preview && rendering_preview_ && request.scene.get() == rendering_scene_;
        pending_ = std::move(request);
        // A preview in progress finishes when a newer preview comes (the header says why).
        if (running_cancel_ && !keep) running_cancel_->store(true);
    }
    wake_.notify_all();
}

std::optional<RenderResult> RenderWorker::take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::optional<RenderResult> r = std::move(done_);
    done_.reset();
    return r;
}

bool RenderWorker::busy() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return rendering_ || pending_.has_value();
}

uint64_t RenderWorker::dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
}

void RenderWorker::loop() {
    for (;;) {
        RenderRequest request;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [&] { return stop_ || pending_.has_value(); });
            if (stop_) return;
            request = std::move(*pending_);
            pending_.reset();
            rendering_ = true;
            rendering_preview_ = request.preview;
            rendering_scene_ = request.scene.get();
            running_cancel_ = std::make_shared<std::atomic<bool>>(false);
            request.settings.cancel = running_cancel_;
        }
        RenderResult result;
        result.preview = request.preview;
        result.generation = request.generation;
        try {
            auto& r = renderers_[request.renderer];
            if (!r) r = create_renderer(request.renderer);
            result.image = r->render(*request.scene, request.view, request.settings, &result.stats);
        } catch (const std::exception& e) {
            result.error = e.what();
        }
        std::lock_guard<std::mutex> lock(mutex_);
        rendering_ = false;
        rendering_scene_ = nullptr;
        running_cancel_.reset();
        const bool stale = result.generation < newest_ && !result.preview;
        if ((stale || result.stats.cancelled) && result.error.empty()) {
            ++dropped_;  // a newer full-quality view is waiting, or it was cancelled
            continue;
        }
        done_ = std::move(result);
    }
}

double next_preview_fraction(double fraction, double frame_ms, double target_ms) {
    if (!(frame_ms > 0) || !(target_ms > 0)) return fraction;
    if (frame_ms >= target_ms / 1.5 && frame_ms <= target_ms * 1.5) return fraction;
    return std::clamp(fraction * std::sqrt(target_ms / frame_ms), 0.25, 1.0);
}

}  // namespace vvis::app
