// `vvis bench --quick|--full`: the plans, the progress log, the run and its files
// (bench_suite.h).
#include "app/bench_suite.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "app/bench_suite_report.h"
#include "core/error.h"
#include "core/io/io_util.h"
#include "core/progress.h"
#include "cpu/registry.h"

#ifndef VVIS_SOURCE_DIR
#define VVIS_SOURCE_DIR "."
#endif
#ifndef VVIS_SHARED_DATA
#define VVIS_SHARED_DATA "../shared/data"
#endif

namespace vvis::app::suite {

namespace {

std::string duration_text(double seconds) {
    char buf[32];
    const int s = int(seconds + 0.5);
    if (s >= 60)
        std::snprintf(buf, sizeof buf, "%dm%02ds", s / 60, s % 60);
    else
        std::snprintf(buf, sizeof buf, "%.1fs", seconds);
    return buf;
}

std::string load_average() {
    std::ifstream f("/proc/loadavg");
    std::string one, five, fifteen;
    if (!(f >> one >> five >> fifteen)) return "unknown";
    return one + " " + five + " " + fifteen;
}

void check_file(const std::string& path, const std::string& field) {
    if (!std::filesystem::is_regular_file(path))
        throw InputError(path, field, "the suite needs this file and it does not exist");
}

}  // namespace

Plan make_plan(const SuiteOptions& o) {
    if (o.runs < 5)
        throw InputError(
            "command line", "--runs",
            "the suite reports medians of at least 5 runs, got " + std::to_string(o.runs));
    for (const std::string& name : o.renderers) {
        try {
            create_renderer(name);
        } catch (const InputError& e) {
            throw InputError("command line", "--renderers", e.what());
        } catch (const std::runtime_error&) {
            // A GL renderer without a GL context here: the suite reports it as not run.
        }
    }
    Plan p;
    p.full = o.full;
    p.runs = o.runs;
    p.sample = o.sample.empty() ? std::string(VVIS_SOURCE_DIR) + "/data/brainsmall.dat" : o.sample;
    p.shared_data = o.shared_data.empty() ? std::string(VVIS_SHARED_DATA) : o.shared_data;
    check_file(p.sample, "--sample");
    check_file(p.shared_data + "/h2o_density_response.nrrd", "--shared-data");
    for (const std::string& name : o.renderers.empty() ? renderer_names() : o.renderers)
        if (name != "reference") p.renderers.push_back(name);
    if (o.full) {
        p.views = 1;
        p.headline_size = 512;
        p.other_size = 256;
        p.ml_sides = {41, 64, 128, 256};
        p.sphere_sides = {128, 256};
        p.shared_files = {"h2o_density_response.nrrd", "nut.nhdr"};
        p.extra_tfs_everywhere = true;
        p.steps = {2, 1, 0.5, 0.25, 0.125};
        p.case_steps = p.nearest_steps = {2, 1, 0.5, 0.25};
        p.cubic_steps = {1, 0.5};
        p.threads = {1, 2};
        p.detail_min_step = 0.25;
        p.gl_plans = 4;
        p.image_sides = {256, 512, 1024, 2048};
        p.volume_sides = {64, 128, 256, 512};
        p.band_widths = {0.05, 0.02, 0.01, 0.005, 0.002};
        p.narrow_steps = {2, 1, 0.5, 0.25, 0.125};
        p.skip_size = 512;
        p.narrow_size = 256;
        p.left_out = {
            "one view per case (Marschner-Lobb and spheres: azimuth 0, elevation 0, the "
            "issue-4/5 target view; ml-128-oblique and the real volumes: azimuth 30, "
            "elevation 25); an analytic reference costs minutes per view",
            "ML 128^3 (ramp) at 512^2 with every setting: steps 2 ... 0.125 linear; skipping "
            "off and 1 thread at steps >= 0.25; nearest at steps >= 0.25 (skipping off at "
            "step 1); cubic only at steps 1 and 0.5 (1 thread at step 1) -- its 64-voxel "
            "kernel makes the small steps the slowest rows of all",
            "every other case at 256^2, 2 threads, linear at steps 2 ... 0.25 (skipping off "
            "at step 1), shear-warp scales 1 and 2, two texture plans",
            "512^3 only in the volume scaling (its analytic reference would take most of an "
            "hour)",
            "mip, minip, xray, first-hit and iso: time and work only, on ML 128^3 at steps 1 "
            "and 0.5 (they show other quantities than the optical model)"};
    } else {
        p.views = 1;
        p.headline_size = 256;
        p.other_size = 128;
        p.ml_sides = {41, 128};
        p.sphere_sides = {128};
        p.shared_files = {"h2o_density_response.nrrd"};
        p.steps = {1, 0.5, 0.25};
        p.case_steps = {1, 0.5};
        p.nearest_steps = p.cubic_steps = {1};
        p.threads = {1, 2};
        p.detail_min_step = 1;
        p.gl_plans = 1;
        p.image_sides = {256, 512, 1024};
        p.volume_sides = {64, 128, 256};
        p.band_widths = {0.05, 0.01, 0.002};
        p.narrow_steps = {1, 0.5, 0.25};
        p.skip_size = 256;
        p.narrow_size = 128;
        p.left_out = {
            "ML 128^3 at 256^2 instead of 512^2 (its analytic reference alone takes minutes "
            "at 512^2 here), one view per case; the other cases at 128^2",
            "steps 2 and 0.125 (ML 128^3: 1, 0.5, 0.25; other cases: 1, 0.5); nearest, "
            "cubic, skipping off and 1 thread at step 1 only, on ML 128^3 only",
            "ML 64^3, ML 256^3, the 256^3 sphere, the oblique ML view, nut.nhdr; band and "
            "boxes only on ML 128^3",
            "shear-warp intermediate scale 2; one texture plan per GL renderer",
            "band widths 0.02 and 0.005 of the narrow-TF section",
            "scaling: 2048^2 images and 512^3 volumes"};
    }
    return p;
}

Log::Log() : start_(Clock::now()), section_start_(start_) {}

void Log::section(const std::string& name, size_t rows) {
    section_ = name;
    total_ = rows;
    done_ = 0;
    section_start_ = Clock::now();
    std::fprintf(stderr, "bench suite: section %s, %zu rows (%s so far)\n", name.c_str(), rows,
                 duration_text(elapsed_s()).c_str());
}

void Log::row(const Row& r) {
    ++done_;
    std::string what = describe(r);
    if (!r.mechanism.empty()) what += " [" + r.mechanism + " " + r.state + "]";
    const std::string size =
        r.width > 0 ? " " + std::to_string(r.width) + "x" + std::to_string(r.height) : "";
    std::fprintf(stderr, "bench suite [%s %zu/%zu, %s] %s/%s%s: %s: %s ms, %s dB%s%s\n",
                 section_.c_str(), done_, total_, duration_text(elapsed_s()).c_str(),
                 r.case_name.c_str(), r.tf.c_str(), size.c_str(), what.c_str(),
                 fmt(r.median_ms, 1).c_str(), fmt(r.psnr, 2).c_str(), r.note.empty() ? "" : "; ",
                 r.note.c_str());
}

void Log::note(const std::string& message) {
    std::fprintf(stderr, "bench suite [%s, %s] %s\n", section_.c_str(),
                 duration_text(elapsed_s()).c_str(), message.c_str());
}

double Log::elapsed_s() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
}

double Log::section_s() const {
    return std::chrono::duration<double>(Clock::now() - section_start_).count();
}

void run_suite(const SuiteOptions& options) {
    const Plan plan = make_plan(options);
    std::error_code ec;
    std::filesystem::create_directories(options.out, ec);
    if (ec) throw InputError(options.out, "--out", "cannot create the folder: " + ec.message());
    set_progress_enabled(false);  // the suite prints its own progress
    RunInfo info;
    info.mode = plan.full ? "full" : "quick";
    info.cores = int(std::thread::hardware_concurrency());
    info.load_before = load_average();
    Log log;
    std::vector<Row> rows;
    const auto timed = [&](const char* name,
                           void (*section)(const Plan&, Log&, std::vector<Row>&)) {
        const double start = log.elapsed_s();
        section(plan, log, rows);
        info.sections.push_back({name, log.elapsed_s() - start});
    };
    timed("matrix", &run_matrix);
    timed("skip", &run_skip);
    timed("scaling", &run_scaling);
    timed("narrow-tf", &run_narrow_tf);
    info.total_s = log.elapsed_s();
    info.load_after = load_average();

    const std::string summary = summary_markdown(plan, info, rows);
    const std::string md = summary + "\n" + row_tables(rows);
    std::string csv = csv_header();
    for (const Row& r : rows) csv += csv_line(r);
    const std::string md_path = io::join_path(options.out, "suite.md");
    const std::string csv_path = io::join_path(options.out, "suite.csv");
    // The table and its CSV belong together: both are written and synced before either
    // replaces an earlier run's file.
    io::write_files_atomic(
        {{md_path, [&](std::FILE* f) { io::write_bytes(f, md.data(), md.size(), md_path); }},
         {csv_path, [&](std::FILE* f) { io::write_bytes(f, csv.data(), csv.size(), csv_path); }}});
    std::fprintf(stderr, "bench suite: done in %s; wrote %s and %s\n",
                 duration_text(info.total_s).c_str(), csv_path.c_str(), md_path.c_str());
    std::printf("%s", summary.c_str());
}

}  // namespace vvis::app::suite
