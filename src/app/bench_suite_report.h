// The markdown of `vvis bench --quick|--full`: the summary (printed and at the top of
// suite.md), computed only from the measured rows, and the tables of every row.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "app/bench_suite.h"

namespace vvis::app::suite {

struct RunInfo {
    std::string mode;  // quick, full
    int cores = 0;
    std::string load_before, load_after;  // /proc/loadavg
    double total_s = 0;
    std::vector<std::pair<std::string, double>> sections;  // name, seconds
};

std::string summary_markdown(const Plan& plan, const RunInfo& info, const std::vector<Row>& rows);
std::string row_tables(const std::vector<Row>& rows);

}  // namespace vvis::app::suite
