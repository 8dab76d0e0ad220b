#include "app/bench_suite_report.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

namespace vvis::app::suite {

namespace {

std::string seconds_text(double s) {
    char buf[32];
    if (s >= 60)
        std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
    else
        std::snprintf(buf, sizeof buf, "%.1fs", s);
    return buf;
}

// The setting without the renderer's name: "step 0.5 linear, skipping on, 2 threads".
std::string setting_of(const Row& r) {
    const std::string d = describe(r);
    return d.size() > r.renderer.size() ? d.substr(r.renderer.size() + 1) : "default";
}

std::string ms_db(const Row& r) {
    return fmt(r.median_ms, 1) + " ms, " + fmt(r.psnr, 2) + " dB";
}

// Distinct values of key over rows, in order of appearance.
template <class Key>
std::vector<std::string> distinct(const std::vector<Row>& rows, const std::vector<size_t>& idx,
                                  Key key) {
    std::vector<std::string> out;
    for (size_t i : idx)
        if (std::find(out.begin(), out.end(), key(rows[i])) == out.end())
            out.push_back(key(rows[i]));
    return out;
}

std::string fastest_section(const Plan& plan, const std::vector<Row>& rows) {
    const std::vector<size_t> cand = select_rows(rows, [&](const Row& r) {
        return r.section == "matrix" && r.case_name == "ml-128" && r.tf == "ramp" &&
               r.width == plan.headline_size && !std::isnan(r.psnr);
    });
    const std::string size = std::to_string(plan.headline_size);
    std::string md = "## Fastest setting at a quality: ML 128^3, ramp TF, " + size + "x" + size +
                     "\n\nFrom " + std::to_string(cand.size()) +
                     " measured rows (PSNR against the analytic reference).\n\n"
                     "| PSNR at least | renderer | setting | median ms | PSNR dB |\n"
                     "|---|---|---|---|---|\n";
    for (double threshold : {30.0, 40.0, 50.0}) {
        const long best = fastest_at_least(rows, cand, threshold);
        if (best == kNone) {
            md += "| " + fmt(threshold, 0) + " dB | none | - | - | - |\n";
            continue;
        }
        const Row& r = rows[size_t(best)];
        md += "| " + fmt(threshold, 0) + " dB | " + r.renderer + " | " + setting_of(r) + " | " +
              fmt(r.median_ms, 1) + " | " + fmt(r.psnr, 2) + " |\n";
    }
    double top = -INFINITY;
    for (size_t i : cand) top = std::max(top, rows[i].psnr);
    md += "\nHighest PSNR of any row: " + fmt(top, 2) + " dB.\n\n";
    md += "Pareto fronts (no other setting of the renderer is both faster and more accurate):\n\n";
    for (const std::string& name : distinct(rows, cand, [](const Row& r) { return r.renderer; })) {
        const std::vector<size_t> mine =
            select_rows(rows, [&](const Row& r) { return r.renderer == name; });
        std::vector<size_t> both;
        std::set_intersection(cand.begin(), cand.end(), mine.begin(), mine.end(),
                              std::back_inserter(both));
        std::string line = "- " + name + ": ";
        bool first = true;
        for (size_t i : pareto_front(rows, both)) {
            line += (first ? "" : " -> ") + setting_of(rows[i]) + " (" + ms_db(rows[i]) + ")";
            first = false;
        }
        md += line + "\n";
    }
    return md + "\n";
}

std::string cases_section(const std::vector<Row>& rows) {
    const std::vector<size_t> matrix =
        select_rows(rows, [](const Row& r) { return r.section == "matrix"; });
    std::string md =
        "## Every case: the fastest row and the most accurate row per renderer\n\n"
        "| case | TF | image | renderer | fastest: ms (dB) | most accurate: dB (ms) | rows |\n"
        "|---|---|---|---|---|---|---|\n";
    const auto key = [](const Row& r) {
        return r.case_name + "|" + r.tf + "|" + std::to_string(r.width);
    };
    for (const std::string& k : distinct(rows, matrix, key)) {
        const std::vector<size_t> in_case =
            select_rows(rows, [&](const Row& r) { return r.section == "matrix" && key(r) == k; });
        for (const std::string& name :
             distinct(rows, in_case, [](const Row& r) { return r.renderer; })) {
            long fastest = kNone, accurate = kNone;
            size_t n = 0;
            for (size_t i : in_case) {
                const Row& r = rows[i];
                if (r.renderer != name || std::isnan(r.median_ms)) continue;
                ++n;
                if (fastest == kNone || r.median_ms < rows[size_t(fastest)].median_ms)
                    fastest = long(i);
                if (!std::isnan(r.psnr) &&
                    (accurate == kNone || r.psnr > rows[size_t(accurate)].psnr))
                    accurate = long(i);
            }
            const Row& any = rows[in_case.front()];
            std::string f = "-", a = "-";
            if (fastest != kNone)
                f = fmt(rows[size_t(fastest)].median_ms, 1) + " (" +
                    fmt(rows[size_t(fastest)].psnr, 2) + ")";
            if (accurate != kNone)
                a = fmt(rows[size_t(accurate)].psnr, 2) + " (" +
                    fmt(rows[size_t(accurate)].median_ms, 1) + ", " +
                    setting_of(rows[size_t(accurate)]) + ")";
            md += "| " + any.case_name + " | " + any.tf + " | " + std::to_string(any.width) +
                  "^2 | " + name + " | " + f + " | " + a + " | " + std::to_string(n) + " |\n";
        }
    }
    return md + "\n";
}

// The skip row of (renderer, mechanism, state) in a case; kNone if there is none.
long find_skip_row(const std::vector<Row>& rows, const std::vector<size_t>& in_case,
                   const std::string& renderer, const std::string& mechanism,
                   const std::string& state) {
    for (size_t i : in_case)
        if (rows[i].renderer == renderer && rows[i].mechanism == mechanism &&
            rows[i].state == state)
            return long(i);
    return kNone;
}

std::string skip_section(const std::vector<Row>& rows) {
    std::string md =
        "## Skip effectiveness\n\nWork = samples composited (ray casters, "
        "shear-warp), slices drawn (texture), gradient voxels (prepare_scene). "
        "Speed-up = time off / time on. PSNR: the image with the mechanism on "
        "against the image without any.\n";
    const std::vector<size_t> skip =
        select_rows(rows, [](const Row& r) { return r.section == "skip"; });
    for (const std::string& c : distinct(rows, skip, [](const Row& r) { return r.case_name; })) {
        const std::vector<size_t> in_case = select_rows(
            rows, [&](const Row& r) { return r.section == "skip" && r.case_name == c; });
        const Row& any = rows[in_case.front()];
        md += "\n### " + c + " (" + any.tf + ", " + std::to_string(any.width) +
              "^2)\n\n"
              "| mechanism | renderer | ms on | ms off | speed-up | work on | work off | "
              "PSNR on (dB) |\n|---|---|---|---|---|---|---|---|\n";
        std::string offered, summary;
        std::map<std::string, std::string> speedups;  // mechanism -> "renderer x1.23, ..."
        std::vector<std::string> order;
        for (size_t i : in_case) {
            const Row& r = rows[i];
            if (r.state == "not offered") {
                offered += "- " + r.renderer + ": " + r.mechanism + " cannot be switched off (" +
                           r.note + ")\n";
                continue;
            }
            if (r.mechanism == "all") continue;
            // A mechanism's off row pairs with its own on row, else with the renderer's
            // everything-on baseline; an on row without an off row (min-opacity) pairs with
            // the baseline as its off state.
            const long baseline = find_skip_row(rows, in_case, r.renderer, "all", "on");
            long on = kNone, off = kNone;
            if (r.state == "off") {
                off = long(i);
                on = find_skip_row(rows, in_case, r.renderer, r.mechanism, "on");
                if (on == kNone) on = baseline;
            } else {
                if (find_skip_row(rows, in_case, r.renderer, r.mechanism, "off") != kNone)
                    continue;  // listed with its off row
                on = long(i);
                off = baseline;
            }
            if (on == kNone || off == kNone) continue;
            const Row &a = rows[size_t(on)], &b = rows[size_t(off)];
            const std::string mechanism = r.mechanism == "both" ? "early termination + "
                                                                  "empty-space skipping"
                                                                : r.mechanism;
            const double speedup = b.median_ms / a.median_ms;
            md += "| " + mechanism + " | " + r.renderer + " | " + fmt(a.median_ms, 1) + " | " +
                  fmt(b.median_ms, 1) + " | " + fmt(speedup, 2) + "x | " +
                  std::to_string(a.samples) + " | " + std::to_string(b.samples) + " | " +
                  fmt(a.psnr, 2) + " |\n";
            if (!speedups.count(mechanism)) order.push_back(mechanism);
            std::string& s = speedups[mechanism];
            s += (s.empty() ? "" : ", ") + r.renderer + " " + fmt(speedup, 2) + "x";
        }
        md += "\n" + offered;
        md += "\nSpeed-up per mechanism on " + c + ":\n\n";
        for (const std::string& m : order) md += "- " + m + ": " + speedups[m] + "\n";
    }
    return md + "\n";
}

std::string narrow_section(const std::vector<Row>& rows) {
    const std::vector<size_t> narrow = select_rows(
        rows, [](const Row& r) { return r.section == "narrow-tf" && std::isfinite(r.median_ms); });
    if (narrow.empty()) return "";
    const std::vector<std::string> widths =
        distinct(rows, narrow, [](const Row& r) { return r.tf; });
    std::vector<double> widest;
    for (size_t i : narrow)
        if (rows[i].tf == widths.front()) widest.push_back(rows[i].median_ms);
    const double budget = median(widest);
    const std::vector<std::string> renderers =
        distinct(rows, narrow, [](const Row& r) { return r.renderer; });
    std::string md =
        "## Narrow transfer functions (Weiss & Westermann, EuroVis 2021)\n\nML 128^3, one box "
        "of the given width around density 128/255 whose absorptivity and emission grow as 1 / "
        "width. Per renderer the setting whose time is closest to the budget of " +
        fmt(budget, 1) +
        " ms (the median time of every row at the widest band); PSNR dB (ms, setting):\n\n"
        "| band |";
    for (const std::string& r : renderers) md += " " + r + " |";
    md += "\n|---|";
    for (size_t k = 0; k < renderers.size(); ++k) md += "---|";
    md += "\n";
    for (const std::string& w : widths) {
        md += "| " + w + " |";
        for (const std::string& name : renderers) {
            const long i = closest_to_budget(rows,
                                             select_rows(rows,
                                                         [&](const Row& r) {
                                                             return r.section == "narrow-tf" &&
                                                                    r.tf == w && r.renderer == name;
                                                         }),
                                             budget);
            md += i == kNone ? " - |"
                             : " " + fmt(rows[size_t(i)].psnr, 2) + " (" +
                                   fmt(rows[size_t(i)].median_ms, 1) + ", " +
                                   setting_of(rows[size_t(i)]) + ") |";
        }
        md += "\n";
    }
    return md + "\nEvery step side by side: the narrow-tf table below.\n\n";
}

std::string scaling_section(const std::vector<Row>& rows, const std::string& section,
                            const char* title, bool by_pixels) {
    const std::vector<size_t> idx =
        select_rows(rows, [&](const Row& r) { return r.section == section; });
    if (idx.empty()) return "";
    const std::vector<std::string> renderers =
        distinct(rows, idx, [](const Row& r) { return r.renderer; });
    const auto key = [&](const Row& r) {
        return by_pixels ? std::to_string(r.width) + "x" + std::to_string(r.height) : r.dims;
    };
    std::string md = std::string("## ") + title + "\n\nMedian ms per frame (" +
                     (by_pixels ? "ns per pixel" : "ns per voxel") +
                     "), 2 threads, step 1, "
                     "linear, skipping on.\n\n| " +
                     (by_pixels ? "image" : "volume") + " |";
    for (const std::string& r : renderers) md += " " + r + " |";
    md += "\n|---|";
    for (size_t k = 0; k < renderers.size(); ++k) md += "---|";
    md += "\n";
    for (const std::string& k : distinct(rows, idx, key)) {
        md += "| " + k + " |";
        for (const std::string& name : renderers) {
            std::string cell = " - |";
            for (size_t i : idx) {
                const Row& r = rows[i];
                if (r.renderer != name || key(r) != k) continue;
                const double units = by_pixels ? double(r.width) * r.height : double(r.voxels);
                cell = " " + fmt(r.median_ms, 1) + " (" + fmt(r.median_ms * 1e6 / units, 2) + ") |";
            }
            md += cell;
        }
        md += "\n";
    }
    return md + "\n";
}

}  // namespace

std::string summary_markdown(const Plan& plan, const RunInfo& info, const std::vector<Row>& rows) {
    std::string md = "# vvis bench --" + info.mode + "\n\n" + std::to_string(rows.size()) +
                     " rows in " + seconds_text(info.total_s) + " on " +
                     std::to_string(info.cores) +
                     " cores (load average before: " + info.load_before +
                     ", after: " + info.load_after + "); sections:";
    for (const auto& [name, s] : info.sections) md += " " + name + " " + seconds_text(s) + ",";
    md.back() = '.';
    md += " Times: the median of at least " + std::to_string(plan.runs) +
          " runs per row (rows under " + fmt(kMinRowMs / plan.runs, 0) +
          " ms a run get up to 4 x as many), wall clock per frame. Files: suite.csv, suite.md; "
          "plot: bench/run-suite.\n\n";
    md += fastest_section(plan, rows);
    md += skip_section(rows);
    md += narrow_section(rows);
    md += scaling_section(rows, "scale-image", "Scaling with image size (ML 128^3)", true);
    md += scaling_section(rows, "scale-volume", "Scaling with volume size (ML n^3)", false);
    md += cases_section(rows);
    md += "## What this run leaves out\n\n";
    for (const std::string& s : plan.left_out) md += "- " + s + "\n";
    return md;
}

std::string row_tables(const std::vector<Row>& rows) {
    std::string md = "# Every row\n";
    std::vector<size_t> all(rows.size());
    for (size_t i = 0; i < rows.size(); ++i) all[i] = i;
    for (const std::string& section : distinct(rows, all, [](const Row& r) { return r.section; })) {
        md += "\n## " + section +
              "\n\n| case | TF | image | renderer | setting | mechanism | median ms | first ms | "
              "samples | skipped | terminated | tex bytes | PSNR dB | RMSE | max abs | note |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for (const Row& r : rows) {
            if (r.section != section) continue;
            md += "| " + r.case_name + " | " + r.tf + " | " + std::to_string(r.width) + "x" +
                  std::to_string(r.height) + " | " + r.renderer + " | " + setting_of(r) + " | " +
                  (r.mechanism.empty() ? "" : r.mechanism + " " + r.state) + " | " +
                  fmt(r.median_ms, 1) + " | " + fmt(r.first_ms, 1) + " | " +
                  std::to_string(r.samples) + " | " + std::to_string(r.bricks_skipped) + " | " +
                  std::to_string(r.rays_terminated) + " | " +
                  std::to_string(r.texture_bytes_built) + " | " + fmt(r.psnr, 2) + " | " +
                  fmt(r.rmse, 5) + " | " + fmt(r.max_abs, 4) + " | " + r.note + " |\n";
        }
    }
    return md;
}

}  // namespace vvis::app::suite
