// The decisions `vvis bench --quick|--full` takes from its rows (src/app/bench_suite_rows.h),
// on hand-made rows: the fastest row at a PSNR, Pareto fronts, the row nearest a time budget,
// and the CSV form; and the options it refuses (exit 2) before measuring anything. No timing
// is measured here.
#include <gtest/gtest.h>

#include <cmath>

#include "app/bench_suite_rows.h"
#include "test_util.h"

namespace vvis::app::suite {
namespace {

Row row(const std::string& renderer, double ms, double psnr) {
    Row r;
    r.section = "matrix";
    r.renderer = renderer;
    r.median_ms = ms;
    r.psnr = psnr;
    return r;
}

std::vector<size_t> all(const std::vector<Row>& rows) {
    return select_rows(rows, [](const Row&) { return true; });
}

TEST(BenchSuite, MedianOfOddEvenAndNoValues) {
    EXPECT_EQ(median({5, 1, 3}), 3);
    EXPECT_EQ(median({4, 1, 3, 2}), 2.5);
    EXPECT_TRUE(std::isnan(median({})));
}

TEST(BenchSuite, FastestAtLeastPicksTheFastestRowReachingTheThreshold) {
    const std::vector<Row> rows = {row("a", 10, 29.9), row("b", 20, 30.0), row("c", 15, 41),
                                   row("d", 5, NAN), row("e", 40, 52)};
    EXPECT_EQ(fastest_at_least(rows, all(rows), 30), 2);  // c: 15 ms, 41 dB
    EXPECT_EQ(fastest_at_least(rows, all(rows), 41), 2);  // exactly at the threshold
    EXPECT_EQ(fastest_at_least(rows, all(rows), 45), 4);
    EXPECT_EQ(fastest_at_least(rows, all(rows), 60), kNone);
    EXPECT_EQ(fastest_at_least(rows, all(rows), 0), 0);  // the NaN row never qualifies
    EXPECT_EQ(fastest_at_least(rows, {0, 1}, 30), 1);    // only the candidates count
    EXPECT_EQ(fastest_at_least(rows, {}, 0), kNone);
}

TEST(BenchSuite, FastestAtLeastBreaksTimeTiesByAccuracyAndSkipsUntimedRows) {
    const std::vector<Row> rows = {row("a", 10, 35), row("b", 10, 38), row("c", NAN, 60)};
    EXPECT_EQ(fastest_at_least(rows, all(rows), 30), 1);
    EXPECT_EQ(fastest_at_least(rows, all(rows), 50), kNone);
}

TEST(BenchSuite, InfinitePsnrReachesEveryThreshold) {
    const std::vector<Row> rows = {row("a", 10, INFINITY), row("b", 5, 20)};
    EXPECT_EQ(fastest_at_least(rows, all(rows), 50), 0);
}

TEST(BenchSuite, ParetoFrontKeepsOnlyUndominatedRowsSortedByTime) {
    // (ms, dB): b is dominated by a (slower and less accurate), e by d (same time, less
    // accurate), f is as accurate as c but slower.
    const std::vector<Row> rows = {row("a", 10, 30), row("b", 12, 28), row("c", 20, 40),
                                   row("d", 30, 45), row("e", 30, 44), row("f", 35, 40),
                                   row("g", 5, 20),  row("h", 50, NAN)};
    const std::vector<size_t> front = pareto_front(rows, all(rows));
    EXPECT_EQ(front, (std::vector<size_t>{6, 0, 2, 3}));
}

TEST(BenchSuite, ParetoFrontOfIdenticalRowsKeepsTheFirst) {
    const std::vector<Row> rows = {row("a", 10, 30), row("b", 10, 30)};
    EXPECT_EQ(pareto_front(rows, all(rows)), (std::vector<size_t>{0}));
    EXPECT_TRUE(pareto_front(rows, {}).empty());
}

TEST(BenchSuite, ClosestToBudgetComparesOnALogScale) {
    // Budget 10 ms: 5 ms is a factor 2 away, 19 ms a factor 1.9.
    const std::vector<Row> rows = {row("a", 5, 30), row("b", 19, 30), row("c", NAN, 30)};
    EXPECT_EQ(closest_to_budget(rows, all(rows), 10), 1);
    EXPECT_EQ(closest_to_budget(rows, {0}, 10), 0);
    EXPECT_EQ(closest_to_budget(rows, {2}, 10), kNone);
}

TEST(BenchSuite, DescribeNamesOnlyWhatApplies) {
    Row r = row("raycast-1", 1, 1);
    r.step = 0.5;
    r.interp = "linear";
    r.skipping = "on";
    r.threads = 2;
    EXPECT_EQ(describe(r), "raycast-1 step 0.5 linear, skipping on, 2 threads");
    Row s = row("shearwarp", 1, 1);
    s.interp = "nearest";
    s.skipping = "n/a";
    s.setting = "scale 2";
    s.threads = 1;
    EXPECT_EQ(describe(s), "shearwarp nearest, scale 2, 1 thread");
}

TEST(BenchSuite, CsvLineHasOneFieldPerColumnAndQuotesCommas) {
    Row r = row("texture", 12.5, INFINITY);
    r.note = "not run: a, b";
    r.setting = "say \"hi\"";
    const std::string line = csv_line(r);
    const auto fields = [](const std::string& s) {
        int n = 1;
        bool quoted = false;
        for (char c : s) {
            if (c == '"') quoted = !quoted;
            if (c == ',' && !quoted) ++n;
        }
        return n;
    };
    EXPECT_EQ(fields(line), fields(csv_header()));
    EXPECT_NE(line.find("\"not run: a, b\""), std::string::npos);
    EXPECT_NE(line.find("\"say \"\"hi\"\"\""), std::string::npos);
    EXPECT_NE(line.find(",inf,"), std::string::npos);  // PSNR of identical images
    EXPECT_EQ(line.back(), '\n');
}

TEST(BenchSuite, FmtShowsMissingAndInfiniteValues) {
    EXPECT_EQ(fmt(NAN, 2), "-");
    EXPECT_EQ(fmt(INFINITY, 2), "inf");
    EXPECT_EQ(fmt(36.4567, 2), "36.46");
}

// Each refused before anything is rendered, with a message naming the option.
TEST(BenchSuite, BadOptionsExitWith2) {
    const std::string sample = "'" + std::string(VVIS_SOURCE_DIR) + "/data/brainsmall.dat'";
    const struct {
        std::string args, names;
    } cases[] = {
        {"bench", "FILE"},
        {"bench --quick --full", "--quick"},
        {"bench --quick " + sample, "FILE"},
        {"bench --quick --size 12x12", "--size"},
        {"bench --full --tf x.xml", "--tf"},
        {"bench --quick --runs 3", "--runs"},
        {"bench --quick --renderers raycast-1,nope", "--renderers"},
        {"bench --quick --shared-data /nonexistent/vvis-data", "--shared-data"},
        {"bench " + sample + " --sample x.dat", "--sample"},
    };
    for (const auto& c : cases) {
        const test::RunResult r = test::run_vvis(c.args);
        EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
        EXPECT_NE(r.output.find(c.names), std::string::npos) << c.args << "\n" << r.output;
    }
}

}  // namespace
}  // namespace vvis::app::suite
