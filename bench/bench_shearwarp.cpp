// shearwarp: setup (RLE build), time per frame and error (issue 5's acceptance table),
// with VolPack (Lacroute's shear-warp library) as a peer in the same run.
//
//   build/bench_shearwarp [--size N] [--views V] [--runs R] [--out DIR] [--sample FILE]
//                         [--cases ml,sphere,sample,boxes] [--interp linear,nearest]
//                         [--scales 1,2,3] [--threads 1,2] [--no-reference] [--no-volpack]
//                         [--grid-limit] [--minima ROUNDS] [--gradient central|fourth-order]
//                         [--psnr-views P]
//
// Cases: Marschner-Lobb 128^3 and the 256^3 test sphere (uint8) with the ML ramp TF of
// bench_render (lit, headlight), PSNR against `reference --analytic ml|sphere`; the bundled
// sample with its automatic TF against the grid reference, and the sample again under three
// boxes over density x gradient (classify/tf_presets.h, the boundary and inside boxes; no
// VolPack rows: the peer cannot select by gradient; PSNR on the first view only), the usual
// vvis TF and a 256 x 256 material table. N x N orthographic (default
// 512), V views around Y at elevation 20 (default 8), PSNR on the first view. For interp
// linear/nearest x intermediate scale 1/2/3 x threads 1/2 (plus VolPack's minimum voxel
// opacity 0.05 at scale 1): RLE build ms (median of 3 cold builds of the one axis the first
// view needs, on fresh pages: release_cached_blocks and malloc_trim first; the voxel field
// they copy from, made once per volume and gradients, and under a TF with gradient bins its
// bins, made once per volume and table size, are timed apart, as VolPack's raw voxels are not
// in its setup either), the rebuild after a TF edit (median of 3: the encodings
// dropped, their blocks reused, core/memory.h), the cold build of all three axes, median
// over R runs of the mean frame ms, PSNR, fraction of voxels processed (samples / voxels). VolPack
// rows (when CMake found it, bench/peers/volpack_peer.h): the same scene, TF (classify's tables),
// views and framing through vpClassifyVolume (setup: classification and the run-length encodings of
// all three axes, on fresh pages; rebuild: a second vpClassifyVolume) and vpRenderClassifiedVolume
// (frame: vpShadeTable + render), single-threaded;
// RGB, grey where the TF is grey, and minimum voxel opacity 0.05. Prints one markdown table and,
// per case, issue 5's targets. With
// --out DIR, writes the first view of the reference, shearwarp and VolPack as PNGs there.
// --interp, --scales, --threads choose the vvis rows; --no-reference skips the reference
// renders (PSNR "-": for profiling and quick timings), --no-volpack the peer. --grid-limit
// also renders, for the analytic cases' first view, the exact `reference` on the grid and
// raycast-1 with cubic reconstruction at step 1/4, against the analytic reference: how close
// to the signal a renderer that samples this grid and these gradients gets (with
// --gradient fourth-order the gradients limit it less: see bench/results/shearwarp-512.md).
// --minima ROUNDS prints instead, per case x interp x scale x threads, the composite and warp
// times as the mean over the views of each view's fastest of ROUNDS frames (for A/B runs of
// two builds on a shared machine; with --no-reference it renders nothing else).
// Before and after the frames it prints the one-way latency of a cache line between two
// threads (bench_util.h): the two-thread rows move with it.
// --gradient FILTER estimates the voxel gradients of every case with that filter
// (core/gradient.h; default central); vvis and the VolPack rows the targets use get the same
// gradients (the same scene), and with fourth-order one more VolPack row shades with central
// differences, vvis's default (the analytic cases only: the sample's reference is rendered
// from the scene, with the scene's normals).
// --psnr-views P: the PSNR column is the mean over the first P views (default 1: the first
// view only), each against its own reference render; the grid limit stays the first view's.
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "bench_util.h"
#include "classify/suggest.h"
#include "classify/tf_presets.h"
#include "classify/tf_xml.h"
#include "core/generators.h"
#include "core/io/io_util.h"
#include "core/memory.h"
#include "core/metrics.h"
#include "core/progress.h"
#include "core/volume_io.h"
#include "cpu/registry.h"
#include "cpu/shearwarp.h"
#include "cpu/shearwarp_rle.h"
#ifdef VVIS_HAVE_VOLPACK
#include "peers/volpack_peer.h"
#endif

using namespace vvis;

namespace {

const char* kRampTf = bench::marschner_lobb_ramp_tf();

// The cases' TFs: Marschner-Lobb's ramp for the analytic cases, the automatic TF for the
// sample, three boxes over density x gradient around its best isovalue for "boxes".
TransferFunction case_transfer_function(const std::string& key, const Volume& volume) {
    if (key == "ml" || key == "sphere") return parse_transfer_function(kRampTf, "ramp");
    if (key == "boxes") {
        const std::vector<IsovalueSuggestion> best = suggest_isovalues(volume, 1);
        TransferFunction tf = boundary_boxes_tf(best.empty() ? 0.5 : best.front().density);
        // Without the shell below the boundary: at the sample's boundary (0.13) it would
        // reach down to the air, and every ray would cross a glowing fog.
        tf.items.resize(2);
        return tf;
    }
    return automatic_transfer_function(volume);
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// One row of the combined table.
struct Row {
    std::string renderer, interp, scale;
    ShearWarpOptions options;  // shearwarp rows: as rendered
    Interpolation interpolation = Interpolation::Linear;
    int threads = 1;
    double setup_ms = 0, rebuild_ms = 0, setup_all_ms = 0, rebuild_all_ms = 0, frame_ms = 0,
           psnr = 0, processed = 0;
    bool volpack = false;
};

void print_row(const std::string& name, const Row& r) {
    char psnr_text[32] = "-";
    if (!std::isnan(r.psnr)) std::snprintf(psnr_text, sizeof psnr_text, "%.2f", r.psnr);
    std::printf("| %s | %s | %s | %s | %d | %.1f | %.1f | %.1f | %.1f | %.2f | %s | %.1f %% |\n",
                name.c_str(), r.renderer.c_str(), r.interp.c_str(), r.scale.c_str(), r.threads,
                r.setup_ms, r.rebuild_ms, r.setup_all_ms, r.rebuild_all_ms, r.frame_ms, psnr_text,
                100.0 * r.processed);
    std::fflush(stdout);
}

#ifdef VVIS_HAVE_VOLPACK
// Target 2 again with the two renderers interleaved frame by frame (the chosen 2-thread
// shearwarp row, VolPack RGB at its defaults), so that the machine's drift over the
// seconds between the table's rows (frame times of one binary vary by about +-20 % here)
// falls on both alike: per round the mean over the views and the ratio of the two, then the
// medians over 2 x runs rounds (the verdict from the median ratio: a ratio of two frames a
// millisecond apart is what the machine's drift disturbs least).
template <class ViewAt>
std::string interleaved_target2(const std::string& name, const Scene& scene, const Row& fast,
                                int views, int runs, const ViewAt& view_at) {
    try {
        bench::VolPackPeer peer(scene, {});
        peer.classify();
        RenderSettings s;
        s.interpolation = fast.interpolation;
        ShearWarpRenderer r(fast.options);
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(2));
        RenderStats st;
        bench::VolPackFrame f;
        for (int k = 0; k < views; ++k) r.render(scene, view_at(k), s, &st);
        for (int k = 0; k < views; ++k) peer.render(view_at(k), 3, &f);
        std::vector<double> sw, vp, ratio;
        for (int round = 0; round < 2 * runs; ++round) {
            double a = 0, b = 0;
            for (int k = 0; k < views; ++k) {
                r.render(scene, view_at(k), s, &st);
                a += st.total_ms;
                peer.render(view_at(k), 3, &f);
                b += f.total_ms();
            }
            sw.push_back(a / views), vp.push_back(b / views), ratio.push_back(b / a);
        }
        const double ms_sw = median(sw), ms_vp = median(vp), x = median(ratio);
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "%s: target 2, interleaved frame by frame (%d rounds): %s %s/%s 2 threads "
                      "%.2f ms, VolPack rgb %.2f ms (medians); median ratio per round %.2fx -> %s",
                      name.c_str(), 2 * runs, fast.renderer.c_str(), fast.interp.c_str(),
                      fast.scale.c_str(), ms_sw, ms_vp, x, x >= 2 ? "holds" : "misses");
        return buf;
    } catch (const std::exception& e) {
        return name + ": target 2, interleaved: VolPack failed: " + e.what();
    }
}
#endif

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> case_names = {"ml", "sphere", "sample", "boxes"};
    std::vector<Interpolation> interps = {Interpolation::Linear, Interpolation::Nearest};
    std::vector<int> scales = {1, 2, 3}, thread_counts = {1, 2};
    bool with_reference = true, with_volpack = true, grid_limit = false, lists_ok = true;
    int minima = 0;  // --minima ROUNDS
    GradientFilter gradient_filter = GradientFilter::Central;
    int psnr_views = 1;
    const auto int_list = [&](const char* text) {
        std::vector<int> out;
        for (const std::string& item : bench::split_list(text)) {
            const int n = bench::parse_int(item, "--scales/--threads");
            if (n < 1 || n > 8) lists_ok = false;
            out.push_back(n);
        }
        return out;
    };
    std::vector<char*> rest = {argv[0]};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (i + 1 < argc && a == "--cases") {
            case_names = bench::split_list(argv[++i]);
        } else if (i + 1 < argc && a == "--interp") {
            interps.clear();
            for (const std::string& item : bench::split_list(argv[++i])) {
                if (item == "linear")
                    interps.push_back(Interpolation::Linear);
                else if (item == "nearest")
                    interps.push_back(Interpolation::Nearest);
                else
                    lists_ok = false;
            }
        } else if (i + 1 < argc && a == "--scales") {
            scales = int_list(argv[++i]);
        } else if (i + 1 < argc && a == "--threads") {
            thread_counts = int_list(argv[++i]);
        } else if (a == "--no-reference") {
            with_reference = false;
        } else if (a == "--no-volpack") {
            with_volpack = false;
        } else if (a == "--grid-limit") {
            grid_limit = true;
        } else if (i + 1 < argc && a == "--psnr-views") {
            psnr_views = std::atoi(argv[++i]);
            lists_ok = lists_ok && psnr_views > 0;
        } else if (i + 1 < argc && a == "--gradient") {
            lists_ok = lists_ok && parse_gradient_filter(argv[++i], &gradient_filter);
        } else if (i + 1 < argc && a == "--minima") {
            minima = std::atoi(argv[++i]);
            lists_ok = lists_ok && minima > 0;
        } else {
            rest.push_back(argv[i]);
        }
    }
#ifndef VVIS_HAVE_VOLPACK
    (void)with_volpack;  // nothing to switch off
#endif
    bench::RenderBenchOptions opts;
    if (!lists_ok || interps.empty() || scales.empty() || thread_counts.empty() ||
        !bench::parse_render_bench_options(int(rest.size()), rest.data(), true, &opts)) {
        std::fprintf(
            stderr,
            "  [--cases ml,sphere,sample,boxes] [--interp linear,nearest] [--scales 1,2,3]\n"
            "  [--threads 1,2] [--no-reference] [--no-volpack] [--grid-limit]\n"
            "  [--minima ROUNDS] [--gradient central|fourth-order] [--psnr-views P]\n");
        return 2;
    }
    if (grid_limit && !with_reference)
        std::fprintf(stderr,
                     "bench_shearwarp: --grid-limit needs the reference: ignored with "
                     "--no-reference\n");
    const int size = opts.size, views = opts.views, runs = opts.runs;
    psnr_views = std::min(psnr_views, views);
    const std::string& sample = opts.sample;
    const std::string& out = opts.out;
    if (!out.empty()) std::filesystem::create_directories(out);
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
        std::string key, name;
        Volume volume;
        Scene scene;
        Scene central_scene;            // --gradient other than central: VolPack's extra row
        Image reference;                // the first view's
        std::vector<Image> references;  // the first --psnr-views views'
        // The mean PSNR over those views: first is view 0's image, view(k) renders view k.
        double mean_psnr(const Image& first, const std::function<Image(int)>& view) const {
            double sum = psnr(first, references[0]);
            for (size_t k = 1; k < references.size(); ++k) sum += psnr(view(int(k)), references[k]);
            return sum / double(references.size());
        }
        double grid_psnr = 0, cubic_psnr = 0;  // --grid-limit
    };
    std::vector<Case> cases;
    for (const std::string& key : case_names) {
        Case k;
        k.key = key;
        if (key == "ml") {
            k.name = "marschner-lobb 128^3";
            k.volume = make_marschner_lobb(128);
        } else if (key == "sphere") {
            k.name = "sphere 256^3";
            k.volume = make_test_sphere(256);
        } else if (key == "sample") {
            k.name = "bundled sample";
            k.volume = read_volume(sample);
        } else if (key == "boxes") {
            k.name = "bundled sample, boxes over density x gradient";
            k.volume = read_volume(sample);
        } else {
            std::fprintf(stderr, "bench_shearwarp: unknown case %s (ml, sphere, sample, boxes)\n",
                         key.c_str());
            return 2;
        }
        cases.push_back(std::move(k));
    }
    std::vector<std::string> notes;
    for (Case& k : cases) {
        const TransferFunction tf = case_transfer_function(k.key, k.volume);
        SceneOptions so;
        so.gradient_filter = gradient_filter;
        k.scene = prepare_scene(k.volume, tf, so);
#ifdef VVIS_HAVE_VOLPACK
        // Only against an analytic signal: the sample's grid reference has the scene's normals.
        if (gradient_filter != GradientFilter::Central && with_volpack && minima == 0 &&
            (k.key == "ml" || k.key == "sphere"))
            k.central_scene = prepare_scene(k.volume, tf);
#endif
        if (!with_reference) continue;
        RenderSettings s;
        s.analytic = k.key == "ml" || k.key == "sphere" ? k.key : "";
        std::fprintf(stderr, "bench_shearwarp: reference for %s ...\n", k.name.c_str());
        // The boxes' exact reference takes ~30 s a view at 512^2 (their inside box fills the
        // head): its PSNR is the first view's only.
        const int reference_views = k.key == "boxes" ? 1 : psnr_views;
        for (int v = 0; v < reference_views; ++v)
            k.references.push_back(
                create_renderer("reference")->render(k.scene, view_at(v), s, nullptr));
        k.reference = k.references[0];
        if (!out.empty()) write_image(k.reference, io::join_path(out, k.key + "-reference.png"));
        if (!grid_limit || s.analytic.empty()) continue;
        std::fprintf(stderr, "bench_shearwarp: grid limit for %s ...\n", k.name.c_str());
        k.grid_psnr = psnr(create_renderer("reference")->render(k.scene, view_at(0), {}, nullptr),
                           k.reference);
        RenderSettings cubic;
        cubic.interpolation = Interpolation::Cubic;
        cubic.step = 0.25;
        k.cubic_psnr = psnr(
            create_renderer("raycast-1")->render(k.scene, view_at(0), cubic, nullptr), k.reference);
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "%s: grid limit (first view, against the analytic signal): exact reference "
                      "on the grid %.2f dB, raycast-1 cubic step 0.25 %.2f dB",
                      k.name.c_str(), k.grid_psnr, k.cubic_psnr);
        notes.push_back(buf);
    }
    // Where the host put the two vCPUs moves the two-thread figures (bench_util.h).
    const auto print_latency = [](const char* when) {
        const double ns = bench::cache_line_latency_ns();
        if (std::isnan(ns))
            std::printf(
                "Cache line between two threads (%s): not measured (one usable CPU, or "
                "too busy)\n\n",
                when);
        else
            std::printf("Cache line between two threads (%s): %.0f ns one way\n\n", when, ns);
    };
    print_latency("before the frames");
    if (minima > 0) {
        // Per phase, the mean over the views of each view's fastest of ROUNDS frames: on a
        // shared machine the minimum of many frames is what moves least between runs, so two
        // builds run one after the other several times compare by it (A/B of a change).
        std::printf(
            "%dx%d, %d views at elevation 20, per view the minimum of %d frames\n\n"
            "| case | interp | scale | threads | composite ms | warp ms |\n"
            "|---|---|---|---|---|---|\n",
            size, size, views, minima);
        for (const Case& c : cases)
            for (Interpolation interp : interps)
                for (int scale : scales)
                    for (int threads : thread_counts) {
                        tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                                  size_t(threads));
                        RenderSettings s;
                        s.interpolation = interp;
                        ShearWarpRenderer r(ShearWarpOptions{0.0, scale});
                        std::vector<double> composite(size_t(views), 1e300), warp = composite;
                        for (int round = 0; round < minima; ++round)
                            for (int k = 0; k < views; ++k) {
                                r.render(c.scene, view_at(k), s, nullptr);
                                composite[size_t(k)] =
                                    std::min(composite[size_t(k)], r.last_frame().composite_ms);
                                warp[size_t(k)] = std::min(warp[size_t(k)], r.last_frame().warp_ms);
                            }
                        double cm = 0, wm = 0;
                        for (int k = 0; k < views; ++k)
                            cm += composite[size_t(k)] / views, wm += warp[size_t(k)] / views;
                        std::printf("| %s | %s | %d | %d | %.3f | %.3f |\n", c.name.c_str(),
                                    interpolation_name(interp), scale, threads, cm, wm);
                    }
        std::printf("\n");
        print_latency("after the frames");
        return 0;
    }
    const std::string psnr_of =
        psnr_views > 1 ? "the mean over the first " + std::to_string(psnr_views) + " views"
                       : std::string("of the first view");
    std::printf("%dx%d, %d views at elevation 20, median of %d runs, %s gradients, PSNR %s\n\n",
                size, size, views, runs, gradient_filter_name(gradient_filter), psnr_of.c_str());
#ifndef VVIS_HAVE_VOLPACK
    std::printf("VolPack was not found at configure time (volpack.h + libvolpack): vvis only.\n\n");
#endif
    std::printf(
        "| case | renderer | interp | scale | threads | setup (RLE) cold ms | rebuild after a TF "
        "edit ms | RLE 3 axes cold ms | 3 axes rebuilt ms | median ms/frame | PSNR dB | voxels "
        "processed |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Case& c : cases) {
        std::vector<Row> rows;
        // Untimed: the first encodings of a process pay the heap's growth and first page
        // touches (per thread count: each worker allocates from its own arena), which would
        // otherwise land on whichever row comes first.
        for (int threads : thread_counts) {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                      size_t(threads));
            for (Interpolation interp : interps) {
                RenderSettings s;
                s.interpolation = interp;
                ShearWarpRenderer warm;
                warm.render(c.scene, view_at(0), s, nullptr);
            }
        }
        // ---- vvis shearwarp ----
        struct Config {
            Interpolation interp;
            int scale;
            double min_opacity;
        };
        std::vector<Config> configs;
        for (Interpolation interp : interps)
            for (int scale : scales) configs.push_back({interp, scale, 0.0});
        if (std::find(scales.begin(), scales.end(), 1) != scales.end())
            for (Interpolation interp : interps) configs.push_back({interp, 1, 0.05});
        for (const Config& cfg : configs) {
            for (int threads : thread_counts) {
                tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                          size_t(threads));
                RenderSettings s;
                s.interpolation = cfg.interp;
                const ShearWarpOptions so{cfg.min_opacity, cfg.scale};
                ShearWarpRenderer r(so);
                RenderStats st;
                const Image first = r.render(c.scene, view_at(0), s, &st);
                const double voxels_ms = r.last_frame().voxels_ms;
                double voxels_mb =
                    (r.voxel_field() ? double(r.voxel_field()->samples.size() * sizeof(SwSample) +
                                              r.voxel_field()->x_major.size())
                                     : 0.0) +
                    (r.bin_field() ? double(r.bin_field()->bins.size() * sizeof(uint16_t)) : 0.0);
                voxels_mb /= 1e6;
                Row row;
                row.renderer = cfg.min_opacity > 0 ? "shearwarp min-opacity 0.05" : "shearwarp";
                row.options = so;
                row.interpolation = cfg.interp;
                row.interp = interpolation_name(cfg.interp);
                row.scale = std::to_string(cfg.scale);
                row.threads = threads;
                {  // Setup: the median of three fresh builds of the first view's axis.
                    std::vector<double> builds;
                    for (int k = 0; k < 3; ++k) {
                        release_cached_blocks();  // a cold build: fresh pages (memory.h)
                        ShearWarpRenderer fresh(so);
                        builds.push_back(fresh
                                             .encoding(c.scene, r.last_frame().axis,
                                                       cfg.interp != Interpolation::Nearest)
                                             ->build_ms);
                    }
                    row.setup_ms = median(builds);
                }
                {  // After a TF edit: the encodings are dropped (their blocks kept for reuse,
                   // core/memory.h), the voxel field is kept, and the axis is built again.
                    ShearWarpRenderer re(so);
                    const bool linear = cfg.interp != Interpolation::Nearest;
                    re.encoding(c.scene, r.last_frame().axis, linear);
                    ShearWarpOptions other = so;
                    other.min_opacity = so.min_opacity > 0 ? 0.0 : 0.01;
                    std::vector<double> builds;
                    for (int k = 0; k < 3; ++k) {
                        re.set_options(other);  // drops the encodings, as a new TF does
                        re.set_options(so);
                        builds.push_back(
                            re.encoding(c.scene, r.last_frame().axis, linear)->build_ms);
                    }
                    row.rebuild_ms = median(builds);
                    for (int axis = 0; axis < 3; ++axis) re.encoding(c.scene, axis, linear);
                    re.set_options(other);
                    re.set_options(so);
                    for (int axis = 0; axis < 3; ++axis)
                        row.rebuild_all_ms += re.encoding(c.scene, axis, linear)->build_ms;
                }
                if (!out.empty() && threads == 1 && cfg.scale == 1 && cfg.min_opacity == 0)
                    write_image(first,
                                io::join_path(out, c.key + "-shearwarp-" + row.interp + ".png"));
                double encoded_mb = 0;
                {  // All three axes, as VolPack's vpClassifyVolume builds them.
                    release_cached_blocks();
                    ShearWarpRenderer all(so);
                    for (int axis = 0; axis < 3; ++axis) {
                        const auto e =
                            all.encoding(c.scene, axis, cfg.interp != Interpolation::Nearest);
                        row.setup_all_ms += e->build_ms;
                        encoded_mb += double(e->byte_count()) / 1e6;
                    }
                }
                // Build every axis the views need before timing frames.
                for (int k = 0; k < views; ++k) r.render(c.scene, view_at(k), s, &st);
                std::vector<double> per_run;
                // Where the frame time goes (RenderStats / last_frame()), over all frames.
                double setup_ms = 0, composite_ms = 0, warp_ms = 0, total_ms = 0;
                double samples = 0;
                for (int run = 0; run < runs; ++run) {
                    double ms = 0, fraction = 0;
                    for (int k = 0; k < views; ++k) {
                        r.render(c.scene, view_at(k), s, &st);
                        ms += st.total_ms;
                        fraction += r.last_frame().fraction_processed();
                        total_ms += st.total_ms;
                        setup_ms += st.setup_ms;
                        composite_ms += r.last_frame().composite_ms;
                        warp_ms += r.last_frame().warp_ms;
                        samples += double(r.last_frame().samples);
                    }
                    per_run.push_back(ms / views);
                    row.processed = fraction / views;
                }
                row.frame_ms = median(per_run);
                row.psnr = with_reference
                               ? c.mean_psnr(first,
                                             [&](int k) {
                                                 return r.render(c.scene, view_at(k), s, nullptr);
                                             })
                               : NAN;
                print_row(c.name, row);
                if (cfg.scale == 1 && cfg.min_opacity == 0) {
                    const double n = double(runs) * views;
                    char buf[512];
                    std::snprintf(buf, sizeof buf,
                                  "%s: shearwarp %s/1/%d thread%s: mean frame %.2f ms = tables "
                                  "%.2f + composite %.2f + warp %.2f + other %.2f ms; %.0f "
                                  "samples/frame, %.0f ns of composite per sample; RLE of the 3 "
                                  "axes %.1f MB; voxel field (with its bins under a 2D TF) %.1f "
                                  "ms, %.1f MB (once per volume, not in setup, as VolPack's raw "
                                  "voxels)",
                                  c.name.c_str(), row.interp.c_str(), threads,
                                  threads > 1 ? "s" : "", total_ms / n, setup_ms / n,
                                  composite_ms / n, warp_ms / n,
                                  (total_ms - setup_ms - composite_ms - warp_ms) / n, samples / n,
                                  samples > 0 ? composite_ms * 1e6 / samples : 0.0, encoded_mb,
                                  voxels_ms, voxels_mb);
                    notes.push_back(buf);
                }
                rows.push_back(row);
            }
        }
#ifdef VVIS_HAVE_VOLPACK
        // ---- VolPack ----
        // No VolPack rows (and so no target lines) for the boxes: the peer weights its
        // materials per density byte, and these boxes also select by gradient length.
        if (with_volpack && c.key == "boxes")
            notes.push_back(c.name +
                            ": no VolPack rows (the peer's materials are weighted per "
                            "density byte; these boxes also select by gradient)");
        if (with_volpack && c.key != "boxes") try {
                struct VpConfig {
                    int channels;
                    double min_opacity;
                };
                // One VolPack row: classified already; label_extra names a variant.
                const auto measure = [&](bench::VolPackPeer& peer, const VpConfig& cfg,
                                         double setup, double rebuild,
                                         const std::string& label_extra) {
                    Row row;
                    row.volpack = true;
                    row.renderer = std::string("volpack ") + (cfg.channels == 3 ? "rgb" : "grey") +
                                   (cfg.min_opacity > 0 ? " min-opacity 0.05" : "") + label_extra +
                                   " (" + std::to_string(peer.materials(cfg.channels)) +
                                   " material" + (peer.materials(cfg.channels) > 1 ? "s" : "") +
                                   ")";
                    row.interp = "pre-classified bilinear";
                    row.scale = "1";
                    row.threads = 1;
                    row.setup_ms = row.setup_all_ms = setup;
                    row.rebuild_ms = row.rebuild_all_ms = rebuild;
                    bench::VolPackFrame f;
                    const Image first = peer.render(view_at(0), cfg.channels, &f);
                    row.psnr =
                        with_reference
                            ? c.mean_psnr(
                                  first,
                                  [&](int k) { return peer.render(view_at(k), cfg.channels, &f); })
                            : NAN;
                    if (!out.empty())
                        write_image(
                            first,
                            io::join_path(
                                out, c.key + "-volpack-" + (cfg.channels == 3 ? "rgb" : "grey") +
                                         (cfg.min_opacity > 0 ? "-min" : "") +
                                         (label_extra.empty() ? "" : "-central") + ".png"));
                    for (int k = 0; k < views; ++k) peer.render(view_at(k), cfg.channels, &f);
                    std::vector<double> per_run, shade;
                    for (int run = 0; run < runs; ++run) {
                        double ms = 0, shade_ms = 0;
                        for (int k = 0; k < views; ++k) {
                            peer.render(view_at(k), cfg.channels, &f);
                            ms += f.total_ms();
                            shade_ms += f.shade_ms;
                        }
                        per_run.push_back(ms / views);
                        shade.push_back(shade_ms / views);
                    }
                    row.frame_ms = median(per_run);
                    row.processed = peer.stored_fraction();
                    print_row(c.name, row);
                    rows.push_back(row);
                    char buf[256];
                    std::snprintf(buf, sizeof buf,
                                  "%s: %s: raw voxels %.0f ms (not in setup), vpShadeTable %.2f "
                                  "ms of the frame, RLE of the 3 axes %.1f MB; voxels column = "
                                  "voxels stored in the RLE",
                                  c.name.c_str(), row.renderer.c_str(), peer.prepare_ms(),
                                  median(shade), peer.rle_mb());
                    notes.push_back(buf);
                };
                bench::VolPackPeer peer(c.scene, {});
                if (!peer.warning().empty())
                    notes.push_back(c.name + ": VolPack: " + peer.warning());
                std::vector<VpConfig> vp_configs = {{3, 0.0}};
                if (peer.grey_ok()) vp_configs.push_back({1, 0.0});
                vp_configs.push_back({3, 0.05});
                double classified_at = -1, setup = 0, rebuild = 0;
                for (const VpConfig& cfg : vp_configs) {
                    if (cfg.min_opacity != classified_at) {
                        peer.set_min_voxel_opacity(cfg.min_opacity);
                        release_cached_blocks();  // and malloc_trim: fresh pages, as for vvis
                        setup = peer.classify();
                        rebuild = peer.classify();  // its blocks freed and taken again
                        classified_at = cfg.min_opacity;
                    }
                    measure(peer, cfg, setup, rebuild, "");
                }
                if (c.central_scene.volume) {  // VolPack shading vvis's default gradients
                    bench::VolPackPeer central(c.central_scene, {});
                    if (!central.warning().empty())
                        notes.push_back(c.name +
                                        ": VolPack, central gradients: " + central.warning());
                    release_cached_blocks();
                    const double cold = central.classify();
                    measure(central, {3, 0.0}, cold, central.classify(), ", central gradients");
                }
            } catch (const std::exception& e) {
                notes.push_back(c.name + ": VolPack failed: " + e.what());
            }
        // ---- issue 5's targets ----
        const Row* vp = nullptr;
        for (const Row& r : rows)
            if (r.volpack && r.renderer.find("rgb") != std::string::npos &&
                r.renderer.find("min-opacity") == std::string::npos &&
                r.renderer.find("central") == std::string::npos)
                vp = &r;
        const Row* sw1 = nullptr;
        for (const Row& r : rows)
            if (!r.volpack && r.renderer == "shearwarp" && r.interp == "linear" && r.scale == "1" &&
                r.threads == 1)
                sw1 = &r;
        if (vp && sw1 && with_reference) {
            char buf[512];
            std::snprintf(
                buf, sizeof buf,
                "%s: target 1 (shearwarp linear/1/1 thread no slower, >= 6 dB "
                "higher): %.2f vs %.2f ms, %+.2f dB -> %s",
                c.name.c_str(), sw1->frame_ms, vp->frame_ms, sw1->psnr - vp->psnr,
                sw1->frame_ms <= vp->frame_ms && sw1->psnr >= vp->psnr + 6 ? "holds" : "misses");
            notes.push_back(buf);
            if (c.grid_psnr > 0) {
                const double best = std::max(c.grid_psnr, c.cubic_psnr);
                std::snprintf(buf, sizeof buf,
                              "%s: target 1 asks %.2f dB; the best of the grid-limit renders "
                              "reaches %.2f dB (%+.2f dB over VolPack)%s",
                              c.name.c_str(), vp->psnr + 6, best, best - vp->psnr,
                              best < vp->psnr + 6
                                  ? ": beyond what this grid allows with these gradients"
                                  : "");
                notes.push_back(buf);
            }
            const Row* fast = nullptr;
            for (const Row& r : rows)
                if (!r.volpack && r.threads == 2 && r.psnr >= vp->psnr &&
                    (!fast || r.frame_ms < fast->frame_ms))
                    fast = &r;
            if (fast)
                std::snprintf(buf, sizeof buf,
                              "%s: target 2 (>= 2x faster at equal PSNR, 2 threads): fastest "
                              "2-thread row with PSNR >= %.2f dB is %s %s/%s at %.2f ms "
                              "(%.2f dB): %.2fx -> %s",
                              c.name.c_str(), vp->psnr, fast->renderer.c_str(),
                              fast->interp.c_str(), fast->scale.c_str(), fast->frame_ms, fast->psnr,
                              vp->frame_ms / fast->frame_ms,
                              vp->frame_ms >= 2 * fast->frame_ms ? "holds" : "misses");
            else
                std::snprintf(buf, sizeof buf,
                              "%s: target 2: no 2-thread shearwarp row reaches VolPack's %.2f dB "
                              "-> misses",
                              c.name.c_str(), vp->psnr);
            notes.push_back(buf);
            if (fast)
                notes.push_back(interleaved_target2(c.name, c.scene, *fast, views, runs, view_at));
            // Target 3 on fresh pages and after a TF edit: the first axis and all three.
            const auto target3 = [&](const char* when, double volpack, double first, double all) {
                std::snprintf(buf, sizeof buf,
                              "%s: target 3 %s: VolPack %.1f ms, shearwarp linear/1 thread first "
                              "axis %.1f ms, all 3 axes %.1f ms -> %s",
                              c.name.c_str(), when, volpack, first, all,
                              all <= volpack     ? "holds (3 axes)"
                              : first <= volpack ? "holds for one axis only"
                                                 : "misses");
                notes.push_back(buf);
            };
            target3("(RLE build no slower than VolPack's, fresh pages)", vp->setup_ms,
                    sw1->setup_ms, sw1->setup_all_ms);
            target3("after a TF edit (freed blocks reused)", vp->rebuild_ms, sw1->rebuild_ms,
                    sw1->rebuild_all_ms);
        }
#endif
    }
    std::printf("\n");
    for (const std::string& n : notes) std::printf("- %s\n", n.c_str());
    std::printf("\n");
    print_latency("after the frames");
    return 0;
}
