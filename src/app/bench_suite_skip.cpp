// Sections "skip" (what each skipping mechanism saves, on a dense and a sparse case) and
// "scale-image" / "scale-volume" (time against image pixels and volume size).
//
// Skip rows carry mechanism and state. Per ray caster: "all on" (the baseline, mechanism
// "all"), early termination off (threshold 1), empty-space skipping off, and both off;
// their error is against the both-off image, so it shows what a mechanism costs in
// accuracy. Shear-warp: its RLE cannot be switched off (a "not offered" row); early
// termination off and VolPack's min-opacity (0.01, 0.05; against min-opacity 0).
// Texture renderers: stacks are built lazily, for the axis in view; the eager cost is
// measured as the three first frames along x, y and z with fresh renderers. Gradients:
// an unlit TF needs none, and prepare_scene computes them only when forced. The on and off
// states of a renderer are measured in rounds (measure_rounds), so that a busy machine's
// changing load hits both alike.
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <variant>

#include "app/bench_suite.h"
#include "classify/suggest.h"
#include "core/error.h"
#include "core/metrics.h"
#include "cpu/registry.h"
#include "cpu/shearwarp.h"

namespace vvis::app::suite {

namespace {

using Clock = std::chrono::steady_clock;

const char* const kRayCasters[] = {"raycast-1", "raycast-2", "raycast-preint"};

bool planned(const Plan& plan, const std::string& renderer) {
    return std::find(plan.renderers.begin(), plan.renderers.end(), renderer) !=
           plan.renderers.end();
}

std::vector<std::string> gl_renderers(const Plan& plan) {
    std::vector<std::string> out;
    for (const std::string& r : plan.renderers)
        if (renderer_backend(r) == "gl" && shows_optical_model(r)) out.push_back(r);
    return out;
}

// The same TF without lighting: curves keep their colour as emission only, boxes lose
// diffuse and specular, so no item needs normals (triangles keep their gradient axis).
TransferFunction unlit(TransferFunction tf) {
    for (TfItem& item : tf.items) {
        if (auto* curve = std::get_if<CurveItem>(&item.shape)) curve->shading = {1, 0, 0, 1};
        if (auto* box = std::get_if<BoxItem>(&item.shape)) {
            box->emissive = {box->emissive.r + box->diffuse.r, box->emissive.g + box->diffuse.g,
                             box->emissive.b + box->diffuse.b};
            box->diffuse = box->specular = Rgb{};
        }
    }
    return tf;
}

struct SkipCase {
    std::string name, tf;
    std::shared_ptr<const Volume> volume;
    TransferFunction transfer_function;
    ViewKind view;
};

void label(Row& row, const std::string& renderer, const std::string& mechanism,
           const std::string& state, const std::string& setting = "") {
    row.section = "skip";
    row.renderer = renderer;
    row.backend = renderer_backend(renderer);
    row.mechanism = mechanism;
    row.state = state;
    row.setting = setting;
}

Row not_offered(const Target& t, const std::string& renderer, const std::string& mechanism,
                const std::string& why) {
    Row row;
    row.case_name = t.case_name;
    row.tf = t.tf_name;
    label(row, renderer, mechanism, "not offered");
    row.note = why;
    return row;
}

size_t ray_caster_rows(const Plan& plan) {
    size_t n = 0;
    for (const char* r : kRayCasters) n += planned(plan, r) ? 4 : 0;
    return n;
}

size_t rows_per_case(const Plan& plan) {
    return ray_caster_rows(plan) + (planned(plan, "shearwarp") ? 5 : 0) +
           3 * gl_renderers(plan).size() + 2 + (planned(plan, "raycast-1") ? 2 : 0);
}

void skip_ray_casters(const Plan& plan, const Target& t, Log& log, std::vector<Row>& rows) {
    struct Kind {
        const char* mechanism;
        const char* state;
        bool termination, skipping;
    };
    // Both off first: its image is what the others are compared with.
    const Kind kinds[] = {{"both", "off", false, false},
                          {"all", "on", true, true},
                          {"early termination", "off", false, true},
                          {"empty-space skipping", "off", true, false}};
    for (const char* name : kRayCasters) {
        if (!planned(plan, name)) continue;
        const std::unique_ptr<Renderer> r = create_renderer(name);
        std::vector<Image> exact(1);
        std::vector<Variant> variants;
        for (const Kind& k : kinds) {
            Variant v{&t, r.get(), RenderSettings{}, &exact, nullptr};
            v.settings.termination_threshold = k.termination ? 0.99 : 1.0;
            v.settings.empty_space_skipping = k.skipping;
            if (variants.empty()) v.compare = nullptr, v.first_image = &exact[0];
            variants.push_back(v);
        }
        std::vector<Row> measured = measure_rounds(variants, 2, plan.runs);
        for (size_t i = 0; i < measured.size(); ++i) {
            Row& row = measured[i];
            label(row, name, kinds[i].mechanism, kinds[i].state);
            row.step = 1;
            row.interp = "linear";
            row.skipping = kinds[i].skipping ? "on" : "off";
            row.note = i == 0 ? "no mechanism: the image the others are compared with"
                              : "error against the both-off image";
            rows.push_back(row);
            log.row(row);
        }
    }
}

// One shear-warp renderer per min-opacity (each keeps its own encodings), measured in
// rounds.
void skip_shearwarp(const Plan& plan, const Target& t, Log& log, std::vector<Row>& rows) {
    if (!planned(plan, "shearwarp")) return;
    rows.push_back(not_offered(t, "shearwarp", "run-length encoding",
                               "always composites from the RLE; compare min-opacity rows"));
    log.row(rows.back());
    struct Kind {
        const char* mechanism;
        const char* state;
        double termination, min_opacity;
    };
    const Kind kinds[] = {{"early termination", "off", 1.0, 0},
                          {"all", "on", 0.99, 0},
                          {"min-opacity 0.01", "on", 0.99, 0.01},
                          {"min-opacity 0.05", "on", 0.99, 0.05}};
    std::vector<std::unique_ptr<Renderer>> renderers;
    std::vector<Image> exact(1);
    std::vector<Variant> variants;
    for (const Kind& k : kinds) {
        renderers.push_back(create_renderer("shearwarp"));
        auto* sw = dynamic_cast<ShearWarpRenderer*>(renderers.back().get());
        if (!sw) return;
        ShearWarpOptions o;
        o.min_opacity = k.min_opacity;
        sw->set_options(o);
        Variant v{&t, sw, RenderSettings{}, &exact, nullptr};
        v.settings.termination_threshold = k.termination;
        if (variants.empty()) v.compare = nullptr, v.first_image = &exact[0];
        variants.push_back(v);
    }
    std::vector<Row> measured = measure_rounds(variants, 2, plan.runs);
    for (size_t i = 0; i < measured.size(); ++i) {
        Row& row = measured[i];
        char setting[64];
        std::snprintf(setting, sizeof setting, "min-opacity %g", kinds[i].min_opacity);
        label(row, "shearwarp", kinds[i].mechanism, kinds[i].state, setting);
        row.interp = "linear";
        row.skipping = "n/a";
        row.note = i == 0 ? "the image the others are compared with"
                          : "error against early termination off, min-opacity 0";
        rows.push_back(row);
        log.row(row);
    }
}

// Lazy stacks: one first frame builds the stack in view; the eager equivalent builds all
// three (first frames along x, y and z). Fresh renderers each run, so every frame builds.
void skip_texture_stacks(const Plan& plan, const Target& t, Log& log, std::vector<Row>& rows) {
    for (const std::string& name : gl_renderers(plan)) {
        std::vector<View> axes(3, t.views.front());
        axes[0].azimuth = 90, axes[0].elevation = 0;  // looks along -X
        axes[1].azimuth = 0, axes[1].elevation = 90;  // along -Y
        axes[2].azimuth = 0, axes[2].elevation = 0;   // along -Z
        Row lazy, eager;
        try {
            std::vector<double> lazy_ms, eager_ms;
            for (int run = 0; run < plan.runs; ++run) {
                double sum = 0;
                for (int a = 0; a < 3; ++a) {
                    const std::unique_ptr<Renderer> r = create_renderer(name);
                    RenderStats st;
                    const auto start = Clock::now();
                    r->render(*t.scene, axes[size_t(a)], RenderSettings{}, &st);
                    const double ms =
                        std::chrono::duration<double, std::milli>(Clock::now() - start).count();
                    sum += ms;
                    if (a == 0) lazy_ms.push_back(ms);
                    if (run == 0) {
                        if (a == 0) lazy.texture_bytes_built = st.texture_bytes_built;
                        eager.texture_bytes_built += st.texture_bytes_built;
                        eager.samples += st.slices_drawn;
                        if (a == 0) lazy.samples = st.slices_drawn;
                    }
                }
                eager_ms.push_back(sum);
            }
            lazy.median_ms = median(lazy_ms);
            lazy.first_ms = lazy_ms.front();
            eager.median_ms = median(eager_ms);
            eager.first_ms = eager_ms.front();
        } catch (const InputError&) {
            throw;
        } catch (const std::runtime_error& e) {
            Row row =
                not_offered(t, name, "lazy texture stacks", std::string("not run: ") + e.what());
            rows.push_back(row);
            log.row(row);
            continue;
        }
        for (Row* row : {&lazy, &eager}) {
            const bool is_lazy = row == &lazy;
            row->case_name = t.case_name;
            row->tf = t.tf_name;
            label(*row, name, "lazy texture stacks", is_lazy ? "on" : "off");
            row->interp = "linear";
            row->width = t.views.front().width;
            row->height = t.views.front().height;
            row->view = is_lazy ? "along x" : "along x, y, z";
            row->dims = std::to_string(t.volume->dims().x) + "x" +
                        std::to_string(t.volume->dims().y) + "x" +
                        std::to_string(t.volume->dims().z);
            row->voxels = t.volume->dims().count();
            row->views = is_lazy ? 1 : 3;
            row->runs = plan.runs;
            row->note = is_lazy ? "first frame of a fresh renderer: the stack in view"
                                : "three first frames along x, y, z: every stack built; "
                                  "samples = slices drawn";
            rows.push_back(*row);
            log.row(*row);
        }
        rows.push_back(not_offered(t, name, "early termination / empty-space skipping",
                                   "back-to-front blending of every slice"));
        log.row(rows.back());
    }
}

// Gradients only when used: an unlit TF needs none; forcing them costs the preparation
// (samples = voxels whose gradient was computed) and, in rendering, nothing it uses.
void skip_gradients(const Plan& plan, const SkipCase& c, Log& log, std::vector<Row>& rows) {
    const TransferFunction tf = unlit(c.transfer_function);
    std::vector<double> ms[2];  // without, with forced gradients; in rounds
    bool computed[2] = {false, false};
    for (int run = 0; run < plan.runs; ++run)
        for (int forced = 0; forced < 2; ++forced) {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
            SceneOptions o;
            o.need_gradients = forced == 1;
            const auto start = Clock::now();
            const Scene scene = prepare_scene(*c.volume, tf, o);
            ms[forced].push_back(
                std::chrono::duration<double, std::milli>(Clock::now() - start).count());
            computed[forced] = scene.gradients != nullptr;
        }
    for (int forced = 0; forced < 2; ++forced) {
        Row row;
        row.case_name = c.name;
        row.tf = c.tf + " unlit";
        label(row, "prepare_scene", "gradients only when used", forced ? "off" : "on");
        row.threads = 2;
        row.dims = std::to_string(c.volume->dims().x) + "x" + std::to_string(c.volume->dims().y) +
                   "x" + std::to_string(c.volume->dims().z);
        row.voxels = c.volume->dims().count();
        row.runs = plan.runs;
        row.median_ms = median(ms[forced]);
        row.first_ms = ms[forced].front();
        row.samples = computed[forced] ? c.volume->dims().count() : 0;
        row.note = "scene preparation; samples = gradient voxels computed";
        rows.push_back(row);
        log.row(row);
    }
    if (!planned(plan, "raycast-1")) return;
    const std::unique_ptr<Renderer> r = create_renderer("raycast-1");
    std::vector<Target> targets;
    for (bool forced : {false, true})
        targets.push_back(make_target(c.name, c.tf + " unlit", "", c.volume, tf,
                                      suite_views(c.view, 1, plan.skip_size), forced));
    std::vector<Row> measured = measure_rounds(
        {{&targets[0], r.get(), RenderSettings{}}, {&targets[1], r.get(), RenderSettings{}}}, 2,
        plan.runs);
    for (size_t i = 0; i < measured.size(); ++i) {
        Row& row = measured[i];
        label(row, "raycast-1", "gradients only when used", i == 1 ? "off" : "on");
        row.step = 1;
        row.interp = "linear";
        row.skipping = "on";
        row.note = i == 1 ? "rendering with a gradient field the TF does not use"
                          : "rendering without gradients";
        rows.push_back(row);
        log.row(row);
    }
}

}  // namespace

void run_skip(const Plan& plan, Log& log, std::vector<Row>& rows) {
    std::vector<SkipCase> cases;
    const std::shared_ptr<const Volume> ml = marschner_lobb_volume(128);
    cases.push_back({"ml-128", "ramp", ml, ramp_tf(), ViewKind::Axis});
    const std::shared_ptr<const Volume> h2o =
        read_case_volume(plan.shared_data + "/h2o_density_response.nrrd");
    cases.push_back({"h2o", "auto", h2o, automatic_transfer_function(*h2o), ViewKind::Oblique});
    log.section("skip", cases.size() * rows_per_case(plan));
    for (const SkipCase& c : cases) {
        const Target t = make_target(c.name, c.tf, "", c.volume, c.transfer_function,
                                     suite_views(c.view, 1, plan.skip_size));
        skip_ray_casters(plan, t, log, rows);
        skip_shearwarp(plan, t, log, rows);
        skip_texture_stacks(plan, t, log, rows);
        skip_gradients(plan, c, log, rows);
    }
}

void run_scaling(const Plan& plan, Log& log, std::vector<Row>& rows) {
    std::vector<std::string> renderers;
    for (const std::string& r : plan.renderers)
        if (renderer_backend(r) == "cpu" && shows_optical_model(r)) renderers.push_back(r);
    const auto run = [&](const std::string& section, const Target& t) {
        for (const std::string& name : renderers) {
            const std::unique_ptr<Renderer> r = create_renderer(name);
            Row row = measure(t, *r, RenderSettings{}, 2, plan.runs, nullptr);
            row.section = section;
            row.renderer = name;
            row.backend = "cpu";
            row.step = name == "shearwarp" ? NAN : 1.0;
            row.interp = "linear";
            row.skipping = name == "shearwarp" ? "n/a" : "on";
            rows.push_back(row);
            log.row(row);
        }
    };
    log.section("scale-image", plan.image_sides.size() * renderers.size());
    {
        const Target base =
            make_target("ml-128", "ramp", "ml", marschner_lobb_volume(128), ramp_tf(),
                        suite_views(ViewKind::Axis, 1, plan.image_sides.front()));
        for (int side : plan.image_sides) {
            Target t = base;
            t.views = suite_views(ViewKind::Axis, 1, side);
            run("scale-image", t);
        }
    }
    log.section("scale-volume", plan.volume_sides.size() * renderers.size());
    for (int n : plan.volume_sides) {
        log.note("Marschner-Lobb " + std::to_string(n) + "^3 ...");
        const Target t =
            make_target("ml-" + std::to_string(n), "ramp", "ml", marschner_lobb_volume(n),
                        ramp_tf(), suite_views(ViewKind::Axis, 1, plan.scale_volume_size));
        run("scale-volume", t);
    }
}

}  // namespace vvis::app::suite
