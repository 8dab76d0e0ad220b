// vvis bench FILE: every renderer of the registry (CPU, then GL) on one volume and view, the median
// run time of several runs beside the error against `reference` (RMSE, PSNR, max abs over
// RGB in [0, 1], computed on the float images). Writes each image and a markdown and CSV
// table into --out. The README's main job runs this on the bundled sample.
// vvis bench --quick|--full: the benchmark suite (bench_suite.h); this file only wires it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/bench_suite.h"
#include "app/commands.h"
#include "classify/suggest.h"
#include "classify/tf_xml.h"
#include "core/error.h"
#include "core/io/io_util.h"
#include "core/metrics.h"
#include "core/progress.h"
#include "cpu/registry.h"

namespace vvis::app {

namespace {

struct BenchOptions {
    std::vector<std::string> files;
    InputOptions input;
    std::string tf, out = "out", size = "256x256", renderers;
    double step = 1, azimuth = 0, elevation = 0;
    int runs = 5;
    bool quick = false, full = false;
    std::string sample, shared_data;
};

// Options of one mode given in the other: the suite chooses its own cases and views.
void check_mode(const BenchOptions& o, const std::vector<CLI::Option*>& file_only,
                const std::vector<CLI::Option*>& suite_only) {
    const bool suite = o.quick || o.full;
    if (o.quick && o.full)
        throw InputError("command line", "--quick", "give either --quick or --full, not both");
    if (suite && !o.files.empty())
        throw InputError("command line", "FILE",
                         "--quick and --full choose their own volumes; give no FILE");
    if (!suite && o.files.empty())
        throw InputError("command line", "FILE",
                         "needs a volume FILE, or --quick / --full for the benchmark suite");
    for (const CLI::Option* opt : suite ? file_only : suite_only)
        if (opt->count() > 0)
            throw InputError("command line", opt->get_name(),
                             suite ? "applies only to `vvis bench FILE`, not to the suite"
                                   : "applies only to `vvis bench --quick|--full`");
}

void run_suite(const BenchOptions& o, bool out_given) {
    suite::SuiteOptions s;
    s.full = o.full;
    if (out_given) s.out = o.out;
    s.runs = o.runs;
    std::string rest = o.renderers;
    for (size_t p; (p = rest.find(',')) != std::string::npos; rest = rest.substr(p + 1))
        s.renderers.push_back(rest.substr(0, p));
    if (!rest.empty()) s.renderers.push_back(rest);
    s.sample = o.sample;
    s.shared_data = o.shared_data;
    suite::run_suite(s);
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void run(const BenchOptions& o) {
    int width = 0, height = 0;
    parse_image_size(o.size, "--size", &width, &height);
    if (o.runs < 1) throw InputError("command line", "--runs", "needs at least 1");
    std::vector<std::string> names;
    if (o.renderers.empty()) {
        names = renderer_names();  // CPU, then GL where it was built
    } else {
        std::string rest = o.renderers;
        for (size_t p; (p = rest.find(',')) != std::string::npos; rest = rest.substr(p + 1))
            names.push_back(rest.substr(0, p));
        names.push_back(rest);
    }
    for (const std::string& n : names) create_renderer(n);  // unknown names fail here
    const Volume v = read_volume(o.files, to_read_options(o.input));
    TransferFunction tf =
        o.tf.empty() ? automatic_transfer_function(v) : load_transfer_function(o.tf);
    RenderSettings s;
    s.step = o.step;
    const std::vector<IsovalueSuggestion> best = suggest_isovalues(v, 1);
    s.isovalue = s.hit_threshold = best.empty() ? 0.5 : best.front().density;
    s.validate();
    SceneOptions so;
    so.need_gradients = true;
    const Scene scene = prepare_scene(v, std::move(tf), so);
    View view;
    view.width = width;
    view.height = height;
    view.azimuth = o.azimuth;
    view.elevation = o.elevation;

    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec) throw InputError(o.out, "--out", "cannot create the folder: " + ec.message());
    std::fprintf(stderr, "bench: reference image (step 1/64, double) ...\n");
    RenderStats ref_stats;
    const Image reference = create_renderer("reference")->render(scene, view, s, &ref_stats);
    write_image(opaque_over_black(reference), io::join_path(o.out, "reference.png"));

    std::string md = "| renderer | median ms (" + std::to_string(o.runs) +
                     " runs) | PSNR dB vs reference | RMSE | max abs | samples | bricks skipped | "
                     "rays terminated |\n|---|---|---|---|---|---|---|---|\n";
    std::string csv =
        "renderer,median_ms,psnr_db,rmse,max_abs,samples,bricks_skipped,rays_terminated\n";
    char line[512];
    std::snprintf(line, sizeof line,
                  "| reference | %.1f (1 run) | - | - | - | %lld | %lld | %lld |\n",
                  ref_stats.total_ms, (long long)ref_stats.samples,
                  (long long)ref_stats.bricks_skipped, (long long)ref_stats.rays_terminated);
    md += line;
    // The reference was rendered above: the count is of the others.
    const size_t total = size_t(std::count_if(
        names.begin(), names.end(), [](const std::string& n) { return n != "reference"; }));
    size_t done = 0;
    for (const std::string& name : names) {
        if (name == "reference") continue;
        ++done;
        std::fprintf(stderr, "bench: [%zu/%zu] %s\n", done, total, name.c_str());
        std::unique_ptr<Renderer> r;
        try {
            r = create_renderer(name);
        } catch (const InputError&) {
            throw;
        } catch (const std::runtime_error& e) {
            // A GL renderer on a machine without the GL back end: say so in the table.
            std::snprintf(line, sizeof line, "| %s | not run: %s | - | - | - | - | - | - |\n",
                          name.c_str(), e.what());
            md += line;
            continue;
        }
        std::vector<double> ms;
        Image image;
        RenderStats st;
        for (int run = 0; run < o.runs; ++run) {
            image = r->render(scene, view, s, &st);
            ms.push_back(st.total_ms);
        }
        write_image(opaque_over_black(image), io::join_path(o.out, name + ".png"));
        const ImageError e = compare_images(image, reference);
        // mip, minip, xray, first-hit and iso show other quantities than the optical model.
        const bool comparable = name == "raycast-1" || name == "raycast-2" ||
                                name == "raycast-preint" || name == "shearwarp" ||
                                name == "texture" || name == "texture-preint";
        if (comparable)
            std::snprintf(line, sizeof line,
                          "| %s | %.1f | %.2f | %.5f | %.4f | %lld | %lld | %lld |\n", name.c_str(),
                          median(ms), e.psnr, e.rmse, e.max_abs, (long long)st.samples,
                          (long long)st.bricks_skipped, (long long)st.rays_terminated);
        else
            std::snprintf(line, sizeof line,
                          "| %s | %.1f | (other quantity) | - | - | %lld | %lld | %lld |\n",
                          name.c_str(), median(ms), (long long)st.samples,
                          (long long)st.bricks_skipped, (long long)st.rays_terminated);
        md += line;
        std::snprintf(line, sizeof line, "%s,%.3f,%.3f,%.6f,%.6f,%lld,%lld,%lld\n", name.c_str(),
                      median(ms), comparable ? e.psnr : NAN, comparable ? e.rmse : NAN,
                      comparable ? e.max_abs : NAN, (long long)st.samples,
                      (long long)st.bricks_skipped, (long long)st.rays_terminated);
        csv += line;
    }
    const std::string md_path = io::join_path(o.out, "renderers.md");
    const std::string csv_path = io::join_path(o.out, "renderers.csv");
    // The table and its CSV belong together: both are written and synced before either
    // replaces an earlier run's file.
    io::write_files_atomic(
        {{md_path, [&](std::FILE* f) { io::write_bytes(f, md.data(), md.size(), md_path); }},
         {csv_path, [&](std::FILE* f) { io::write_bytes(f, csv.data(), csv.size(), csv_path); }}});
    std::printf("%s %dx%d, step %g, %d threads:\n\n%s\n", v.source.c_str(), width, height, o.step,
                ref_stats.threads, md.c_str());
    std::printf("plot of time against PSNR: python3 bench/plot_time_error.py %s %s\n",
                csv_path.c_str(), io::join_path(o.out, "renderers-time-psnr.png").c_str());
}

}  // namespace

void add_bench_command(CLI::App& app) {
    auto o = std::make_shared<BenchOptions>();
    auto* cmd = app.add_subcommand(
        "bench",
        "run time against error: every renderer on one view of FILE, median of --runs, PSNR "
        "against reference; images and renderers.md/.csv into --out. With --quick or --full "
        "instead of FILE: the benchmark suite (suite.csv, suite.md into --out)");
    cmd->add_option("FILE", o->files, "volume file");
    cmd->add_flag("--quick", o->quick,
                  "the suite, every section on fewer cases (about 5 minutes on 2 cores)");
    cmd->add_flag("--full", o->full, "the suite's complete matrix (under an hour on 2 cores)");
    CLI::Option* out =
        cmd->add_option("--out", o->out, "output folder (default out; the suite: out/bench-suite)");
    std::vector<CLI::Option*> file_only = {
        cmd->add_option("--tf", o->tf, "transfer function XML (default: automatic)"),
        cmd->add_option("--size", o->size, "image size WxH (default 256x256)"),
        cmd->add_option("--step", o->step, "step in units of the X spacing (default 1)"),
        cmd->add_option("--azimuth", o->azimuth, "degrees"),
        cmd->add_option("--elevation", o->elevation, "degrees")};
    cmd->add_option("--runs", o->runs,
                    "runs per renderer; the median is reported (default 5; the suite: >= 5)");
    cmd->add_option("--renderers", o->renderers,
                    "comma-separated subset (default: every renderer, GL ones where GL works)");
    const std::vector<CLI::Option*> suite_only = {
        cmd->add_option("--sample", o->sample,
                        "suite: the bundled sample (default: data/brainsmall.dat of the source)"),
        cmd->add_option("--shared-data", o->shared_data,
                        "suite: the folder of the shared volumes (default: ../shared/data beside "
                        "the source)")};
    add_input_options(*cmd, o->input);
    for (const char* name : {"--raw", "--spacing", "--series"})
        file_only.push_back(cmd->get_option(name));
    cmd->callback([o, out, file_only, suite_only]() {
        check_mode(*o, file_only, suite_only);
        if (o->quick || o->full)
            run_suite(*o, out->count() > 0);
        else
            run(*o);
    });
}

}  // namespace vvis::app
