// Sections "matrix" (every renderer x setting on every case, against the ground truth) and
// "narrow-tf" (ML 128^3 with a band that narrows while its opacity grows as 1 / width).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "app/bench_suite.h"
#include "classify/suggest.h"
#include "core/error.h"
#include "cpu/registry.h"
#include "cpu/shearwarp.h"

namespace vvis::app::suite {

namespace {

// One renderer setting to measure.
struct Job {
    RenderSettings settings;
    int threads = 2;
    double step = NAN;
    std::string skipping = "n/a", setting;
    ShearWarpOptions shearwarp;
};

// What a case offers the job list: the full list (headline), or fewer steps.
enum class Depth { Headline, Case, Narrow };

int next_power_of_two(int64_t n) {
    int p = 1;
    while (p < n) p *= 2;
    return p;
}

Job ray_job(double step, Interpolation interp, bool skipping, int threads) {
    Job j;
    j.settings.step = step;
    j.settings.interpolation = interp;
    // Cubic reconstruction never skips (raycast.h): one row, skipping n/a.
    j.settings.empty_space_skipping = skipping;
    j.skipping = interp == Interpolation::Cubic ? "n/a" : skipping ? "on" : "off";
    j.step = step;
    j.threads = threads;
    return j;
}

// The settings of one renderer on one case. dims only sizes the texture plans (the count
// never depends on it, so rows can be counted before the volumes exist).
std::vector<Job> jobs_for(const Plan& plan, const std::string& renderer, Depth depth,
                          const Dims& dims, double isovalue) {
    std::vector<Job> jobs;
    const bool headline = depth == Depth::Headline;
    if (!shows_optical_model(renderer)) {
        // mip, minip, xray, first-hit, iso: time and work only, on the headline case.
        if (!headline) return jobs;
        for (double step : {1.0, 0.5}) {
            if (step == 0.5 && !plan.full) continue;
            Job j = ray_job(step, Interpolation::Linear, true, 2);
            j.settings.isovalue = j.settings.hit_threshold = isovalue;
            jobs.push_back(j);
        }
        return jobs;
    }
    if (renderer_backend(renderer) == "gl") {
        // Texture plans (vvis manual 5.1): size x slices per stack, stacks shown.
        const int p = next_power_of_two(std::max({dims.x, dims.y, dims.z, int64_t(2)}));
        const int options[][3] = {{p, p, 1}, {p / 2, p / 2, 1}, {p, 2 * p, 1}, {p, p, 2}};
        const int count = depth == Depth::Headline ? plan.gl_plans : std::min(plan.gl_plans, 2);
        for (int k = 0; k < std::min(count, 4); ++k) {
            Job j;
            j.threads = 0;  // the GL driver's threads
            j.settings.textures.size = options[k][0];
            j.settings.textures.slices = options[k][1];
            j.settings.textures.stacks = options[k][2];
            j.setting = "textures " + std::to_string(options[k][0]) + " slices " +
                        std::to_string(options[k][1]) + " stacks " + std::to_string(options[k][2]);
            jobs.push_back(j);
        }
        return jobs;
    }
    if (renderer == "shearwarp") {
        // Slices are one voxel apart: no step; the RLE is always on (skipping n/a).
        for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest})
            for (int scale : {1, 2}) {
                if (scale == 2 && !(plan.full && depth != Depth::Narrow)) continue;
                if (interp == Interpolation::Nearest && depth == Depth::Narrow) continue;
                for (int threads : plan.threads) {
                    if (threads != 2 && !headline) continue;
                    Job j;
                    j.settings.interpolation = interp;
                    j.threads = threads;
                    j.shearwarp.intermediate_scale = scale;
                    j.setting = "scale " + std::to_string(scale);
                    jobs.push_back(j);
                }
            }
        return jobs;
    }
    // The compositing ray casters: linear at every step (2 threads, skipping on); on the
    // headline case also skipping off and 1 thread at steps >= detail_min_step, nearest
    // and cubic at their steps; elsewhere skipping off at step 1 in --full.
    const auto has = [](const std::vector<double>& v, double x) {
        return std::find(v.begin(), v.end(), x) != v.end();
    };
    const bool half = std::find(plan.threads.begin(), plan.threads.end(), 1) != plan.threads.end();
    const std::vector<double>& steps = depth == Depth::Narrow ? plan.narrow_steps
                                       : headline             ? plan.steps
                                                              : plan.case_steps;
    for (double step : steps) {
        const bool detail = headline && step >= plan.detail_min_step;
        jobs.push_back(ray_job(step, Interpolation::Linear, true, 2));
        if (depth == Depth::Narrow) continue;
        if (detail || (plan.full && step == 1.0))
            jobs.push_back(ray_job(step, Interpolation::Linear, false, 2));
        if (detail && half) jobs.push_back(ray_job(step, Interpolation::Linear, true, 1));
        if (!headline) continue;
        if (has(plan.nearest_steps, step)) {
            jobs.push_back(ray_job(step, Interpolation::Nearest, true, 2));
            if (plan.full && step == 1.0)
                jobs.push_back(ray_job(step, Interpolation::Nearest, false, 2));
        }
        if (has(plan.cubic_steps, step)) {
            jobs.push_back(ray_job(step, Interpolation::Cubic, true, 2));
            if (plan.full && half && step == 1.0)
                jobs.push_back(ray_job(step, Interpolation::Cubic, true, 1));
        }
    }
    return jobs;
}

// A matrix case, before its volume exists.
struct CaseSpec {
    std::string name, tf, analytic;
    std::function<std::shared_ptr<const Volume>()> volume;
    std::function<TransferFunction(const Volume&)> transfer_function;
    int size = 256, views = 1;
    Depth depth = Depth::Case;
    ViewKind view = ViewKind::Axis;
};

std::vector<CaseSpec> matrix_cases(const Plan& plan) {
    std::vector<CaseSpec> cases;
    const auto ml = [](int n) { return [n] { return marschner_lobb_volume(n); }; };
    const auto sphere = [](int n) { return [n] { return test_sphere_volume(n); }; };
    const auto file = [](const std::string& p) { return [p] { return read_case_volume(p); }; };
    const auto ramp = [](const Volume&) { return ramp_tf(); };
    const auto band = [](const Volume& v) { return band_tf_for(v, 0.02); };
    const auto boxes = [](const Volume& v) { return boxes_tf_for(v); };
    // Marschner-Lobb and the sphere: around density 1/2 (kBandCenter).
    const auto band_half = [](const Volume&) { return band_tf(kBandCenter, 0.02); };
    const auto boxes_half = [](const Volume&) { return boxes_tf(); };
    const auto automatic = [](const Volume& v) { return automatic_transfer_function(v); };
    const Depth d = Depth::Case;
    const ViewKind axis = ViewKind::Axis, oblique = ViewKind::Oblique;
    const int size = plan.other_size;
    cases.push_back({"ml-128", "ramp", "ml", ml(128), ramp, plan.headline_size, plan.views,
                     Depth::Headline, axis});
    // The band and the box set on ML 128^3 (on every case in --full).
    cases.push_back({"ml-128", "band", "ml", ml(128), band_half, size, 1, d, axis});
    cases.push_back({"ml-128", "boxes", "ml", ml(128), boxes_half, size, 1, d, axis});
    if (plan.full)
        cases.push_back({"ml-128-oblique", "ramp", "ml", ml(128), ramp, size, 1, d, oblique});
    for (int n : plan.ml_sides)
        if (n != 128)
            cases.push_back(
                {"ml-" + std::to_string(n), "ramp", "ml", ml(n), ramp, size, 1, d, axis});
    for (int n : plan.sphere_sides) {
        const std::string name = "sphere-" + std::to_string(n);
        cases.push_back({name, "ramp", "sphere", sphere(n), ramp, size, 1, d, axis});
        if (plan.extra_tfs_everywhere)
            cases.push_back({name, "band", "sphere", sphere(n), band_half, size, 1, d, axis});
    }
    std::vector<std::pair<std::string, std::string>> files = {{"sample", plan.sample}};
    for (const std::string& f : plan.shared_files)
        files.push_back({f.substr(0, f.find_first_of("._")), plan.shared_data + "/" + f});
    for (const auto& [name, path] : files) {
        cases.push_back({name, "auto", "", file(path), automatic, size, 1, d, oblique});
        if (plan.extra_tfs_everywhere) {
            cases.push_back({name, "band", "", file(path), band, size, 1, d, oblique});
            cases.push_back({name, "boxes", "", file(path), boxes, size, 1, d, oblique});
        }
    }
    return cases;
}

// Runs every job of every renderer on one target; a renderer that cannot run here (a GL
// renderer without a working context) gets one row saying why.
void run_jobs(const Plan& plan, const std::string& section, Target& target, Depth depth,
              double isovalue, Log& log, std::vector<Row>& rows) {
    for (const std::string& name : plan.renderers) {
        const std::vector<Job> jobs = jobs_for(plan, name, depth, target.volume->dims(), isovalue);
        if (jobs.empty()) continue;
        std::unique_ptr<Renderer> renderer;
        for (const Job& job : jobs) {
            Row row;
            try {
                if (!renderer) renderer = create_renderer(name);
                if (auto* sw = dynamic_cast<ShearWarpRenderer*>(renderer.get()))
                    sw->set_options(job.shearwarp);
                const bool optical = shows_optical_model(name);
                row = measure(target, *renderer, job.settings, job.threads, plan.runs,
                              optical ? &target.references : nullptr);
                if (!optical) row.note = "other quantity than the optical model: no error";
            } catch (const InputError&) {
                throw;
            } catch (const std::runtime_error& e) {
                row = Row{};
                row.case_name = target.case_name;
                row.tf = target.tf_name;
                row.note = std::string("not run: ") + e.what();
                renderer.reset();
            }
            row.section = section;
            row.renderer = name;
            row.backend = renderer_backend(name);
            row.step = job.step;
            row.interp =
                row.backend == "gl" ? "linear" : interpolation_name(job.settings.interpolation);
            row.skipping = job.skipping;
            row.setting = job.setting;
            rows.push_back(row);
            log.row(row);
            if (!renderer) break;  // not available: one row is enough
        }
    }
}

size_t count_matrix_rows(const Plan& plan) {
    size_t n = 0;
    for (const CaseSpec& c : matrix_cases(plan)) {
        n += 1;  // its reference
        for (const std::string& r : plan.renderers)
            n += jobs_for(plan, r, c.depth, Dims{}, 0.5).size();
    }
    return n;
}

size_t count_narrow_rows(const Plan& plan) {
    size_t n = 0;
    for (const std::string& r : plan.renderers)
        n += jobs_for(plan, r, Depth::Narrow, Dims{}, 0.5).size();
    return (n + 1) * plan.band_widths.size();
}

}  // namespace

void run_matrix(const Plan& plan, Log& log, std::vector<Row>& rows) {
    log.section("matrix", count_matrix_rows(plan));
    for (const CaseSpec& c : matrix_cases(plan)) {
        std::shared_ptr<const Volume> volume = c.volume();
        TransferFunction tf = c.transfer_function(*volume);
        const bool headline = c.depth == Depth::Headline;
        // The headline case also runs iso and first-hit, which need gradients.
        Target t = make_target(c.name, c.tf, c.analytic, volume, std::move(tf),
                               suite_views(c.view, c.views, c.size), headline);
        add_references(t, log, &rows);
        const double isovalue = c.analytic == "ml" || c.analytic == "sphere" ? 0.5 : NAN;
        run_jobs(plan, "matrix", t, c.depth,
                 std::isnan(isovalue) ? boundary_density(*volume) : isovalue, log, rows);
    }
}

void run_narrow_tf(const Plan& plan, Log& log, std::vector<Row>& rows) {
    log.section("narrow-tf", count_narrow_rows(plan));
    const std::shared_ptr<const Volume> ml = marschner_lobb_volume(128);
    for (double width : plan.band_widths) {
        char name[32];
        std::snprintf(name, sizeof name, "band-%.3f", width);
        Target t = make_target("ml-128", name, "ml", ml, band_tf(kBandCenter, width),
                               suite_views(ViewKind::Axis, 1, plan.narrow_size));
        add_references(t, log, &rows);
        run_jobs(plan, "narrow-tf", t, Depth::Narrow, 0.5, log, rows);
    }
}

}  // namespace vvis::app::suite
