// Shared by the benches: medians of repeated runs and the Marschner-Lobb ramp TF of the
// issue-4/5 targets.
#pragma once

#ifdef __linux__
#include <sched.h>
#endif

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "classify/tf_presets.h"

namespace vvis::bench {

// The one-way latency in ns of a cache line handed between two threads (a ping-pong on one
// atomic, the median of 5 rounds of up to 20 000 round trips), or NAN where this process
// may use only one CPU or a thread cannot be started. On these 2-vCPU virtual machines it
// moves with where the host puts the two vCPUs: 45-83 ns or 144-225 ns within one session,
// and with it every two-thread frame (bench/results/shearwarp-512.md, session 15), so the
// benches print it beside their two-thread figures.
inline double cache_line_latency_ns() {
#ifdef __linux__
    cpu_set_t usable;
    if (sched_getaffinity(0, sizeof usable, &usable) == 0 && CPU_COUNT(&usable) < 2) return NAN;
#endif
    if (std::thread::hardware_concurrency() < 2) return NAN;
    std::vector<double> rounds;
    for (int round = 0; round < 5; ++round) {
        // Each round stops after 20 000 round trips or about 20 ms: two threads that share a
        // busy CPU hand over once per time slice, so the deadline is also checked while
        // waiting. The flag on a cache line of its own; -1 stops the other thread, which
        // answers by compare-and-swap, so that a late answer cannot overwrite the -1.
        struct alignas(64) Line {
            std::atomic<int> flag{0};
            char pad[64 - sizeof(std::atomic<int>)];
        } line;
        std::atomic<int>& flag = line.flag;
        std::thread other;
        try {
            other = std::thread([&flag] {
                for (int i = 0;; ++i) {
                    int f;
                    while ((f = flag.load(std::memory_order_acquire)) != 2 * i + 1)
                        if (f < 0) return;
                    int expected = 2 * i + 1;
                    if (!flag.compare_exchange_strong(expected, 2 * i + 2,
                                                      std::memory_order_acq_rel))
                        return;  // stopped (-1)
                }
            });
        } catch (const std::system_error&) {
            return NAN;
        }
        const auto start = std::chrono::steady_clock::now();
        const auto limit = start + std::chrono::milliseconds(20);
        int done = 0;  // round trips
        bool late = false;
        while (done < 20000 && !late) {
            flag.store(2 * done + 1, std::memory_order_release);
            for (unsigned spin = 1; flag.load(std::memory_order_acquire) != 2 * done + 2; ++spin)
                if (spin % 4096 == 0 && std::chrono::steady_clock::now() > limit) {
                    late = true;
                    break;
                }
            if (late) break;
            ++done;
            if (done % 256 == 0 && std::chrono::steady_clock::now() > limit) break;
        }
        const double ns =
            std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start)
                .count();
        flag.exchange(-1, std::memory_order_acq_rel);
        other.join();
        if (done > 0 && !late) rounds.push_back(ns / (2.0 * done));  // late: a busy CPU
    }
    if (rounds.empty()) return NAN;
    std::sort(rounds.begin(), rounds.end());
    return rounds[rounds.size() / 2];
}

// Median wall time in milliseconds of `runs` calls of work.
inline double median_ms(int runs, const std::function<void()>& work) {
    std::vector<double> ms;
    for (int r = 0; r < runs; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        work();
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
    }
    std::sort(ms.begin(), ms.end());
    const size_t n = ms.size();
    return n % 2 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
}

// An option's value as a whole integer (or number); anything else, such as "8x" or "",
// is a message naming the option and exit status 2, never a silent 0.
inline int parse_int(const std::string& text, const char* option) {
    char* end = nullptr;
    errno = 0;
    const long n = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != 0 || errno != 0 || n < -(1L << 30) || n > (1L << 30)) {
        std::fprintf(stderr, "%s: expected an integer, got '%s'\n", option, text.c_str());
        std::exit(2);
    }
    return int(n);
}

inline double parse_number(const std::string& text, const char* option) {
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != 0 || errno != 0 || !std::isfinite(x)) {
        std::fprintf(stderr, "%s: expected a number, got '%s'\n", option, text.c_str());
        std::exit(2);
    }
    return x;
}

// Splits "a,b,c" into its non-empty parts.
inline std::vector<std::string> split_list(const std::string& s) {
    std::vector<std::string> parts;
    size_t begin = 0;
    while (begin <= s.size()) {
        const size_t end = std::min(s.find(',', begin), s.size());
        if (end > begin) parts.push_back(s.substr(begin, end - begin));
        begin = end + 1;
    }
    return parts;
}

// The TF of the Marschner-Lobb speed and accuracy targets (classify/tf_presets.h, shared
// with `vvis bench --quick|--full`).
inline const char* marschner_lobb_ramp_tf() {
    return marschner_lobb_ramp_tf_xml();
}

// The options the rendering benches share: --size N --views V --runs R --sample FILE and,
// where out is non-null, --out DIR. False (after printing the usage) on anything else.
struct RenderBenchOptions {
    int size = 512, views = 8, runs = 3;
    std::string out;
    std::string sample = std::string(VVIS_SOURCE_DIR) + "/data/brainsmall.dat";
};

inline bool parse_render_bench_options(int argc, char** argv, bool with_out,
                                       RenderBenchOptions* o) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool v = i + 1 < argc;
        if (a == "--size" && v)
            o->size = parse_int(argv[++i], "--size");
        else if (a == "--views" && v)
            o->views = parse_int(argv[++i], "--views");
        else if (a == "--runs" && v)
            o->runs = parse_int(argv[++i], "--runs");
        else if (a == "--sample" && v)
            o->sample = argv[++i];
        else if (with_out && a == "--out" && v)
            o->out = argv[++i];
        else {
            std::fprintf(stderr, "usage: %s [--size N] [--views V] [--runs R]%s [--sample FILE]\n",
                         argv[0], with_out ? " [--out DIR]" : "");
            return false;
        }
    }
    return o->size >= 8 && o->views >= 1 && o->runs >= 1;
}

}  // namespace vvis::bench
