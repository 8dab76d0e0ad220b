// vvis bench FILE: every renderer of the registry (CPU, then GL) on one volume and view, the median
// run time of several runs beside the error against `reference` (RMSE, PSNR, max abs over
// RGB in [0, 1], computed on the float images). Writes each image and a markdown and CSV
// table into --out. The README's main job runs this on the bundled sample.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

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
};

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
    write_image(reference, io::join_path(o.out, "reference.png"));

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
    size_t done = 0;
    for (const std::string& name : names) {
        ++done;
        if (name == "reference") continue;
        std::fprintf(stderr, "bench: [%zu/%zu] %s\n", done, names.size(), name.c_str());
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
        write_image(image, io::join_path(o.out, name + ".png"));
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
    io::write_file_atomic(md_path,
                          [&](std::FILE* f) { io::write_bytes(f, md.data(), md.size(), md_path); });
    io::write_file_atomic(
        csv_path, [&](std::FILE* f) { io::write_bytes(f, csv.data(), csv.size(), csv_path); });
    std::printf("%s %dx%d, step %g, %d threads:\n\n%s\n", v.source.c_str(), width, height, o.step,
                ref_stats.threads, md.c_str());
}

}  // namespace

void add_bench_command(CLI::App& app) {
    auto o = std::make_shared<BenchOptions>();
    auto* cmd = app.add_subcommand(
        "bench",
        "run time against error: every renderer on one view, median of --runs, PSNR "
        "against reference; images and renderers.md/.csv into --out");
    cmd->add_option("FILE", o->files, "volume file")->required();
    cmd->add_option("--tf", o->tf, "transfer function XML (default: automatic)");
    cmd->add_option("--out", o->out, "output folder (default out)");
    cmd->add_option("--size", o->size, "image size WxH (default 256x256)");
    cmd->add_option("--step", o->step, "step in units of the X spacing (default 1)");
    cmd->add_option("--runs", o->runs, "runs per renderer; the median is reported (default 5)");
    cmd->add_option("--azimuth", o->azimuth, "degrees");
    cmd->add_option("--elevation", o->elevation, "degrees");
    cmd->add_option("--renderers", o->renderers,
                    "comma-separated subset (default: every renderer, GL ones where GL works)");
    add_input_options(*cmd, o->input);
    cmd->callback([o]() { run(*o); });
}

}  // namespace vvis::app
