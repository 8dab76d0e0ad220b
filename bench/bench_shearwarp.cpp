// shearwarp: setup (RLE build), time per frame and error (issue 5's acceptance table).
//
//   build/bench_shearwarp [--size N] [--views V] [--runs R] [--sample FILE]
//
// Cases: Marschner-Lobb 128^3 and the 256^3 test sphere (uint8) with the ML ramp TF of
// bench_render (lit, headlight), PSNR against `reference --analytic ml|sphere`; the bundled
// sample with its automatic TF against the grid reference. N x N orthographic (default
// 512), V views around Y at elevation 20 (default 8), PSNR on the first view. For interp
// linear/nearest x intermediate scale 1/2/3 x threads 1/2: RLE build ms (first frame of a
// fresh renderer), median over R runs of the mean frame ms, PSNR, fraction of voxels
// processed (samples / voxels). Prints a markdown table.
#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_util.h"
#include "classify/suggest.h"
#include "classify/tf_xml.h"
#include "core/generators.h"
#include "core/metrics.h"
#include "core/progress.h"
#include "core/volume_io.h"
#include "cpu/registry.h"
#include "cpu/shearwarp.h"

using namespace vvis;

namespace {

const char* kRampTf = bench::marschner_lobb_ramp_tf();

}  // namespace

int main(int argc, char** argv) {
    bench::RenderBenchOptions opts;
    if (!bench::parse_render_bench_options(argc, argv, false, &opts)) return 2;
    const int size = opts.size, views = opts.views, runs = opts.runs;
    const std::string& sample = opts.sample;
    set_progress_enabled(false);
    register_cpu_renderers();
    const auto view_at = [&](int k) {
        View v;
        v.width = v.height = size;
        v.azimuth = 360.0 * k / views;
        v.elevation = 20;
        return v;
    };
    struct Case {
        std::string name;
        Volume volume;
        Scene scene;
        Image reference;
    };
    std::vector<Case> cases(3);
    cases[0].name = "marschner-lobb 128^3";
    cases[0].volume = make_marschner_lobb(128);
    cases[1].name = "sphere 256^3";
    cases[1].volume = make_test_sphere(256);
    cases[2].name = "bundled sample";
    cases[2].volume = read_volume(sample);
    for (int c = 0; c < 3; ++c) {
        Case& k = cases[size_t(c)];
        k.scene = prepare_scene(k.volume, c < 2 ? parse_transfer_function(kRampTf, "ramp")
                                                : automatic_transfer_function(k.volume));
        RenderSettings s;
        s.analytic = c == 0 ? "ml" : (c == 1 ? "sphere" : "");
        std::fprintf(stderr, "bench_shearwarp: reference for %s ...\n", k.name.c_str());
        k.reference = create_renderer("reference")->render(k.scene, view_at(0), s, nullptr);
    }
    std::printf("%dx%d, %d views at elevation 20, median of %d runs\n\n", size, size, views, runs);
    std::printf(
        "| case | interp | scale | threads | setup (RLE) ms | median ms/frame | PSNR dB | voxels "
        "processed |\n"
        "|---|---|---|---|---|---|---|---|\n");
    for (const Case& c : cases) {
        for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest}) {
            for (int scale : {1, 2, 3}) {
                for (int threads : {1, 2}) {
                    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                              size_t(threads));
                    RenderSettings s;
                    s.interpolation = interp;
                    ShearWarpRenderer r({0, scale});
                    RenderStats st;
                    const Image first = r.render(c.scene, view_at(0), s, &st);
                    const double setup = r.last_frame().rle_build_ms;
                    const double error = psnr(first, c.reference);
                    // Build every axis the views need before timing frames.
                    for (int k = 0; k < views; ++k) r.render(c.scene, view_at(k), s, &st);
                    std::vector<double> per_run;
                    double fraction = 0;
                    for (int run = 0; run < runs; ++run) {
                        double ms = 0;
                        fraction = 0;
                        for (int k = 0; k < views; ++k) {
                            r.render(c.scene, view_at(k), s, &st);
                            ms += st.total_ms;
                            fraction += r.last_frame().fraction_processed();
                        }
                        per_run.push_back(ms / views);
                    }
                    std::sort(per_run.begin(), per_run.end());
                    std::printf("| %s | %s | %d | %d | %.1f | %.2f | %.2f | %.1f %% |\n",
                                c.name.c_str(), interpolation_name(interp), scale, threads, setup,
                                per_run[per_run.size() / 2], error, 100.0 * fraction / views);
                    std::fflush(stdout);
                }
            }
        }
    }
    return 0;
}
