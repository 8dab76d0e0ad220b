// `vvis bench --quick|--full`: the benchmark suite of issue 8, run time against error
// (DESIGN.md section 6). Every registry renderer x setting on analytic and real cases, the
// effect of each skipping mechanism, scaling in image and volume size, and narrowing
// transfer functions; CSV, markdown summary and (bench/run-suite) a plot.
//
//   bench_suite.cpp           options, the quick and full plans, progress, output files
//   bench_suite_cases.cpp     volumes, transfer functions, references, measuring rows
//   bench_suite_matrix.cpp    section "matrix" (renderer x setting) and "narrow-tf"
//   bench_suite_skip.cpp      sections "skip" (skip effectiveness) and "scale-*"
//   bench_suite_report.h/cpp  the markdown summary and tables, from the rows alone
//   bench_suite_rows.h        rows and the decisions taken from them (tested)
//
// Times are wall-clock milliseconds per frame: the median over runs (at least 5; more for
// fast rows) of the mean over the views. Errors (RMSE, PSNR, max abs over RGB in [0, 1]) are
// against the `reference` renderer: sampling the continuous function (settings.analytic) for the
// Marschner-Lobb and sphere cases, the grid for the real volumes; several views pool
// their squared errors.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "app/bench_suite_rows.h"
#include "cpu/renderer.h"

namespace vvis::app::suite {

struct SuiteOptions {
    bool full = false;
    std::string out = "out/bench-suite";
    int runs = 5;
    std::vector<std::string> renderers;  // empty: every registry renderer
    std::string sample;                  // the bundled sample volume
    std::string shared_data;             // the folder of ../shared/data
};

// What one mode measures; every section reads it.
struct Plan {
    bool full = false;
    int runs = 5, views = 1;
    int headline_size = 512;  // image side of ML 128^3 (the summary's case)
    int other_size = 256;     // image side of every other matrix case
    std::vector<int> ml_sides, sphere_sides;
    bool extra_tfs_everywhere = false;  // band and boxes on every case, not only ML 128^3
    std::vector<double> steps;          // the headline case's steps
    std::vector<double> case_steps;     // every other case's
    std::vector<double> cubic_steps, nearest_steps;  // headline only
    std::vector<int> threads;                        // thread counts of the headline case
    double detail_min_step = 1;  // headline: skipping-off and 1-thread rows at steps >= this
    int gl_plans = 2;            // texture plans per GL renderer
    std::vector<int> image_sides, volume_sides;  // scaling
    int scale_volume_size = 512;                 // image side of the volume scaling
    std::vector<double> band_widths, narrow_steps;
    int skip_size = 256, narrow_size = 256;
    std::vector<std::string> renderers;  // registry names measured (no reference)
    std::string sample, shared_data;
    std::vector<std::string> shared_files;  // matrix cases from shared_data
    std::vector<std::string> left_out;      // what the plan leaves out, for the summary
};

Plan make_plan(const SuiteOptions& options);

// Progress on stderr: "bench suite [matrix 12/340, 1m23s] ml-128 ramp raycast-1 ...".
class Log {
  public:
    Log();
    void section(const std::string& name, size_t rows);
    void row(const Row& row);               // one finished row, counted
    void note(const std::string& message);  // anything else
    double elapsed_s() const;               // since the suite started
    double section_s() const;               // since the current section started

  private:
    using Clock = std::chrono::steady_clock;
    Clock::time_point start_, section_start_;
    std::string section_;
    size_t total_ = 0, done_ = 0;
};

// A volume, a transfer function, the views and their ground truth.
struct Target {
    std::string case_name, tf_name;
    std::string analytic;  // "ml", "sphere", or "" for the grid reference
    std::shared_ptr<const Volume> volume;
    std::shared_ptr<const Scene> scene;
    std::vector<View> views;
    std::vector<Image> references;  // per view; empty until add_references
    double reference_ms = 0;        // time of all reference images
};

// ---- bench_suite_cases.cpp ----
std::shared_ptr<const Volume> marschner_lobb_volume(int side);
std::shared_ptr<const Volume> test_sphere_volume(int side);
std::shared_ptr<const Volume> read_case_volume(const std::string& path);

TransferFunction ramp_tf();  // bench_util.h's ML ramp (lit)
// The band's centre on Marschner-Lobb: 128/255, on a bin of the 8-bit material table, so
// table-based renderers see bands narrower than a bin (at 0.5, between two bins, they see
// nothing below 1/255) and their error shows the bin width, not a miss.
constexpr double kBandCenter = 128.0 / 255.0;
TransferFunction band_tf(double center, double width);  // one box, opacity ~ 1 / width
TransferFunction boxes_tf();                            // three boxes over density x gradient
// The density of the volume's strongest boundary (suggest_isovalues; 0.5 for none).
double boundary_density(const Volume& volume);
// The band, box set and automatic TFs placed at a volume's strongest boundaries.
TransferFunction band_tf_for(const Volume& volume, double width);
TransferFunction boxes_tf_for(const Volume& volume);

// The suite's views, side x side pixels. Axis: azimuth 0, elevation 0, the view of the
// issue-4/5 Marschner-Lobb targets (bench_render's first view), then azimuth 45 and 90 at
// elevation 0. Oblique: azimuth 30, elevation 25, then (120, -40) and (215, 10); on the
// Marschner-Lobb grids it shows the cut rings on the side faces, where even the grid
// reference is ~25 dB from the continuous function.
enum class ViewKind { Axis, Oblique };
std::vector<View> suite_views(ViewKind kind, int views, int side);

Target make_target(const std::string& case_name, const std::string& tf_name,
                   const std::string& analytic, std::shared_ptr<const Volume> volume,
                   TransferFunction tf, std::vector<View> views, bool force_gradients = false);
// Renders the reference images (the `reference` renderer, 2 threads) and adds a row of
// section "reference" with its time.
void add_references(Target& target, Log& log, std::vector<Row>* rows);

// One renderer x setting on a target: `runs` runs over every view (more, up to 4 x, for
// rows whose runs take under kMinRowMs / runs); time, work, and the
// error against compare (per view; nullptr: no error). first_image: the first view's
// image of the first run, when wanted. Fills the row's measured and case fields; the
// caller fills section, renderer fields and the setting.
constexpr double kMinRowMs = 300;
// Several settings measured in rounds: each run renders every variant once, in turn, so a
// change in the machine's load hits them alike (the skip section's on/off pairs). A
// variant's first image is taken before the next variant renders, so a later variant may
// compare with an earlier one's.
struct Variant {
    const Target* target = nullptr;
    Renderer* renderer = nullptr;
    RenderSettings settings;
    const std::vector<Image>* compare = nullptr;
    Image* first_image = nullptr;
};
std::vector<Row> measure_rounds(const std::vector<Variant>& variants, int threads, int runs);
Row measure(const Target& target, Renderer& renderer, const RenderSettings& settings, int threads,
            int runs, const std::vector<Image>* compare, Image* first_image = nullptr);

// Renderers whose image is the emission-absorption optical model (comparable with the
// reference); the others (mip, minip, xray, first-hit, iso) show other quantities.
bool shows_optical_model(const std::string& renderer);
std::string renderer_backend(const std::string& renderer);  // "cpu" / "gl" from the registry

// ---- bench_suite_matrix.cpp ----
void run_matrix(const Plan& plan, Log& log, std::vector<Row>& rows);
void run_narrow_tf(const Plan& plan, Log& log, std::vector<Row>& rows);
// ---- bench_suite_skip.cpp ----
void run_skip(const Plan& plan, Log& log, std::vector<Row>& rows);
void run_scaling(const Plan& plan, Log& log, std::vector<Row>& rows);

// ---- bench_suite.cpp ----
// Runs the plan, writes options.out/suite.csv and suite.md, prints the summary to stdout.
void run_suite(const SuiteOptions& options);

}  // namespace vvis::app::suite
