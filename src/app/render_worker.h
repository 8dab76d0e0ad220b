// The viewer's background renderer: CPU renderers run on this thread so the UI never
// blocks. submit() replaces whatever request is waiting. A full-quality frame being
// rendered is cancelled by any newer request (RenderSettings::cancel: the renderer stops
// at its next tile or scanline) and dropped. A preview frame being rendered is cancelled
// only by a full-quality request (the mouse was released) or a preview of another scene
// (a volume or TF that replaced its own); a newer preview of its scene waits for it,
// and the finished preview is shown although a newer view is waiting. Otherwise every
// mouse move would cancel the preview in progress, and a renderer whose preview takes
// longer than the time between two mouse events would show nothing while the user drags.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "cpu/renderer.h"

namespace vvis::app {

struct RenderRequest {
    std::shared_ptr<const Volume> volume;  // keeps the scene's volume alive
    std::shared_ptr<const Scene> scene;
    std::string renderer;
    View view;
    RenderSettings settings;
    bool preview = false;
    uint64_t generation = 0;
};

struct RenderResult {
    Image image;
    RenderStats stats;
    bool preview = false;
    uint64_t generation = 0;
    std::string error;  // the renderer threw: its message
};

class RenderWorker {
  public:
    RenderWorker();
    ~RenderWorker();
    RenderWorker(const RenderWorker&) = delete;
    RenderWorker& operator=(const RenderWorker&) = delete;

    void submit(RenderRequest request);
    // The newest finished result not taken yet (stale ones are dropped).
    std::optional<RenderResult> take();
    // A request waiting or rendering.
    bool busy() const;
    uint64_t dropped() const;  // stale frames finished but never shown

  private:
    void loop();

    mutable std::mutex mutex_;
    std::condition_variable wake_;
    std::optional<RenderRequest> pending_;
    std::optional<RenderResult> done_;
    bool rendering_ = false, rendering_preview_ = false, stop_ = false;
    const Scene* rendering_scene_ = nullptr;  // of the frame being rendered
    uint64_t newest_ = 0, dropped_ = 0;
    std::shared_ptr<std::atomic<bool>> running_cancel_;           // the frame being rendered
    std::map<std::string, std::unique_ptr<Renderer>> renderers_;  // worker thread only
    std::thread thread_;
};

// The preview's resolution follows the renderer's speed, as VTK's desired update rate does:
// a preview that took frame_ms scales the next one's sides by sqrt(target_ms / frame_ms)
// (its time goes with the pixel count), within [0.25, 1] of the preferred preview size.
// Frames within a factor 1.5 of the target leave it as it is, so it does not hunt.
double next_preview_fraction(double fraction, double frame_ms, double target_ms = 50);

}  // namespace vvis::app
