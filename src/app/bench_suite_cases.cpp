// The suite's cases (volumes, transfer functions, views, references) and the measurement
// of one row (bench_suite.h).
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <variant>

#include "app/bench_suite.h"
#include "classify/suggest.h"
#include "classify/tf_presets.h"
#include "classify/tf_xml.h"
#include "core/generators.h"
#include "core/metrics.h"
#include "core/volume_io.h"
#include "cpu/reference.h"
#include "cpu/registry.h"

namespace vvis::app::suite {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Volumes stay shared while some section holds them (ML 128^3 is in every section).
std::shared_ptr<const Volume> cached(const std::string& key, Volume (*make)(int64_t, VoxelType),
                                     int side) {
    static std::mutex mutex;
    static std::map<std::string, std::weak_ptr<const Volume>> cache;
    std::lock_guard<std::mutex> lock(mutex);
    if (auto v = cache[key].lock()) return v;
    auto v = std::make_shared<const Volume>(make(side, VoxelType::UInt8));
    cache[key] = v;
    return v;
}

std::string dims_text(const Dims& d) {
    return std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z);
}

std::string view_text(const View& v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "azimuth %g elevation %g", v.azimuth, v.elevation);
    return buf;
}

Rgb scaled(Rgb c, double s) {
    return {float(c.r * s), float(c.g * s), float(c.b * s)};
}

}  // namespace

double boundary_density(const Volume& volume) {
    const std::vector<IsovalueSuggestion> best = suggest_isovalues(volume, 1);
    return best.empty() ? 0.5 : best.front().density;
}

std::shared_ptr<const Volume> marschner_lobb_volume(int side) {
    return cached("ml-" + std::to_string(side), &make_marschner_lobb, side);
}

std::shared_ptr<const Volume> test_sphere_volume(int side) {
    return cached("sphere-" + std::to_string(side), &make_test_sphere, side);
}

std::shared_ptr<const Volume> read_case_volume(const std::string& path) {
    return std::make_shared<const Volume>(read_volume(path));
}

TransferFunction ramp_tf() {
    return parse_transfer_function(marschner_lobb_ramp_tf_xml(), "ML ramp");
}

// One box of the band's width around center; its absorptivity and emission grow as
// 1 / width, so the band's integrated opacity stays the same while it narrows (Weiss &
// Westermann, EuroVis 2021: narrow TFs are where sampling ray casters fail). At width
// 0.05: absorptivity 0.4 per step-1 length, emission 0.3, diffuse 0.5 (warm white).
TransferFunction band_tf(double center, double width) {
    const double s = 0.05 / width;
    TransferFunction tf;
    char name[64];
    std::snprintf(name, sizeof name, "band %.4g wide at %.4g", width, center);
    tf.items.push_back(preset_box(name, center - width / 2, center + width / 2, 0, 1,
                                  scaled({0.3f, 0.24f, 0.18f}, s), scaled({0.5f, 0.45f, 0.4f}, s),
                                  0.4 * s));
    return tf;
}

// classify/tf_presets.h: three boxes over density x gradient around d.
TransferFunction boxes_tf(double d) {
    return boundary_boxes_tf(d);
}

TransferFunction boxes_tf() {
    return boxes_tf(kBandCenter);
}

TransferFunction band_tf_for(const Volume& volume, double width) {
    // Marschner-Lobb: 128/255, the 8-bit material-table bin nearest 0.5 (see kBandCenter).
    const double d = boundary_density(volume);
    return band_tf(volume.type() == VoxelType::UInt8 ? std::round(d * 255) / 255 : d, width);
}

TransferFunction boxes_tf_for(const Volume& volume) {
    return boxes_tf(boundary_density(volume));
}

std::vector<View> suite_views(ViewKind kind, int views, int side) {
    struct Angles {
        double azimuth, elevation;
    };
    static const std::vector<Angles> axis = {{0, 0}, {45, 0}, {90, 0}};
    static const std::vector<Angles> oblique = {{30, 25}, {120, -40}, {215, 10}};
    const std::vector<Angles>& angles = kind == ViewKind::Axis ? axis : oblique;
    std::vector<View> out;
    for (int k = 0; k < views; ++k) {
        View v;
        v.width = v.height = side;
        v.azimuth = angles[size_t(k) % angles.size()].azimuth;
        v.elevation = angles[size_t(k) % angles.size()].elevation;
        out.push_back(v);
    }
    return out;
}

Target make_target(const std::string& case_name, const std::string& tf_name,
                   const std::string& analytic, std::shared_ptr<const Volume> volume,
                   TransferFunction tf, std::vector<View> views, bool force_gradients) {
    Target t;
    t.case_name = case_name;
    t.tf_name = tf_name;
    t.analytic = analytic;
    t.volume = std::move(volume);
    SceneOptions options;
    options.need_gradients = force_gradients;
    t.scene = std::make_shared<const Scene>(prepare_scene(*t.volume, std::move(tf), options));
    t.views = std::move(views);
    return t;
}

namespace {
// The fields of a row that the target decides: case, TF, image, view, volume.
Row target_row(const Target& t) {
    Row r;
    r.case_name = t.case_name;
    r.tf = t.tf_name;
    r.width = t.views.front().width;
    r.height = t.views.front().height;
    r.view = view_text(t.views.front());
    r.dims = dims_text(t.volume->dims());
    r.voxels = t.volume->dims().count();
    r.views = int(t.views.size());
    return r;
}
}  // namespace

void add_references(Target& target, Log& log, std::vector<Row>* rows) {
    log.note("reference images for " + target.case_name + " / " + target.tf_name + " (" +
             std::to_string(target.views.size()) + " view(s), " +
             std::to_string(target.views.front().width) + "^2, step 1/64, double" +
             (target.analytic.empty() ? ", grid" : ", analytic " + target.analytic) + ") ...");
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    const std::unique_ptr<Renderer> reference = create_renderer("reference");
    RenderSettings s;
    s.analytic = target.analytic;
    target.references.clear();
    const auto start = Clock::now();
    int64_t samples = 0;
    for (const View& v : target.views) {
        RenderStats st;
        target.references.push_back(reference->render(*target.scene, v, s, &st));
        samples += st.samples;
    }
    target.reference_ms = ms_since(start);
    if (!rows) return;
    Row r = target_row(target);
    r.section = "reference";
    r.renderer = "reference";
    r.backend = "cpu";
    r.step = kReferenceMaxStep;
    r.interp = target.analytic.empty() ? "linear" : "analytic";
    r.threads = 2;
    r.runs = 1;
    r.median_ms = r.first_ms = target.reference_ms / double(target.views.size());
    r.samples = samples / int64_t(target.views.size());
    r.note = "the yardstick; one run";
    rows->push_back(r);
    log.row(r);
}

std::vector<Row> measure_rounds(const std::vector<Variant>& variants, int threads, int runs) {
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0)
        limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      size_t(threads));
    const size_t n = variants.size();
    std::vector<Row> rows(n);
    std::vector<std::vector<double>> per_run(n);
    std::vector<double> squared_error(n, 0), max_abs(n, 0);
    std::vector<char> nan(n, 0);
    for (size_t i = 0; i < n; ++i) {
        rows[i] = target_row(*variants[i].target);
        rows[i].threads = threads;
    }
    int total_runs = runs;
    for (int run = 0; run < total_runs; ++run) {
        double round_ms = 0;
        for (size_t i = 0; i < n; ++i) {
            const Variant& v = variants[i];
            Row& row = rows[i];
            double ms = 0;
            for (size_t k = 0; k < v.target->views.size(); ++k) {
                RenderStats st;
                const auto start = Clock::now();
                Image image =
                    v.renderer->render(*v.target->scene, v.target->views[k], v.settings, &st);
                ms += ms_since(start);
                if (run != 0) continue;
                row.samples += st.samples;
                row.bricks_skipped += st.bricks_skipped;
                row.rays_terminated += st.rays_terminated;
                row.texture_bytes_built += st.texture_bytes_built;
                if (v.compare) {
                    const ImageError e = compare_images(image, (*v.compare)[k]);
                    nan[i] = nan[i] || std::isnan(e.rmse);
                    squared_error[i] += e.rmse * e.rmse;
                    max_abs[i] = std::max(max_abs[i], e.max_abs);
                }
                if (k == 0 && v.first_image) *v.first_image = std::move(image);
            }
            per_run[i].push_back(ms / double(v.target->views.size()));
            round_ms += ms;
        }
        // Fast rows get more runs (up to 4 x, about kMinRowMs in all) so that the noise of
        // a busy machine averages out; the first run (cold caches) does not decide.
        if (run == 1 && round_ms / double(n) < kMinRowMs / runs)
            total_runs = std::min(4 * runs,
                                  int(std::ceil(kMinRowMs * double(n) / std::max(round_ms, 1e-3))));
    }
    for (size_t i = 0; i < n; ++i) {
        Row& row = rows[i];
        const int64_t views = row.views;
        row.runs = total_runs;
        // Work per frame (the texture bytes: built over the first run, where builds happen).
        row.samples /= views;
        row.bricks_skipped /= views;
        row.rays_terminated /= views;
        row.first_ms = per_run[i].front();
        row.median_ms = median(per_run[i]);
        if (variants[i].compare) {
            const double mse = squared_error[i] / double(views);
            row.rmse = nan[i] ? NAN : std::sqrt(mse);
            row.psnr = nan[i] ? NAN : mse > 0 ? 10 * std::log10(1 / mse) : INFINITY;
            row.max_abs = nan[i] ? NAN : max_abs[i];
        }
    }
    return rows;
}

Row measure(const Target& target, Renderer& renderer, const RenderSettings& settings, int threads,
            int runs, const std::vector<Image>* compare, Image* first_image) {
    return measure_rounds({{&target, &renderer, settings, compare, first_image}}, threads, runs)
        .front();
}

bool shows_optical_model(const std::string& renderer) {
    // The same list as `vvis bench FILE` (cmd_bench.cpp): the emission-absorption model.
    for (const char* name :
         {"raycast-1", "raycast-2", "raycast-preint", "shearwarp", "texture", "texture-preint"})
        if (renderer == name) return true;
    return false;
}

std::string renderer_backend(const std::string& renderer) {
    for (const RendererInfo& info : registered_renderers())
        if (info.name == renderer) return info.backend;
    return "";
}

}  // namespace vvis::app::suite
