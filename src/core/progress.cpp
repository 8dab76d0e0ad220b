#include "core/progress.h"

#include <unistd.h>

#include <algorithm>

namespace vvis {

struct ProgressObserverSlot {
    ProgressObserver observer = nullptr;
    void* user = nullptr;
    std::shared_ptr<void> owner;
};

namespace {
thread_local std::shared_ptr<const ProgressObserverSlot> t_observer;  // set_progress_observer
std::atomic<bool> g_progress_enabled{true};
constexpr int64_t kTerminalIntervalNs = 100'000'000;  // at most ~10 prints a second
}  // namespace

void set_progress_enabled(bool enabled) {
    g_progress_enabled.store(enabled);
}
bool progress_enabled() {
    return g_progress_enabled.load();
}

bool Progress::enabled_for(int64_t work, int64_t threshold) {
    return progress_enabled() && work > threshold;
}

Progress::Progress(const std::string& label, int64_t total)
    : Progress(label, total, enabled_for(total)) {}

Progress::Progress(const std::string& label, int64_t total, bool show, std::FILE* out)
    : label_(label),
      total_(std::max<int64_t>(total, 0)),
      show_(show && progress_enabled() && out != nullptr),
      out_(out),
      start_(Clock::now()),
      observer_(t_observer) {
    if (show_) terminal_ = ::isatty(::fileno(out_)) == 1;
}

Progress::~Progress() {
    try {
        finish();
    } catch (...) {  // a destructor never throws; a failed print is not worth dying for
    }
}

void set_progress_observer(ProgressObserver observer, void* user, std::shared_ptr<void> owner) {
    std::shared_ptr<const ProgressObserverSlot> slot;
    if (observer)
        slot = std::make_shared<const ProgressObserverSlot>(
            ProgressObserverSlot{observer, user, std::move(owner)});
    t_observer = std::move(slot);
}

void Progress::advance(int64_t n) {
    const int64_t now_done = done_.fetch_add(n, std::memory_order_relaxed) + n;
    if (observer_) observer_->observer(observer_->user, label_.c_str(), now_done, total_);
    if (!show_ || finished_.load(std::memory_order_relaxed)) return;
    const double fraction =
        total_ > 0 ? double(std::clamp<int64_t>(now_done, 0, total_)) / double(total_) : 1.0;
    const int percent = int(fraction * 100.0);
    if (terminal_) {
        const int64_t now_ns =
            std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start_).count();
        int64_t next = next_print_ns_.load(std::memory_order_relaxed);
        if (now_ns < next) return;
        // Only the thread that moves the deadline prints.
        if (!next_print_ns_.compare_exchange_strong(next, now_ns + kTerminalIntervalNs)) return;
        print(percent, false);
    } else {
        // Cheap test here; print() re-checks under its lock so lines come out in order.
        const int decile = next_decile_.load(std::memory_order_relaxed);
        if (percent / 10 < decile || decile > 9) return;  // 100 % is finish()'s line
        print(percent, false);
    }
}

void Progress::finish() {
    if (finished_.exchange(true)) return;
    if (!show_) return;
    const int64_t d = std::clamp<int64_t>(done(), 0, total_);
    print(total_ > 0 ? int(100.0 * double(d) / double(total_)) : 100, true);
}

void Progress::print(int percent, bool final_line) {
    std::lock_guard<std::mutex> lock(print_mutex_);
    if (!final_line && finished_.load()) return;
    if (!final_line && !terminal_) {
        const int reached = percent / 10;
        if (reached < next_decile_.load() || next_decile_.load() > 9) return;
        next_decile_.store(reached + 1);
        percent = std::min(reached, 9) * 10;
    }
    if (!final_line) {
        if (terminal_) {
            std::fprintf(out_, "\r%s: %3d%%", label_.c_str(), percent);
        } else {
            std::fprintf(out_, "%s: %d%%\n", label_.c_str(), percent);
        }
    } else {
        const double seconds = std::chrono::duration<double>(Clock::now() - start_).count();
        std::fprintf(out_, "%s%s: %d%% (%.2f s)%s\n", terminal_ ? "\r" : "", label_.c_str(),
                     percent, seconds, percent < 100 ? ", stopped" : "");
    }
    std::fflush(out_);
}

}  // namespace vvis
