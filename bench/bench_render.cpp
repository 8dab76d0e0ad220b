// Ray casters: run time against error (issue 4's speed and accuracy targets).
//
//   build/bench_render [--size N] [--views V] [--runs R] [--out DIR] [--sample FILE]
//                      [--renderers A,B] [--steps S,T] [--cases ml|sample|ml,sample]
//
// Case 1, Marschner-Lobb 128^3 (uint8): ramp opacity 0 below 112/255, 1 above 144/255 per
// voxel length, white, Phong ka 0.2 kd 0.7 ks 0.3 n 20, headlight, two-sided; N x N
// orthographic (default 512), image height 1.5 x the volume extent; V views around Y at
// elevation 0 (default 8). Error: PSNR against `reference --analytic ml` (the
// continuous function) on the first view. Case 2, the bundled sample with its automatic
// TF against the grid reference.
// For raycast-1/2/preint x step (1, 0.5, 0.25) x skipping on/off x threads 1/2: the median
// over R runs (default 3) of the mean frame time over the views, PSNR, and samples per
// second per core. Writes DIR/render.md and DIR/render.csv (default out/bench-render).
// --renderers, --steps and --cases restrict the table (for quick measurements).
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_util.h"
#include "classify/suggest.h"
#include "classify/tf_xml.h"
#include "core/generators.h"
#include "core/io/io_util.h"
#include "core/metrics.h"
#include "core/progress.h"
#include "core/volume_io.h"
#include "cpu/registry.h"

using namespace vvis;

namespace {

const char* kRampTf = bench::marschner_lobb_ramp_tf();

struct Case {
    std::string name;
    const Scene* scene;
    Image reference;  // first view
};

}  // namespace

int main(int argc, char** argv) {
    // This bench's own filters; the rest go to the shared option parser.
    std::vector<std::string> renderers = {"raycast-1", "raycast-2", "raycast-preint"};
    std::vector<double> steps = {1.0, 0.5, 0.25};
    bool with_ml = true, with_sample = true;
    std::vector<char*> rest = {argv[0]};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (i + 1 < argc && a == "--renderers") {
            renderers = bench::split_list(argv[++i]);
        } else if (i + 1 < argc && a == "--steps") {
            steps.clear();
            for (const std::string& t : bench::split_list(argv[++i]))
                steps.push_back(bench::parse_number(t, "--steps"));
        } else if (i + 1 < argc && a == "--cases") {
            const std::vector<std::string> names = bench::split_list(argv[++i]);
            with_ml = std::find(names.begin(), names.end(), "ml") != names.end();
            with_sample = std::find(names.begin(), names.end(), "sample") != names.end();
        } else {
            rest.push_back(argv[i]);
        }
    }
    for (double st : steps)
        if (!(st > 0)) {
            std::fprintf(stderr, "bench_render: --steps needs positive numbers\n");
            return 2;
        }
    if (renderers.empty() || steps.empty() || !(with_ml || with_sample)) {
        std::fprintf(stderr, "bench_render: empty --renderers, --steps or --cases\n");
        return 2;
    }
    bench::RenderBenchOptions opts;
    opts.out = "out/bench-render";
    if (!bench::parse_render_bench_options(int(rest.size()), rest.data(), true, &opts)) {
        std::fprintf(stderr, "  [--renderers A,B] [--steps S,T] [--cases ml,sample]\n");
        return 2;
    }
    const int size = opts.size, views = opts.views, runs = opts.runs;
    const std::string& out = opts.out;
    const std::string& sample = opts.sample;
    if (std::system(("mkdir -p '" + out + "'").c_str()) != 0) return 1;
    set_progress_enabled(false);
    register_cpu_renderers();
    const Volume ml = make_marschner_lobb(128);
    const Scene ml_scene = prepare_scene(ml, parse_transfer_function(kRampTf, "ramp"));
    const Volume brain = read_volume(sample);
    const Scene brain_scene = prepare_scene(brain, automatic_transfer_function(brain));

    const auto view_at = [&](int k) {
        View v;
        v.width = v.height = size;
        v.azimuth = 360.0 * k / views;
        v.elevation = 0;  // the setting: 8 views around Y
        return v;
    };
    std::vector<Case> cases;
    if (with_ml) {
        std::fprintf(stderr, "bench_render: analytic ML reference %dx%d (slow) ...\n", size, size);
        RenderSettings s;
        s.analytic = "ml";
        cases.push_back({"marschner-lobb 128^3", &ml_scene,
                         create_renderer("reference")->render(ml_scene, view_at(0), s, nullptr)});
        write_image(cases.back().reference, io::join_path(out, "ml-reference.png"));
    }
    if (with_sample) {
        std::fprintf(stderr, "bench_render: sample reference ...\n");
        cases.push_back({"bundled sample", &brain_scene,
                         create_renderer("reference")
                             ->render(brain_scene, view_at(0), RenderSettings{}, nullptr)});
        write_image(cases.back().reference, io::join_path(out, "sample-reference.png"));
    }
    std::string md =
        "| case | renderer | step | skipping | threads | median ms/frame | PSNR dB | "
        "samples/s/core |\n"
        "|---|---|---|---|---|---|---|---|\n";
    std::string csv =
        "case,renderer,step,skipping,threads,median_ms_per_frame,psnr_db,samples_per_s_per_core\n";
    int done = 0, total = int(cases.size() * renderers.size() * steps.size()) * 2 * 2;
    for (const Case& c : cases) {
        for (const std::string& name : renderers) {
            std::unique_ptr<Renderer> r = create_renderer(name);
            for (double step : steps) {
                for (bool skipping : {true, false}) {
                    for (int threads : {1, 2}) {
                        std::fprintf(stderr,
                                     "bench_render: [%d/%d] %s %s step %g %s %d thread(s)\n",
                                     ++done, total, c.name.c_str(), name.c_str(), step,
                                     skipping ? "skip" : "noskip", threads);
                        tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                                  size_t(threads));
                        RenderSettings s;
                        s.step = step;
                        s.empty_space_skipping = skipping;
                        std::vector<double> per_run;
                        int64_t samples = 0;
                        double error = 0;
                        for (int run = 0; run < runs; ++run) {
                            // Slow configurations (over 5 s a run) are measured once.
                            if (run == 1 && per_run[0] * views > 5000) break;
                            double ms = 0;
                            samples = 0;
                            for (int k = 0; k < views; ++k) {
                                RenderStats st;
                                const Image img = r->render(*c.scene, view_at(k), s, &st);
                                ms += st.total_ms;
                                samples += st.samples;
                                if (k == 0 && run == 0) error = psnr(img, c.reference);
                            }
                            per_run.push_back(ms / views);
                        }
                        std::sort(per_run.begin(), per_run.end());
                        const double med = per_run[per_run.size() / 2];
                        const double rate = double(samples) / views / (med / 1000.0) / threads;
                        char line[400];
                        std::snprintf(line, sizeof line,
                                      "| %s | %s | %g | %s | %d | %.1f | %.2f | %.3g |\n",
                                      c.name.c_str(), name.c_str(), step, skipping ? "on" : "off",
                                      threads, med, error, rate);
                        md += line;
                        std::printf("%s", line);
                        std::fflush(stdout);
                        std::snprintf(line, sizeof line, "%s,%s,%g,%d,%d,%.3f,%.3f,%.4g\n",
                                      c.name.c_str(), name.c_str(), step, skipping, threads, med,
                                      error, rate);
                        csv += line;
                    }
                }
            }
        }
    }
    const std::string md_path = io::join_path(out, "render.md"),
                      csv_path = io::join_path(out, "render.csv");
    io::write_file_atomic(md_path,
                          [&](std::FILE* f) { io::write_bytes(f, md.data(), md.size(), md_path); });
    io::write_file_atomic(
        csv_path, [&](std::FILE* f) { io::write_bytes(f, csv.data(), csv.size(), csv_path); });
    std::printf("\n%dx%d, %d views around Y, median of %d runs\n\n%s", size, size, views, runs,
                md.c_str());
    return 0;
}
