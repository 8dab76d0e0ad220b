// vvis budget FILE --budget MIB: the texture plans of the GL texture renderers with their
// exact bytes, checked against this GL's limits, each plan within the budget rendered and
// measured (frame time, build time, PSNR against the CPU reference over a few views), the
// best plan within the budget picked (DESIGN section 8; gl/budget.h).
#ifdef VVIS_HAVE_GL
#include "gl/budget.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "app/commands.h"
#include "classify/suggest.h"
#include "classify/tf_xml.h"
#include "core/error.h"
#include "core/io/io_util.h"
#include "core/metrics.h"
#include "core/progress.h"
#include "cpu/registry.h"
#include "gl/context.h"

namespace vvis::app {

namespace {

struct BudgetOptions {
    std::vector<std::string> files;
    InputOptions input;
    std::string tf, size = "256x256", csv, md, backend = "egl";
    double budget_mib = -1;
    int views = 3;
};

// What one rendered configuration measured (the same for every resident-stack count).
struct Measured {
    double frame_ms = 0, build_ms = 0, psnr = 0;
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void run(const BudgetOptions& o) {
    int width = 0, height = 0;
    parse_image_size(o.size, "--size", &width, &height);
    if (!(o.budget_mib > 0 && o.budget_mib <= 1e9))  // 1e9 MiB: bytes still fit in int64
        throw InputError("command line", "--budget", "needs 0 < MiB <= 1e9");
    if (o.views < 1 || o.views > 64) throw InputError("command line", "--views", "needs 1..64");
    const Volume v = read_volume(o.files, to_read_options(o.input));
    {
        std::vector<std::string> inputs = v.files;
        inputs.insert(inputs.end(), o.files.begin(), o.files.end());
        if (!o.tf.empty()) inputs.push_back(o.tf);
        check_outputs(inputs, {{o.csv, "--csv"}, {o.md, "--md"}});
    }
    TransferFunction tf =
        o.tf.empty() ? automatic_transfer_function(v) : load_transfer_function(o.tf);
    const Scene scene = prepare_scene(v, std::move(tf));
    const bool lit = scene.classification->needs_normals();
    gl::set_default_backend(o.backend);
    const std::shared_ptr<gl::Context> context = gl::shared_context();
    context->make_current();
    const gl::ContextInfo& info = context->info();
    const Dims d = v.dims();
    const int largest = int(std::max({d.x, d.y, d.z}));
    std::vector<gl::TexturePlan> plans =
        gl::enumerate_plans(largest, lit, {"rgba8", "rgba4", "lum16+table", "3d-rgba8"});
    gl::check_plan_limits(*context, plans);
    const int64_t budget = int64_t(o.budget_mib * 1024 * 1024);

    std::printf(
        "%s: %lld x %lld x %lld; GL %s on %s (%s); MAX_TEXTURE_SIZE %d, "
        "MAX_3D_TEXTURE_SIZE %d; video memory %s\n",
        v.source.c_str(), (long long)d.x, (long long)d.y, (long long)d.z, info.version.c_str(),
        info.renderer.c_str(), info.backend.c_str(), info.max_texture_size,
        info.max_3d_texture_size,
        info.total_memory_kib > 0
            ? (human_bytes(double(info.total_memory_kib) * 1024) + " total, " +
               human_bytes(double(info.available_memory_kib) * 1024) + " free")
                  .c_str()
            : "not reported (no GL_NVX_gpu_memory_info / GL_ATI_meminfo)");

    // Views and their references.
    std::vector<View> views;
    for (int i = 0; i < o.views; ++i) {
        View view;
        view.width = width;
        view.height = height;
        view.azimuth = 30 + 360.0 * i / o.views;
        view.elevation = 20;
        views.push_back(view);
    }
    std::vector<Image> references;
    {
        Progress p("budget: reference images", int64_t(views.size()));
        RenderSettings rs;
        for (const View& view : views) {
            references.push_back(create_renderer("reference")->render(scene, view, rs, nullptr));
            p.advance();
        }
    }
    // Render every distinct configuration a plan within budget and limits needs: (renderer,
    // format, T, S, shown stacks), shown = 2 where two stacks are resident.
    using Key = std::tuple<std::string, std::string, int, int, int>;
    std::map<Key, Measured> measured;
    const auto key_of = [](const gl::TexturePlan& p) {
        return Key{p.renderer, p.format, p.texture_size, p.slices, p.stacks >= 2 ? 2 : 1};
    };
    std::vector<Key> todo;
    for (const gl::TexturePlan& p : plans)
        if (p.fits_limits && p.bytes <= budget && !p.renderer.empty() &&
            std::find(todo.begin(), todo.end(), key_of(p)) == todo.end())
            todo.push_back(key_of(p));
    {
        Progress p("budget: rendering " + std::to_string(todo.size()) + " configurations",
                   int64_t(todo.size()));
        for (const Key& k : todo) {
            RenderSettings s;
            s.textures.format = std::get<1>(k).empty() ? "rgba8" : std::get<1>(k);
            s.textures.size = std::get<2>(k);
            s.textures.slices = std::get<3>(k);
            s.textures.stacks = std::get<4>(k);
            std::unique_ptr<Renderer> r = create_renderer(std::get<0>(k));
            std::vector<double> frame, build, db;
            for (size_t i = 0; i < views.size(); ++i) {
                RenderStats st;
                const Image im = r->render(scene, views[i], s, &st);
                frame.push_back(st.render_ms);
                if (st.texture_bytes_built > 0) build.push_back(st.classify_ms);
                db.push_back(psnr(im, references[i]));
            }
            Measured m;
            m.frame_ms = median(frame);
            m.build_ms = build.empty() ? 0 : median(build);
            m.psnr = 0;
            for (double x : db) m.psnr += x / double(db.size());
            measured[k] = m;
            p.advance();
        }
    }

    // The best plan within the budget: highest PSNR; within 0.1 dB the faster frame; then
    // more resident stacks (fewer rebuilds while rotating).
    const gl::TexturePlan* best = nullptr;
    const auto better = [&](const gl::TexturePlan& a, const gl::TexturePlan& b) {
        const Measured& ma = measured[key_of(a)];
        const Measured& mb = measured[key_of(b)];
        if (std::fabs(ma.psnr - mb.psnr) > 0.1) return ma.psnr > mb.psnr;
        if (std::fabs(ma.frame_ms - mb.frame_ms) > 0.05 * mb.frame_ms)
            return ma.frame_ms < mb.frame_ms;
        return a.stacks > b.stacks;
    };
    std::string table =
        "| layout | texture | slices | stacks resident | MiB | build ms (a frame that builds) | "
        "frame ms | "
        "PSNR dB |\n|---|---|---|---|---|---|---|---|\n";
    std::string csv =
        "layout,texture_size,slices,stacks,bytes,within_budget,fits_limits,limit_note,renderer,"
        "build_ms,frame_ms,psnr_db\n";
    int over = 0, refused = 0;
    char line[512];
    for (const gl::TexturePlan& p : plans) {
        const bool within = p.bytes <= budget;
        const bool rendered = within && p.fits_limits && measured.count(key_of(p));
        const Measured m = rendered ? measured[key_of(p)] : Measured{};
        std::snprintf(line, sizeof line, "%s,%d,%d,%d,%lld,%d,%d,%s,%s,%.3f,%.3f,%.3f\n",
                      p.layout.c_str(), p.texture_size, p.slices, p.stacks, (long long)p.bytes,
                      within, p.fits_limits, p.limit_note.c_str(), p.renderer.c_str(),
                      rendered ? m.build_ms : NAN, rendered ? m.frame_ms : NAN,
                      rendered ? m.psnr : NAN);
        csv += line;
        if (!within) {
            ++over;
            continue;
        }
        if (!p.fits_limits) {
            ++refused;
            continue;
        }
        if (rendered) {
            std::snprintf(line, sizeof line, "| %s | %d | %d | %d | %.2f | %.1f | %.1f | %.2f |\n",
                          p.layout.c_str(), p.texture_size, p.slices, p.stacks,
                          double(p.bytes) / (1 << 20), m.build_ms, m.frame_ms, m.psnr);
            if (!best || better(p, *best)) best = &p;
        } else {
            std::snprintf(
                line, sizeof line, "| %s | %d | %d | %d | %.2f | - | - | (no renderer) |\n",
                p.layout.c_str(), p.texture_size, p.slices, p.stacks, double(p.bytes) / (1 << 20));
        }
        table += line;
    }
    std::printf("\n%d plans; %d over the %.1f MiB budget, %d beyond this GL's limits:\n\n%s\n",
                int(plans.size()), over, o.budget_mib, refused, table.c_str());
    if (best) {
        const Measured& m = measured[key_of(*best)];
        std::printf(
            "best within %.1f MiB: %s, texture %d, %d slices, %d stack(s) resident (%.2f MiB): "
            "%.2f dB, %.1f ms per frame -> vvis render --renderer %s --texture-size %d "
            "--slices %d --stacks %d%s\n",
            o.budget_mib, best->layout.c_str(), best->texture_size, best->slices, best->stacks,
            double(best->bytes) / (1 << 20), m.psnr, m.frame_ms, best->renderer.c_str(),
            best->texture_size, best->slices, best->stacks >= 2 ? 2 : 1,
            best->format.empty() ? "" : (" --texture-format " + best->format).c_str());
    } else {
        std::printf("no plan fits within %.1f MiB\n", o.budget_mib);
    }
    const auto save = [](const std::string& path, const std::string& text) {
        io::write_file_atomic(
            path, [&](std::FILE* f) { io::write_bytes(f, text.data(), text.size(), path); });
    };
    if (!o.csv.empty()) save(o.csv, csv);
    if (!o.md.empty()) save(o.md, table);
}

}  // namespace

void add_budget_command(CLI::App& app) {
    auto o = std::make_shared<BudgetOptions>();
    auto* cmd = app.add_subcommand(
        "budget",
        "texture-memory plans of the GL texture renderers: bytes, GL limits, measured frame "
        "time and PSNR against the CPU reference, the best plan within --budget");
    cmd->add_option("FILE", o->files, "volume file")->required();
    cmd->add_option("--budget", o->budget_mib, "texture memory budget in MiB")->required();
    cmd->add_option("--tf", o->tf, "transfer function XML (default: automatic)");
    cmd->add_option("--size", o->size, "image size WxH for the measurements (default 256x256)");
    cmd->add_option("--views", o->views, "views measured, around the volume (default 3)");
    cmd->add_option("--backend", o->backend, "GL back end (default egl)");
    cmd->add_option("--csv", o->csv, "write every plan as CSV");
    cmd->add_option("--md", o->md, "write the table of plans within budget as markdown");
    add_input_options(*cmd, o->input);
    cmd->callback([o]() { run(*o); });
}

}  // namespace vvis::app
#endif
