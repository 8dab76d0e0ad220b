#include "app/bench_suite_rows.h"

#include <algorithm>
#include <cstdio>

namespace vvis::app::suite {

double median(std::vector<double> values) {
    if (values.empty()) return NAN;
    std::sort(values.begin(), values.end());
    const size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

long fastest_at_least(const std::vector<Row>& rows, const std::vector<size_t>& candidates,
                      double min_psnr) {
    long best = kNone;
    for (size_t i : candidates) {
        const Row& r = rows[i];
        if (!(r.psnr >= min_psnr) || !std::isfinite(r.median_ms)) continue;
        if (best == kNone) {
            best = long(i);
            continue;
        }
        const Row& b = rows[size_t(best)];
        if (r.median_ms < b.median_ms || (r.median_ms == b.median_ms && r.psnr > b.psnr))
            best = long(i);
    }
    return best;
}

std::vector<size_t> pareto_front(const std::vector<Row>& rows,
                                 const std::vector<size_t>& candidates) {
    std::vector<size_t> order;
    for (size_t i : candidates)
        if (std::isfinite(rows[i].median_ms) && !std::isnan(rows[i].psnr)) order.push_back(i);
    // By time, the more accurate first among equal times; then a row is on the front when
    // it is more accurate than every faster one.
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        if (rows[a].median_ms != rows[b].median_ms) return rows[a].median_ms < rows[b].median_ms;
        return rows[a].psnr > rows[b].psnr;
    });
    std::vector<size_t> front;
    for (size_t i : order)
        if (front.empty() || rows[i].psnr > rows[front.back()].psnr) front.push_back(i);
    return front;
}

long closest_to_budget(const std::vector<Row>& rows, const std::vector<size_t>& candidates,
                       double budget_ms) {
    long best = kNone;
    double best_distance = 0;
    for (size_t i : candidates) {
        const double ms = rows[i].median_ms;
        if (!(ms > 0) || !std::isfinite(ms)) continue;
        const double distance = std::fabs(std::log(ms / budget_ms));
        if (best == kNone || distance < best_distance) {
            best = long(i);
            best_distance = distance;
        }
    }
    return best;
}

std::string fmt(double value, int decimals) {
    if (std::isnan(value)) return "-";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
    return buf;
}

std::string describe(const Row& row) {
    std::string s = row.renderer;
    char buf[64];
    if (!std::isnan(row.step)) {
        std::snprintf(buf, sizeof buf, " step %g", row.step);
        s += buf;
    }
    if (!row.interp.empty()) s += " " + row.interp;
    if (!row.setting.empty()) s += ", " + row.setting;
    if (!row.skipping.empty() && row.skipping != "n/a") s += ", skipping " + row.skipping;
    if (row.threads > 0)
        s += ", " + std::to_string(row.threads) + (row.threads == 1 ? " thread" : " threads");
    return s;
}

namespace {

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

std::string csv_number(double v, const char* format) {
    if (std::isnan(v)) return "";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

}  // namespace

std::string csv_header() {
    return "section,case,tf,renderer,backend,step,interp,skipping,threads,setting,mechanism,state,"
           "width,height,view,"
           "dims,voxels,views,runs,median_ms,first_ms,samples,bricks_skipped,rays_terminated,"
           "texture_bytes_built,psnr_db,rmse,max_abs,note\n";
}

std::string csv_line(const Row& r) {
    std::string s;
    const auto add = [&](const std::string& f) { s += (s.empty() ? "" : ",") + csv_field(f); };
    add(r.section);
    add(r.case_name);
    add(r.tf);
    add(r.renderer);
    add(r.backend);
    add(csv_number(r.step, "%g"));
    add(r.interp);
    add(r.skipping);
    add(r.threads > 0 ? std::to_string(r.threads) : "");
    add(r.setting);
    add(r.mechanism);
    add(r.state);
    add(std::to_string(r.width));
    add(std::to_string(r.height));
    add(r.view);
    add(r.dims);
    add(std::to_string(r.voxels));
    add(std::to_string(r.views));
    add(std::to_string(r.runs));
    add(csv_number(r.median_ms, "%.3f"));
    add(csv_number(r.first_ms, "%.3f"));
    add(std::to_string(r.samples));
    add(std::to_string(r.bricks_skipped));
    add(std::to_string(r.rays_terminated));
    add(std::to_string(r.texture_bytes_built));
    add(csv_number(r.psnr, "%.3f"));
    add(csv_number(r.rmse, "%.6f"));
    add(csv_number(r.max_abs, "%.6f"));
    add(r.note);
    return s + "\n";
}

}  // namespace vvis::app::suite
