// vvis render FILE -o OUT.png|.tif: one renderer from the registry, one view or a
// turntable, optional RenderStats as JSON (DESIGN.md section 8).
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "app/commands.h"
#include "classify/suggest.h"
#include "classify/tf_xml.h"
#include "core/error.h"
#include "core/io/io_util.h"
#include "core/metrics.h"
#include "cpu/registry.h"
#ifdef VVIS_HAVE_GL
#include "gl/context.h"
#include "gl/texture.h"
#endif

namespace vvis::app {

namespace {

struct RenderOptions {
    std::vector<std::string> files;
    InputOptions input;
    std::string out, tf, renderer = "raycast-2", size = "512x512", interp = "linear";
    std::string stats, backend, analytic, gradient = "central", preint_color = "attenuated";
    std::string texture_format = "rgba8";
    int texture_size = 0, slices = 0, stacks = 1, device = -1;
    double reclassify = 0.02;
    bool gradient_aware = false;
    double min_opacity = 0;
    int intermediate_scale = 1;
    double step = 1, azimuth = 0, elevation = 0, zoom = 1, brightness = 128, fov = 30;
    double termination = 0.99;
    double isovalue = NAN, threshold = NAN;  // data units; NaN = automatic
    int turntable = 0, threads = 0, bits = 8;
    bool perspective = false, no_skipping = false, preview = false, opaque = false;
};

std::string frame_path(const std::string& out, int index) {
    const size_t dot = out.find_last_of('.');
    char num[16];
    std::snprintf(num, sizeof num, "-%03d", index);
    return out.substr(0, dot) + num + out.substr(dot);
}

// Data units -> normalised density (DESIGN section 3).
// A value in data units as a density; outside the densities 0..1 the isovalue or threshold
// is never crossed and the image would be empty: an InputError naming the option.
double to_density(const Volume& v, double data, const char* field) {
    const double stored = (data - v.rescale_intercept()) / v.rescale_slope();
    const double d = stored * v.density_scale() + v.density_offset();
    if (!(d >= -1e-9 && d <= 1 + 1e-9)) {
        char text[200];
        std::snprintf(text, sizeof text,
                      "%g lies outside the values this volume can hold, %g .. %g (data units): "
                      "nothing would be drawn",
                      data,
                      (0 - v.density_offset()) / v.density_scale() * v.rescale_slope() +
                          v.rescale_intercept(),
                      (1 - v.density_offset()) / v.density_scale() * v.rescale_slope() +
                          v.rescale_intercept());
        throw InputError("command line", field, text);
    }
    return std::clamp(d, 0.0, 1.0);
}

// Preview (vvis manual 3.3, 5.2): nearest reconstruction at a quarter of the pixels,
// enlarged back to the requested size by pixel replication.
Image upscale(const Image& small, int width, int height) {
    Image big(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float* s = small.pixel(x * small.width / width, y * small.height / height);
            big.set(x, y, s[0], s[1], s[2], s[3]);
        }
    return big;
}

// A JSON string's body: quotes, backslashes and control characters escaped.
std::string json_escape(const std::string& text) {
    std::string out;
    for (const char ch : text) {
        if (ch == '"' || ch == '\\') {
            out += '\\', out += ch;
        } else if (static_cast<unsigned char>(ch) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(static_cast<unsigned char>(ch)));
            out += buf;
        } else {
            out += ch;
        }
    }
    return out;
}

void write_stats(const std::string& path, const RenderOptions& o, double setup_ms,
                 const std::string& gl, const std::vector<std::pair<double, RenderStats>>& frames) {
    std::string j = "{\n  \"renderer\": \"" + o.renderer + "\",\n";
    if (!gl.empty()) j += "  \"gl\": \"" + json_escape(gl) + "\",\n";
    // Each line is formatted whole into buf (a cut line would be invalid JSON).
    char buf[2048];
    const auto add = [&](int length) {
        VVIS_CHECK(length >= 0 && size_t(length) < sizeof buf);
        j += buf;
    };
    int width = 0, height = 0;
    parse_image_size(o.size, "--size", &width, &height);  // validated before rendering
    add(std::snprintf(
        buf, sizeof buf,
        "  \"setup_ms\": %.3f,\n  \"width\": %d,\n  \"height\": %d,\n  \"frames\": [\n", setup_ms,
        width, height));
    for (size_t i = 0; i < frames.size(); ++i) {
        const RenderStats& s = frames[i].second;
        add(std::snprintf(
            buf, sizeof buf,
            "    {\"azimuth\": %.6g, \"ms\": %.3f, \"setup_ms\": %.3f, \"classify_ms\": %.3f, "
            "\"rays_ms\": %.3f, \"readback_ms\": %.3f, \"rays\": %lld, \"samples\": %lld, "
            "\"bricks_skipped\": %lld, \"rays_terminated\": %lld, \"threads\": %d, "
            "\"texture_bytes\": %lld, \"texture_bytes_built\": %lld}%s\n",
            frames[i].first, s.total_ms, s.setup_ms, s.classify_ms, s.render_ms, s.readback_ms,
            (long long)s.rays, (long long)s.samples, (long long)s.bricks_skipped,
            (long long)s.rays_terminated, s.threads, (long long)s.texture_bytes,
            (long long)s.texture_bytes_built, i + 1 < frames.size() ? "," : ""));
    }
    j += "  ]\n}\n";
    io::write_file_atomic(path,
                          [&](std::FILE* f) { io::write_bytes(f, j.data(), j.size(), path); });
}

}  // namespace

// The renderer a --renderer / --backend pair names: CPU renderers render on the CPU, or
// through GL (uploaded and drawn) with a GL backend; GL renderers draw with the backend
// (EGL when none is given).
std::unique_ptr<Renderer> create_renderer_for_backend(const std::string& name,
                                                      const std::string& backend, int device) {
    const RendererInfo* info = nullptr;
    for (const RendererInfo& r : registered_renderers())
        if (r.name == name) info = &r;
    if (!info) return create_renderer(name);  // the error that lists the known names
    const bool gl_renderer = info->backend == "gl";
    if (backend.empty() || backend == "cpu") {
        if (!gl_renderer) return create_renderer(name);
        if (backend == "cpu")
            throw InputError("command line", "--backend",
                             "renderer '" + name + "' draws with GL: use --backend egl or osmesa");
    }
#ifdef VVIS_HAVE_GL
    bool known = false;
    for (const std::string& b : gl::headless_backends()) known = known || b == backend;
    if (!backend.empty() && !known) {
        std::string list = "cpu";
        for (const std::string& b : gl::headless_backends()) list += ", " + b;
        throw InputError("command line", "--backend",
                         "unknown back end '" + backend + "' (known: " + list + ")");
    }
    gl::set_default_backend(backend.empty() ? "egl" : backend, device);
    if (gl_renderer) return create_renderer(name);  // draws with the shared context
    return gl::make_uploading_renderer(create_renderer(name), gl::shared_context());
#else
    (void)device;
    throw InputError("command line", "--backend",
                     "this build of vvis has no GL (glad, EGL or GLFW were missing at build time)");
#endif
}

namespace {

void run(const RenderOptions& o) {
    int width = 0, height = 0;
    parse_image_size(o.size, "--size", &width, &height);
    if (!io::iends_with(o.out, ".png") && !io::iends_with(o.out, ".tif") &&
        !io::iends_with(o.out, ".tiff"))
        throw InputError(o.out, "--output", "needs a .png, .tif or .tiff file name");
    if (o.bits != 8 && !(o.bits == 16 && !io::iends_with(o.out, ".png")))
        throw InputError(o.out, "--bits", "PNG is written with 8 bits; TIFF with 8 or 16");
    RenderSettings s;
    s.step = o.step;
    if (!parse_interpolation(o.interp, &s.interpolation))
        throw InputError("command line", "--interp",
                         "must be nearest, linear or cubic, got '" + o.interp + "'");
    s.termination_threshold = o.termination;
    s.empty_space_skipping = !o.no_skipping;
    s.brightness = o.brightness;
    s.analytic = o.analytic;
    if (o.preint_color != "attenuated" && o.preint_color != "mean")
        throw InputError("command line", "--preint-color",
                         "must be attenuated or mean, got '" + o.preint_color + "'");
    s.preint_mean_value = o.preint_color == "mean";
    s.textures.size = o.texture_size;
    s.textures.slices = o.slices;
    s.textures.stacks = o.stacks;
    s.textures.format = o.texture_format;
    s.textures.tolerance = o.reclassify;
    s.textures.gradient_aware = o.gradient_aware;
    s.shearwarp.min_opacity = o.min_opacity;
    s.shearwarp.intermediate_scale = o.intermediate_scale;
    s.validate();
    const GradientFilter gradient_filter = parse_gradient_option(o.gradient);
    // Settings the chosen renderer does not use: said, not silently dropped.
    const bool texture = o.renderer == "texture" || o.renderer == "texture-preint";
    const auto ignored = [&](bool given, const char* what, const char* why) {
        if (given)
            std::fprintf(stderr, "vvis: warning: renderer %s ignores %s (%s)\n", o.renderer.c_str(),
                         what, why);
    };
    ignored(o.renderer != "shearwarp" && (o.min_opacity != 0 || o.intermediate_scale != 1),
            "--min-opacity and --intermediate-scale", "shearwarp settings");
    ignored(!texture && (o.texture_size != 0 || o.slices != 0 || o.stacks != 1 ||
                         o.texture_format != "rgba8" || o.reclassify != 0.02 || o.gradient_aware),
            "the texture settings",
            "--texture-size, --slices, --stacks, --texture-format, "
            "--reclassify and --gradient-aware are for texture and texture-preint");
    ignored(o.renderer == "shearwarp" && o.step != 1, "--step",
            "it takes one sample per slice; --intermediate-scale samples finer");
    ignored(o.renderer == "shearwarp" && o.interp == "cubic", "--interp cubic",
            "it samples the slices linearly");
    ignored(texture && o.step != 1, "--step", "the slices are its samples: use --slices");
    ignored(texture && o.interp != "linear", "--interp", "GL filters the textures linearly");
    ignored(!o.analytic.empty() && o.renderer != "reference", "--analytic",
            "only the reference renders the analytic fields");
    ignored(o.preint_color != "attenuated" && o.renderer != "raycast-preint", "--preint-color",
            "a raycast-preint setting");
    ignored(!o.perspective && o.fov != 30, "--fov",
            "an orthographic view has no field of view: add --perspective");
    std::unique_ptr<Renderer> renderer =
        create_renderer_for_backend(o.renderer, o.backend, o.device);
    // Which GL draws (a GPU's or llvmpipe's), said before the timings that depend on it.
    std::string gl_description;
#ifdef VVIS_HAVE_GL
    bool gl_renderer = false;
    for (const RendererInfo& r : registered_renderers())
        gl_renderer = gl_renderer || (r.name == o.renderer && r.backend == "gl");
    if (gl_renderer || (!o.backend.empty() && o.backend != "cpu")) {
        const gl::ContextInfo& info = gl::shared_context()->info();
        gl_description = "GL " + info.version + " on " + info.renderer + " (" + info.backend + ")";
        std::printf("%s\n", gl_description.c_str());
    }
#endif
    std::unique_ptr<tbb::global_control> limit;
    if (o.threads > 0)
        limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      size_t(o.threads));

    const auto t0 = std::chrono::steady_clock::now();
    const Volume v = read_volume(o.files, to_read_options(o.input));
    print_volume_warnings(v);
    {  // No output onto an input (the volume's data files and slices, the TF) or another one.
        std::vector<std::string> inputs = v.files;
        inputs.insert(inputs.end(), o.files.begin(), o.files.end());
        if (!o.tf.empty()) inputs.push_back(o.tf);
        std::vector<OutputFile> outputs;
        for (int f = 0; f < std::max(1, o.turntable); ++f)
            outputs.push_back({o.turntable > 0 ? frame_path(o.out, f) : o.out, "--output"});
        outputs.push_back({o.stats, "--stats"});
        check_outputs(inputs, outputs);
    }
    // A renderer that shows the densities themselves gets no automatic TF (its isovalues
    // take seconds on a big volume) and computes nothing the TF would need.
    const bool uses_tf = renderer->uses_transfer_function();
    ignored(!uses_tf && !o.tf.empty(), "--tf", "it shows the densities, not the transfer function");
    TransferFunction tf = !uses_tf       ? TransferFunction{}
                          : o.tf.empty() ? automatic_transfer_function(v)
                                         : load_transfer_function(o.tf);
    // The pre-integration tables are over (front, back) density: a TF over gradient length
    // as well is rendered as if its items covered every gradient length.
    if ((o.renderer == "raycast-preint" || (o.renderer == "texture-preint" && !o.gradient_aware)) &&
        tf.needs_gradient_length())
        std::fprintf(stderr,
                     "vvis: warning: renderer %s ignores the transfer function's gradient ranges "
                     "(its pre-integration table is over density only; raycast-2%s integrates "
                     "them)\n",
                     o.renderer.c_str(),
                     o.renderer == "texture-preint" ? " or texture-preint --gradient-aware" : "");
    const bool uses_values = o.renderer == "iso" || o.renderer == "first-hit";
    if (uses_values && (std::isnan(o.isovalue) || std::isnan(o.threshold))) {
        const std::vector<IsovalueSuggestion> best = suggest_isovalues(v, 1);
        const double automatic = best.empty() ? 0.5 : best.front().density;
        s.isovalue = std::isnan(o.isovalue) ? automatic : to_density(v, o.isovalue, "--isovalue");
        s.hit_threshold =
            std::isnan(o.threshold) ? automatic : to_density(v, o.threshold, "--threshold");
    } else if (uses_values) {
        if (!std::isnan(o.isovalue)) s.isovalue = to_density(v, o.isovalue, "--isovalue");
        if (!std::isnan(o.threshold)) s.hit_threshold = to_density(v, o.threshold, "--threshold");
    } else if (!std::isnan(o.isovalue) || !std::isnan(o.threshold)) {
        std::fprintf(stderr,
                     "vvis: warning: renderer %s ignores --isovalue and --threshold (iso and "
                     "first-hit settings)\n",
                     o.renderer.c_str());
    }
    SceneOptions so;
    so.need_gradients = renderer->needs_gradients();
    so.tf_gradients = uses_tf;
    so.gradient_filter = gradient_filter;
    const Scene scene = prepare_scene(v, std::move(tf), so);
    const double setup_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    const int frames = std::max(1, o.turntable);
    std::vector<std::pair<double, RenderStats>> all;
    for (int f = 0; f < frames; ++f) {
        View view;
        view.width = width;
        view.height = height;
        view.azimuth = o.azimuth + 360.0 * f / frames;
        view.elevation = o.elevation;
        view.zoom = o.zoom;
        view.perspective = o.perspective;
        view.field_of_view = o.fov;
        RenderStats st;
        Image image;
        if (o.preview) {
            RenderSettings p = s;
            p.interpolation = Interpolation::Nearest;
            View small = view;
            small.width = std::max(1, width / 2);
            small.height = std::max(1, height / 2);
            image = upscale(renderer->render(scene, small, p, &st), width, height);
        } else {
            image = renderer->render(scene, view, s, &st);
        }
        const std::string path = o.turntable > 0 ? frame_path(o.out, f) : o.out;
        if (o.opaque) {
            write_image(opaque_over_black(image), path, o.bits);
        } else {
            write_image(image, path, o.bits);
            // Said where it is more than 1 % of the image's light (box materials often
            // glow a little brighter than their opacity at lit spots).
            const StraightAlphaLoss loss = straight_alpha_loss(image);
            if (loss.fraction > 0.01)
                std::fprintf(stderr,
                             "vvis: warning: %s: %lld pixels glow brighter than their opacity "
                             "(emissive material that absorbs little): a file with straight "
                             "alpha clips or loses that light, %.0f %% of the image's; "
                             "--opaque writes the image over black as the viewer shows it\n",
                             path.c_str(), (long long)loss.pixels, 100 * loss.fraction);
        }
        std::printf(
            "%s: %s %dx%d azimuth %g: %.1f ms, %lld samples, %lld bricks skipped, %lld rays "
            "terminated early -> %s\n",
            v.source.c_str(), o.renderer.c_str(), width, height, view.azimuth, st.total_ms,
            (long long)st.samples, (long long)st.bricks_skipped, (long long)st.rays_terminated,
            path.c_str());
        all.emplace_back(view.azimuth, st);
    }
    if (!o.stats.empty()) write_stats(o.stats, o, setup_ms, gl_description, all);
}

}  // namespace

void add_render_command(CLI::App& app) {
    auto o = std::make_shared<RenderOptions>();
    std::string names;
    for (const RendererInfo& r : registered_renderers())
        names += "\n  " + r.name + std::string(16 - std::min<size_t>(15, r.name.size()), ' ') +
                 r.description;
    auto* cmd = app.add_subcommand("render", "render a volume to an image; renderers:" + names);
    cmd->add_option("FILE", o->files, "volume file")->required();
    cmd->add_option("-o,--output", o->out, "output .png or .tif (turntable: OUT-000.png ...)")
        ->required();
    cmd->add_option("--tf", o->tf, "transfer function XML (default: automatic, from tf suggest)");
    cmd->add_option("--renderer", o->renderer, "renderer name (default raycast-2)");
    cmd->add_option("--size", o->size, "image size WxH (default 512x512)");
    cmd->add_option("--step", o->step, "sample distance in units of the X spacing (default 1)");
    cmd->add_option("--interp", o->interp, "reconstruction: nearest, linear (default), cubic");
    cmd->add_option("--gradient", o->gradient,
                    "voxel gradient estimate: central (default) or fourth-order (five-point "
                    "differences: sharper normals on fine detail, a little more noise)");
    cmd->add_option("--azimuth", o->azimuth, "degrees about +Y (default 0: looking along -Z)");
    cmd->add_option("--elevation", o->elevation, "degrees about the camera's X axis");
    cmd->add_option("--zoom", o->zoom, "1 = image height spans 1.5 x the largest extent");
    cmd->add_flag("--perspective", o->perspective, "perspective projection (default orthographic)");
    cmd->add_option("--fov", o->fov, "perspective field of view, degrees (default 30)");
    cmd->add_option("--brightness", o->brightness, "0..255, 128 neutral");
    cmd->add_flag("--opaque", o->opaque,
                  "write the image over its black background with alpha 1, as the viewer shows "
                  "it (default: transparent background, straight alpha), which keeps the light "
                  "of glowing material that absorbs little or nothing");
    cmd->add_option("--termination", o->termination,
                    "early ray termination opacity (default 0.99; 1 = off)");
    cmd->add_flag("--no-skipping", o->no_skipping, "do not skip empty bricks");
    // NaN stands for "automatic" inside: a given value must be finite.
    const CLI::Validator finite(
        [](std::string& text) {
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            return end != text.c_str() && !*end && std::isfinite(v)
                       ? std::string()
                       : "needs a finite number, got '" + text + "'";
        },
        "NUMBER");
    cmd->add_option("--isovalue", o->isovalue,
                    "iso: isovalue in data units (default: best suggestion)")
        ->check(finite);
    cmd->add_option("--threshold", o->threshold,
                    "first-hit: threshold in data units (default: best suggestion)")
        ->check(finite);
    cmd->add_option("--preint-color", o->preint_color,
                    "raycast-preint: segment colour attenuated inside the segment (default) or "
                    "mean (vvis's mean-value mode, for comparison)");
    cmd->add_option("--analytic", o->analytic,
                    "reference only: sample the continuous ml or sphere field");
    cmd->add_flag("--preview", o->preview,
                  "preview mode: nearest reconstruction at half the resolution");
    cmd->add_option("--threads", o->threads, "worker threads (default: all cores)")
        ->check(CLI::Range(0, 4096));
    cmd->add_option("--bits", o->bits, "TIFF: 8 or 16 bits per channel");
    cmd->add_option("--backend", o->backend,
                    "cpu, egl (hardware device, else surfaceless), egl-surfaceless, egl-device, "
                    "osmesa; default: cpu for CPU renderers, egl for GL ones");
    cmd->add_option("--device", o->device, "egl-device: EGL device index (default 0)")
        ->check(CLI::Range(0, 1024));
    cmd->add_option("--texture-size", o->texture_size,
                    "texture renderers: slice texture size, a power of two (default: fits the "
                    "volume)");
    cmd->add_option("--slices", o->slices,
                    "texture renderers: slices per stack, a power of two (default, or 0: fits "
                    "the volume)");
    cmd->add_option("--stacks", o->stacks, "texture renderers: 1, or 2 blended by weight");
    cmd->add_option("--texture-format", o->texture_format, "texture: rgba8, rgba4 or rgba16f");
    cmd->add_option("--reclassify", o->reclassify,
                    "texture renderers: re-classify a stack when the slab length (relative) "
                    "or light (radians) moves more than this; 0 = classify once (default 0.02)");
    cmd->add_flag("--gradient-aware", o->gradient_aware,
                  "texture-preint: integrate the 2D TF per slab on the CPU (vvis 6.1.1)");
    cmd->add_option("--min-opacity", o->min_opacity,
                    "shearwarp: materials less opaque than this over one X spacing count as "
                    "transparent, as VolPack's minimum voxel opacity (default 0: exact)");
    cmd->add_option("--intermediate-scale", o->intermediate_scale,
                    "shearwarp: intermediate image pixels per voxel, 1..8 (default 1; 2 is "
                    "sharper at ~4x the work)");
    cmd->add_option("--stats", o->stats, "write RenderStats as JSON");
    cmd->add_option("--turntable", o->turntable, "K views around Y, azimuth stepping 360/K")
        ->check(CLI::Range(0, 100000));
    add_input_options(*cmd, o->input);
    cmd->callback([o]() { run(*o); });
}

void add_compare_command(CLI::App& app) {
    auto a = std::make_shared<std::string>(), b = std::make_shared<std::string>();
    auto* cmd = app.add_subcommand("compare", "RMSE, PSNR and max abs error between two images");
    cmd->add_option("A", *a, "image (.png, .tif)")->required();
    cmd->add_option("B", *b, "image of the same size")->required();
    cmd->callback([a, b]() {
        const Image ia = read_image(*a), ib = read_image(*b);
        if (ia.width != ib.width || ia.height != ib.height)
            throw InputError(*b, "size",
                             std::to_string(ib.width) + "x" + std::to_string(ib.height) +
                                 " differs from " + *a + "'s " + std::to_string(ia.width) + "x" +
                                 std::to_string(ia.height));
        const ImageError e = compare_images(ia, ib);
        std::printf("rmse %.6g\npsnr %.3f dB\nmax_abs %.6g\n", e.rmse, e.psnr, e.max_abs);
    });
}

}  // namespace vvis::app
