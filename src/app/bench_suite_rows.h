// The rows of `vvis bench --quick|--full` (bench_suite.h) and the decisions taken from them:
// medians, "the fastest row that reaches X dB", each renderer's Pareto front of time
// against PSNR, the row closest to a time budget, and the CSV / markdown forms of a row.
// Pure functions on plain data, so tests can check them on hand-made rows.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace vvis::app::suite {

// One measurement. Fields that do not apply stay NaN / empty / 0 and are written as such.
struct Row {
    std::string section;    // matrix, skip, scale-image, scale-volume, narrow-tf
    std::string case_name;  // ml-128, sphere-256, sample, h2o, ...
    std::string tf;         // ramp, band, boxes, auto, band-0.010, ...
    std::string renderer, backend;
    double step = NAN;  // units of the X spacing; NaN where the renderer has none
    std::string interp, skipping;
    int threads = 0;      // TBB threads; 0 = not controlled
    std::string setting;  // renderer-specific knobs: "scale 2", "textures 128 slices 128", ...
    // Section "skip": the mechanism a row is about and its state ("on", "off", or "not
    // offered" where it cannot be switched); mechanism "all" is the everything-on baseline.
    std::string mechanism, state;
    int width = 0, height = 0;
    std::string view;  // "azimuth 0 elevation 0" (the first view)
    std::string dims;  // "128x128x128"
    int64_t voxels = 0;
    int views = 0, runs = 0;
    double median_ms = NAN;  // median over runs of the mean frame time over the views
    double first_ms = NAN;   // the first run (cold caches: RLE, masks, tables, textures)
    int64_t samples = 0, bricks_skipped = 0, rays_terminated = 0, texture_bytes_built = 0;
    double psnr = NAN, rmse = NAN, max_abs = NAN;
    std::string note;
};

double median(std::vector<double> values);  // NaN for no values

// The indices of rows for which keep(row) holds.
template <class Keep>
std::vector<size_t> select_rows(const std::vector<Row>& rows, Keep keep) {
    std::vector<size_t> out;
    for (size_t i = 0; i < rows.size(); ++i)
        if (keep(rows[i])) out.push_back(i);
    return out;
}

constexpr long kNone = -1;

// Among candidates, the row with the smallest median_ms whose PSNR is at least min_psnr
// (NaN PSNR or time never qualifies; ties go to the higher PSNR, then the earlier row);
// kNone when no row reaches it.
long fastest_at_least(const std::vector<Row>& rows, const std::vector<size_t>& candidates,
                      double min_psnr);

// The Pareto front of candidates in (median_ms, PSNR): the rows that no other row beats in
// both (at most as slow and at least as accurate, one of them strictly), sorted by time.
// Rows with a NaN time or PSNR are left out; of identical (time, PSNR) pairs the first.
std::vector<size_t> pareto_front(const std::vector<Row>& rows,
                                 const std::vector<size_t>& candidates);

// The candidate whose median_ms is closest to budget_ms on a log scale; kNone for none.
long closest_to_budget(const std::vector<Row>& rows, const std::vector<size_t>& candidates,
                       double budget_ms);

// "raycast-1 step 0.5 linear, skipping on, 2 threads" (the setting as a reader says it).
std::string describe(const Row& row);

std::string csv_header();
std::string csv_line(const Row& row);
// A number for tables: "-" for NaN, "inf" for +infinity, else printf("%.*f").
std::string fmt(double value, int decimals);

}  // namespace vvis::app::suite
