// Shared by the benches: medians of repeated runs and the Marschner-Lobb ramp TF of the
// issue-4/5 targets.
#pragma once

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "classify/tf_presets.h"

namespace vvis::bench {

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
