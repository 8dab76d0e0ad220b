#include "app/render_worker.h"

#include <atomic>

#include "cpu/registry.h"

namespace vvis::app {

RenderWorker::RenderWorker() : thread_([this] { loop(); }) {}

RenderWorker::~RenderWorker() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
        pending_.reset();
    }
    wake_.notify_all();
    thread_.join();
}

void RenderWorker::submit(RenderRequest request) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        newest_ = std::max(newest_, request.generation);
        pending_ = std::move(request);
        if (running_cancel_) running_cancel_->store(true);  // stale now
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
        running_cancel_.reset();
        if ((result.generation < newest_ || result.stats.cancelled) && result.error.empty()) {
            ++dropped_;  // a newer view is waiting or done: never show this one
            continue;
        }
        done_ = std::move(result);
    }
}

}  // namespace vvis::app
