#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/progress.h"

namespace vvis {

namespace {
std::string contents(std::FILE* f) {
    std::fflush(f);
    std::rewind(f);
    std::string s;
    char buf[256];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
    return s;
}

int count_of(const std::string& s, const std::string& what) {
    int n = 0;
    for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
    return n;
}
}  // namespace

TEST(Progress, PlainOutputEveryTenPercentThenFinal) {
    std::FILE* f = std::tmpfile();
    ASSERT_NE(f, nullptr);
    {
        Progress p("gradients", 1000, true, f);
        EXPECT_TRUE(p.shown());
        for (int i = 0; i < 1000; ++i) p.advance(1);
        EXPECT_EQ(p.done(), 1000);
    }  // the destructor prints the final line
    const std::string out = contents(f);
    std::fclose(f);
    for (int pct = 10; pct <= 90; pct += 10)
        EXPECT_EQ(count_of(out, "gradients: " + std::to_string(pct) + "%\n"), 1) << out;
    EXPECT_EQ(count_of(out, "gradients: 100% ("), 1) << out;
    EXPECT_EQ(count_of(out, "\n"), 10) << out;
    EXPECT_EQ(count_of(out, "\r"), 0);  // a file is not a terminal
}

TEST(Progress, BigStepsPrintOneLineEach) {
    std::FILE* f = std::tmpfile();
    Progress p("x", 100, true, f);
    p.advance(55);  // jumps past 10..50: one line, "50%"
    p.advance(45);
    p.finish();
    p.finish();  // only once
    const std::string out = contents(f);
    std::fclose(f);
    EXPECT_EQ(out.substr(0, 8), "x: 50%\nx");
    EXPECT_EQ(count_of(out, "x: 90%\n"), 1);
    EXPECT_EQ(count_of(out, "x: 100% ("), 1);
    EXPECT_EQ(count_of(out, "\n"), 3);
}

TEST(Progress, StoppedEarlySaysSo) {
    std::FILE* f = std::tmpfile();
    {
        Progress p("slices", 10, true, f);
        p.advance(3);
    }
    const std::string out = contents(f);
    std::fclose(f);
    EXPECT_NE(out.find("slices: 30% ("), std::string::npos) << out;
    EXPECT_NE(out.find("stopped"), std::string::npos) << out;
}

TEST(Progress, GlobalSwitchAndThreshold) {
    std::FILE* f = std::tmpfile();
    set_progress_enabled(false);
    EXPECT_FALSE(Progress::enabled_for(int64_t(1) << 30));
    {
        Progress p("quiet", 10, true, f);
        EXPECT_FALSE(p.shown());
        p.advance(10);
        EXPECT_EQ(p.done(), 10);  // still counts
    }
    set_progress_enabled(true);
    EXPECT_TRUE(progress_enabled());
    EXPECT_TRUE(Progress::enabled_for(Progress::kDefaultThreshold + 1));
    EXPECT_FALSE(Progress::enabled_for(Progress::kDefaultThreshold));
    EXPECT_TRUE(Progress::enabled_for(101, 100));
    EXPECT_FALSE(Progress("small", 1000).shown());  // below the default threshold
    EXPECT_EQ(contents(f), "");
    std::fclose(f);
}

TEST(Progress, ConcurrentAdvanceCountsEverything) {
    std::FILE* f = std::tmpfile();
    {
        Progress p("threads", 4 * 100000, true, f);
        std::vector<std::thread> threads;
        for (int t = 0; t < 4; ++t)
            threads.emplace_back([&] {
                for (int i = 0; i < 100000; ++i) p.advance(1);
            });
        for (auto& t : threads) t.join();
        EXPECT_EQ(p.done(), 400000);
    }
    const std::string out = contents(f);
    std::fclose(f);
    EXPECT_EQ(count_of(out, "\n"), 10) << out;  // 10 .. 90 once each, then 100
    EXPECT_EQ(count_of(out, "threads: 100% ("), 1);
}

// The viewer's progress bar follows the work of the thread that opens the volume, not the
// renderer's work on another thread at the same time (shear-warp's encodings used to drive
// the open's bar). Work a Progress hands to other threads still reaches it.
TEST(Progress, AnObserverSeesTheWorkOfItsOwnThread) {
    struct Seen {
        std::atomic<int64_t> calls{0};
        std::string last_label;
        std::mutex mutex;
    };
    auto seen = std::make_shared<Seen>();
    const auto observe = [](void* user, const char* label, int64_t, int64_t) {
        auto* s = static_cast<Seen*>(user);
        ++s->calls;
        std::lock_guard<std::mutex> lock(s->mutex);
        s->last_label = label;
    };
    set_progress_observer(observe, seen.get(), seen);
    {
        Progress mine("mine", 4, false);
        std::thread helper([&] { mine.advance(2); });  // its work, on another thread
        helper.join();
        mine.advance(2);
    }
    EXPECT_EQ(seen->calls.load(), 2);
    std::thread other([] {
        Progress theirs("theirs", 10, false);  // another thread's own work
        theirs.advance(10);
    });
    other.join();
    EXPECT_EQ(seen->calls.load(), 2);
    EXPECT_EQ(seen->last_label, "mine");
    set_progress_observer(nullptr, nullptr);
    Progress after("after", 1, false);
    after.advance(1);
    EXPECT_EQ(seen->calls.load(), 2) << "removed";
}

}  // namespace vvis
