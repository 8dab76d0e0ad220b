// Progress: a small reporter for long work (gradients, histograms, bricks of large volumes).
//
// advance() may be called from many threads at once; it is one atomic add plus, rarely, a
// print under a mutex. On a terminal the line "label: 45%" is rewritten in place (\r) at
// most ~10 times a second; otherwise (a log file, a pipe) a plain line is printed at every
// 10 %. finish() (or the destructor) prints the final "label: 100% (1.23 s)" line.
// Reporting is off for small jobs (enabled_for) and globally (set_progress_enabled), so
// tests and benchmarks can silence it.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

namespace vvis {

// Global switch, on by default. Tests and benchmarks call set_progress_enabled(false).
void set_progress_enabled(bool enabled);
bool progress_enabled();

// An observer of the calling thread's work (the viewer's progress bars): it sees every
// Progress constructed on the thread that installed it, shown or not, and is called from
// the working threads of that Progress (oneTBB's) with the label, units done and total; it
// must be thread-safe. Other threads' Progress objects (the viewer's renderer, while a
// volume opens in the background) do not reach it. nullptr removes it. A Progress keeps the
// observer it started with, and owner (when given) keeps user alive as long as that is.
using ProgressObserver = void (*)(void* user, const char* label, int64_t done, int64_t total);
void set_progress_observer(ProgressObserver observer, void* user,
                           std::shared_ptr<void> owner = nullptr);
struct ProgressObserverSlot;

class Progress {
  public:
    // Default size above which work is worth reporting: 16 Mi voxels (a 256^3 volume).
    static constexpr int64_t kDefaultThreshold = int64_t(1) << 24;

    // True when the global switch is on and work exceeds threshold.
    static bool enabled_for(int64_t work, int64_t threshold = kDefaultThreshold);

    // Shows progress when enabled_for(total).
    Progress(const std::string& label, int64_t total);
    // Shows progress when show is true and the global switch is on; out defaults to stderr
    // (tests pass a temporary file). Whether out is a terminal picks the style.
    Progress(const std::string& label, int64_t total, bool show, std::FILE* out = stderr);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    // Adds n units of finished work; thread-safe.
    void advance(int64_t n = 1);
    // Prints the final line once (when shown); later calls do nothing.
    void finish();

    int64_t done() const { return done_.load(std::memory_order_relaxed); }
    int64_t total() const { return total_; }
    bool shown() const { return show_; }

  private:
    using Clock = std::chrono::steady_clock;
    void print(int percent, bool final_line);

    std::string label_;
    int64_t total_;
    bool show_;
    bool terminal_ = false;
    std::FILE* out_;
    Clock::time_point start_;
    std::atomic<int64_t> done_{0};
    std::atomic<int64_t> next_print_ns_{0};  // terminal: earliest time of the next print
    std::atomic<int> next_decile_{1};        // plain: next multiple of 10 % to print
    std::atomic<bool> finished_{false};
    std::mutex print_mutex_;
    std::shared_ptr<const ProgressObserverSlot> observer_;  // the constructing thread's
};

}  // namespace vvis
