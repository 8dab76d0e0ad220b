#define GLFW_INCLUDE_NONE
#include "app/viewer.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl2.h>
#include <imgui.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>

#include "app/commands.h"
#include "app/viewer_app.h"
#include "core/error.h"
#include "core/gradient.h"
#include "core/io/io_util.h"
#include "core/progress.h"
#include "cpu/registry.h"
#include "gl/context.h"
#include "gl/texture.h"

namespace vvis::app {

int run_viewer_script(Viewer& viewer, const std::string& path);  // viewer_script.cpp

namespace {

Viewer* g_viewer = nullptr;  // GLFW callbacks have no user pointer through ImGui's chain

void on_mouse_button(GLFWwindow* w, int button, int action, int) {
    if (ImGui::GetIO().WantCaptureMouse && action == GLFW_PRESS) return;
    double x = 0, y = 0;
    glfwGetCursorPos(w, &x, &y);
    g_viewer->mouse_button(button, action == GLFW_PRESS, x, y);
}
void on_cursor(GLFWwindow*, double x, double y) {
    g_viewer->mouse_move(x, y);
}
void on_scroll(GLFWwindow*, double, double dy) {
    if (!ImGui::GetIO().WantCaptureMouse) g_viewer->scroll(dy);
}
void on_key(GLFWwindow*, int key, int, int action, int) {
    if (action == GLFW_PRESS && !ImGui::GetIO().WantCaptureKeyboard) g_viewer->key(key);
}
void on_resize(GLFWwindow*, int w, int h) {
    g_viewer->resize(w, h);
}

bool is_gl_renderer(const std::string& name) {
    for (const RendererInfo& r : registered_renderers())
        if (r.name == name) return r.backend == "gl";
    return false;
}

}  // namespace

Viewer::Viewer(const ViewerOptions& options) : options_(options) {
    prefs_path_ = options.prefs.empty() ? default_preferences_path() : options.prefs;
    std::vector<std::string> warnings;
    prefs_ = saved_prefs_ = load_preferences(prefs_path_, &warnings);
    for (const std::string& w : warnings) std::fprintf(stderr, "vvis view: %s\n", w.c_str());
    if (!warnings.empty()) error_ = warnings.front();
    brightness_ = prefs_.brightness;
    try {
        window_ = gl::Window::create(options.width, options.height, "vvis", !options.hidden);
    } catch (const gl::NoDisplay& e) {
        throw InputError("vvis view", "display", e.what());
    }
    context_ = std::shared_ptr<gl::Context>(window_.get(), [](gl::Context*) {});
    gl::set_shared_context(context_);
    window_->make_current();
    glfwSwapInterval(1);
    g_viewer = this;
    // Our callbacks first: ImGui chains to them (install_callbacks = true).
    glfwSetMouseButtonCallback(window_->handle(), on_mouse_button);
    glfwSetCursorPosCallback(window_->handle(), on_cursor);
    glfwSetScrollCallback(window_->handle(), on_scroll);
    glfwSetKeyCallback(window_->handle(), on_key);
    glfwSetFramebufferSizeCallback(window_->handle(), on_resize);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini next to the user's files
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window_->handle(), true);
    ImGui_ImplOpenGL2_Init();
    window_->framebuffer_size(&fb_width_, &fb_height_);
    for (const RendererInfo& r : registered_renderers())
        if (r.name != "reference") renderers_.push_back(r.name);
    renderer_ = prefs_.renderer;
    if (std::find(renderers_.begin(), renderers_.end(), renderer_) == renderers_.end())
        renderer_ = "raycast-1";
    if (!options.file.empty()) open_volume(options.file, options.read);
    if (!options.tf.empty()) open_tf(options.tf);
}

Viewer::~Viewer() {
    if (convert_thread_.joinable()) convert_thread_.join();
    if (open_thread_.joinable()) open_thread_.join();
    set_progress_observer(nullptr, nullptr);
    window_->make_current();
    gl_renderer_.reset();
    histogram_texture_ = gl::Texture();
    preview_texture_ = gl::Texture();
    image_texture_ = gl::Texture();
    ImGui_ImplOpenGL2_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    gl::set_shared_context(nullptr);
    g_viewer = nullptr;
}

void Viewer::show_error(const std::string& message) {
    error_ = message;
    std::fprintf(stderr, "vvis view: %s\n", message.c_str());
}

void Viewer::show_warning(const std::string& message) {
    warning_ = message;
    std::fprintf(stderr, "vvis view: warning: %s\n", message.c_str());
}

void Viewer::set_renderer(const std::string& name) {
    if (std::find(renderers_.begin(), renderers_.end(), name) == renderers_.end()) {
        show_error("unknown renderer '" + name + "'");
        return;
    }
    renderer_ = name;
    gl_renderer_.reset();
    dirty_ = true;
}

void Viewer::set_brightness(int b) {
    brightness_ = std::clamp(b, 0, 255);
    if (!raw_image_.empty()) show_image(std::move(raw_image_));
}

void Viewer::show_image(Image raw) {
    raw_image_ = std::move(raw);
    image_ = raw_image_;
    apply_brightness(image_, brightness_);
    image_texture_ = gl::upload_image(image_);
}

void Viewer::mouse_button(int button, bool down, double x, double y) {
    if (down && button_ < 0 && (button == 0 || button == 1)) {
        button_ = button;
        last_x_ = x;
        last_y_ = y;
    } else if (!down && button == button_) {
        button_ = -1;
        dirty_ = true;  // full quality on release
    }
}

void Viewer::mouse_move(double x, double y) {
    if (button_ < 0) return;
    const double dx = x - last_x_, dy = y - last_y_;
    last_x_ = x;
    last_y_ = y;
    if (button_ == 0) {  // left: rotate, half a degree per pixel
        azimuth_ = std::fmod(azimuth_ - 0.5 * dx, 360.0);
        elevation_ = std::clamp(elevation_ + 0.5 * dy, -90.0, 90.0);
    } else {  // right: forward/back zooms
        zoom_ = std::clamp(zoom_ * std::exp(-0.01 * dy), 0.05, 50.0);
    }
    dirty_ = true;
}

void Viewer::scroll(double dy) {
    zoom_ = std::clamp(zoom_ * std::pow(1.1, dy), 0.05, 50.0);
    dirty_ = true;
}

void Viewer::key(int k) {
    if (k == GLFW_KEY_EQUAL || k == GLFW_KEY_KP_ADD) set_brightness(brightness_ + 10);
    if (k == GLFW_KEY_MINUS || k == GLFW_KEY_KP_SUBTRACT) set_brightness(brightness_ - 10);
    if (k == GLFW_KEY_T) show_tf_editor_ = !show_tf_editor_;
    if (k == GLFW_KEY_R && !renderers_.empty()) {
        auto it = std::find(renderers_.begin(), renderers_.end(), renderer_);
        set_renderer(it == renderers_.end() || it + 1 == renderers_.end() ? renderers_.front()
                                                                          : *(it + 1));
    }
}

void Viewer::resize(int width, int height) {
    fb_width_ = std::max(1, width);
    fb_height_ = std::max(1, height);
    dirty_ = true;
}

View Viewer::view_for(bool preview) const {
    View v;
    v.width = prefs_.image_width > 0 ? prefs_.image_width : fb_width_;
    v.height = prefs_.image_height > 0 ? prefs_.image_height : fb_height_;
    if (preview) {
        // At most the preferred size; smaller where the renderer's previews were slow.
        const double s =
            double(prefs_.preview_size) * preview_fraction_ / std::max(v.width, v.height);
        if (s < 1) {
            v.width = std::max(1, int(v.width * s));
            v.height = std::max(1, int(v.height * s));
        }
    }
    v.azimuth = azimuth_;
    v.elevation = elevation_;
    v.zoom = zoom_;
    return v;
}

RenderSettings Viewer::settings(bool preview) const {
    RenderSettings s;
    s.step = prefs_.step;
    s.brightness = 128;  // applied to the shown image (show_image)
    if (preview) s.interpolation = Interpolation::Nearest;
    s.textures.size = prefs_.texture_size();
    s.textures.slices = prefs_.slices();
    s.textures.stacks = prefs_.texture_stacks;
    s.textures.format = prefs_.texture_format;
    s.textures.gradient_aware = prefs_.preint_gradient_aware;
    s.textures.tolerance = prefs_.texture_reclassify;
    s.shearwarp.min_opacity = prefs_.shearwarp_min_opacity;
    s.shearwarp.intermediate_scale = preview ? 1 : prefs_.shearwarp_intermediate_scale;
    s.isovalue = s.hit_threshold = isovalue_;
    return s;
}

void Viewer::request_render() {
    if (!dirty_) return;
    dirty_ = false;  // with no volume too: nothing to render is settled (the loop then waits)
    if (!scene_) return;
    const bool preview = button_ >= 0;
    ++generation_;
    if (is_gl_renderer(renderer_)) {
        // GL renderers draw with the window's context, on this thread.
        try {
            if (!gl_renderer_ || gl_renderer_name_ != renderer_) {
                gl_renderer_ = create_renderer(renderer_);
                gl_renderer_name_ = renderer_;
            }
            // Full size and interpolation even while dragging (the GPU's speed does not
            // depend on them much). The stacks stay as classified until the release (vvis
            // manual 5.1: "rotating and zooming is not affected"): tolerance 0 = as they are.
            RenderSettings s = settings(false);
            if (preview) s.textures.tolerance = 0;
            RenderStats st;
            show_image(gl_renderer_->render(*scene_, view_for(false), s, &st));
            frame_ms_ = st.total_ms;
            stats_ = st;
            shown_generation_ = generation_;
            shown_preview_ = preview;  // re-rendered on release when it was one
        } catch (const std::exception& e) {
            show_error(e.what());
            shown_generation_ = generation_;  // settled: the error is what this view shows
            shown_preview_ = false;
        }
        return;
    }
    RenderRequest r;
    r.volume = volume_;
    r.scene = scene_;
    r.renderer = renderer_;
    r.view = view_for(preview);
    r.settings = settings(preview);
    r.preview = preview;
    r.generation = generation_;
    worker_.submit(std::move(r));
}

bool Viewer::settled() const {
    return !open_job_ && !dirty_ && !worker_.busy() && shown_generation_ == generation_ &&
           !shown_preview_;
}

void Viewer::save_screenshot(const std::string& path, bool transparent) {
    try {
        if (image_.empty()) throw InputError(path, "screenshot", "nothing rendered yet");
        if (volume_) io::check_not_an_input(path, "screenshot", volume_->files);
        write_image(transparent ? image_ : opaque_over_black(image_), path);
        // As vvis render: light that a straight-alpha file clips or loses is said.
        const StraightAlphaLoss loss = straight_alpha_loss(image_);
        if (transparent && loss.fraction > 0.01)
            show_warning(path + ": saved, but " + std::to_string(int(100 * loss.fraction + 0.5)) +
                         " % of the image's light glows brighter than its opacity and is clipped "
                         "or lost with alpha: save it opaque (as shown) to keep it");
    } catch (const std::exception& e) {
        show_error(e.what());
    }
}

void Viewer::save_window_screenshot(const std::string& path) {
    try {
        Image im(fb_width_, fb_height_);
        std::vector<float> rows(im.rgba.size());
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glReadBuffer(GL_BACK);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadPixels(0, 0, fb_width_, fb_height_, GL_RGBA, GL_FLOAT, rows.data());
        for (int y = 0; y < fb_height_; ++y)
            for (int x = 0; x < fb_width_; ++x) {
                const float* p = &rows[4 * (size_t(fb_height_ - 1 - y) * fb_width_ + x)];
                im.set(x, y, p[0], p[1], p[2], 1.0f);  // the window is opaque
            }
        write_image(im, path);
    } catch (const std::exception& e) {
        show_error(e.what());
    }
}

void Viewer::frame() {
    glfwPollEvents();
    if (glfwWindowShouldClose(window_->handle())) quit_ = true;
    window_->make_current();
    finish_open();
    request_render();
    if (std::optional<RenderResult> r = worker_.take()) {
        if (!r->error.empty()) {
            show_error(r->error);
            // Settled: the error is what this view shows (else `wait` and the idle loop
            // would wait for a frame that never comes).
            if (r->generation >= shown_generation_) {
                shown_generation_ = r->generation;
                shown_preview_ = false;
            }
        } else if (r->generation >= shown_generation_) {
            show_image(std::move(r->image));
            frame_ms_ = r->stats.total_ms;
            stats_ = r->stats;
            shown_generation_ = r->generation;
            shown_preview_ = r->preview;
            if (r->preview)
                preview_fraction_ = next_preview_fraction(preview_fraction_, r->stats.total_ms);
        }
    }
    ImGui_ImplOpenGL2_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    draw_menus();
    draw_windows();
    if (show_tf_editor_) draw_tf_editor();
    if (editing_ >= 0 || pending_) draw_material_editor();
    ImGui::Render();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, fb_width_, fb_height_);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    if (!image_.empty()) {
        // The image keeps its aspect ratio (a fixed render size from the preferences was
        // stretched over the window): centred, black bars where the window is wider or taller.
        const double ia = double(image_.width) / image_.height, wa = double(fb_width_) / fb_height_;
        int vx = 0, vy = 0, vw = fb_width_, vh = fb_height_;
        if (ia > wa * 1.002) {
            vh = std::max(1, int(std::lround(fb_width_ / ia)));
            vy = (fb_height_ - vh) / 2;
        } else if (ia < wa / 1.002) {
            vw = std::max(1, int(std::lround(fb_height_ * ia)));
            vx = (fb_width_ - vw) / 2;
        }
        glViewport(vx, vy, vw, vh);
        gl::draw_fullscreen(image_texture_.name());
        glViewport(0, 0, fb_width_, fb_height_);
    }
    ImGui_ImplOpenGL2_RenderDrawData(ImGui::GetDrawData());
}

int Viewer::run() {
    if (!options_.script.empty()) {
        glfwSwapInterval(0);  // scripted: as fast as it renders, not at the display's rate
        return run_viewer_script(*this, options_.script);
    }
    while (!quit_) {
        frame();
        window_->swap_buffers();
        if (settled() && button_ < 0)
            glfwWaitEventsTimeout(0.1);
        else if (open_job_)  // loading: the progress bar needs frames, not a busy loop
            glfwWaitEventsTimeout(0.05);
    }
    // The preferences as edited, and the last renderer; the session's brightness is not
    // the default brightness (manual 5.3: the preference is the one used at start-up).
    prefs_.renderer = renderer_;
    save_prefs();
    return 0;
}

void Viewer::save_prefs() {
    if (prefs_path_.empty()) return;
    try {
        save_preferences(prefs_, prefs_path_, &saved_prefs_);
        saved_prefs_ = prefs_;
    } catch (const std::exception& e) {
        show_error(e.what());
    }
}

void add_view_command(CLI::App& app) {
    auto o = std::make_shared<ViewerOptions>();
    auto* cmd = app.add_subcommand("view", "the desktop viewer (GLFW window; needs a display)");
    cmd->add_option("FILE", o->file, "volume to open");
    cmd->add_option("--tf", o->tf, "transfer function XML (default: automatic)");
    cmd->add_option("--script", o->script,
                    "run the commands in FILE instead of waiting for input (tests, screenshots)");
    cmd->add_option("--prefs", o->prefs, "preferences file (default ~/.vis.conf)");
    cmd->add_option("--width", o->width, "window width (default 900)");
    cmd->add_option("--height", o->height, "window height (default 700)");
    cmd->add_flag("--hidden", o->hidden, "do not show the window (scripted runs)");
    auto input = std::make_shared<InputOptions>();
    add_input_options(*cmd, *input);
    cmd->callback([o, input]() {
        o->read = to_read_options(*input);
        Viewer viewer(*o);
        const int status = viewer.run();
        if (status != 0) throw InputError(o->script, "script", viewer.error());
    });
}

}  // namespace vvis::app
