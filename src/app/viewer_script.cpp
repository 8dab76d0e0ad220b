// vvis view --script FILE: drives the viewer with the same actions the mouse, keys and
// menus call, one command per line, for tests and the README's screenshots:
//   open PATH | open-background PATH (as File > Open: on a thread; wait waits for it)
//   tf-open PATH | tf-save PATH | tf-automatic (the editor's Automatic: the volume's own)
//   renderer NAME | brightness N|+N|-N
//   gradient-filter central|fourth-order  (the preference; recomputes the gradients)
//   drag left|right X0 Y0 X1 Y1 [STEPS]   (window pixels; preview while held)
//   wheel DY | key plus|minus|t|r | resize W H | tf-editor show|hide
//   tf-element X0 Y0 X1 Y1 [ok|cancel|pending]  (sqrt-gradient, density in [0, 1]; the
//                                         material editor's answer, default ok)
//   wait                                  (until the newest view shows at full quality)
//   frames N | screenshot PATH [opaque] | window-screenshot PATH
//   stats PATH                            (the shown image's RenderStats, "key value" lines)
//   random N SEED                         (N random events: clicks, drags, keys, menu
//                                          picks, resizes)
//   expect-error | quit                   (# starts a comment)
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "app/viewer_app.h"
#include "core/io/io_util.h"

namespace vvis::app {

class ViewerScript {
  public:
    explicit ViewerScript(Viewer& v) : v_(v) {}

    void frame() {
        v_.frame();
        v_.window_->swap_buffers();
    }

    bool wait() {
        const auto t0 = std::chrono::steady_clock::now();
        while (!v_.settled()) {
            frame();
            if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(120)) return false;
        }
        frame();  // draw the settled image once more so window screenshots show it
        return true;
    }

    void drag(int button, double x0, double y0, double x1, double y1, int steps) {
        v_.mouse_button(button, true, x0, y0);
        for (int i = 1; i <= steps; ++i) {
            const double t = double(i) / steps;
            v_.mouse_move(x0 + t * (x1 - x0), y0 + t * (y1 - y0));
            frame();
        }
        v_.mouse_button(button, false, x1, y1);
    }

    void random_events(int n, unsigned seed) {
        std::mt19937 rng(seed);
        const auto uni = [&](double a, double b) {
            return std::uniform_real_distribution<double>(a, b)(rng);
        };
        const int keys[] = {GLFW_KEY_EQUAL, GLFW_KEY_MINUS, GLFW_KEY_T, GLFW_KEY_R, GLFW_KEY_A};
        for (int i = 0; i < n; ++i) {
            const double w = v_.fb_width_, h = v_.fb_height_;
            switch (rng() % 8) {
                case 0:  // click
                    v_.mouse_button(int(rng() % 3), true, uni(0, w), uni(0, h));
                    v_.mouse_button(0, false, uni(0, w), uni(0, h));
                    v_.mouse_button(1, false, uni(0, w), uni(0, h));
                    break;
                case 1:
                    drag(int(rng() % 2), uni(0, w), uni(0, h), uni(-w, 2 * w), uni(-h, 2 * h),
                         1 + int(rng() % 4));
                    break;
                case 2:
                    v_.key(keys[rng() % 5]);
                    break;
                case 3:
                    v_.scroll(uni(-5, 5));
                    break;
                case 4: {  // menu picks: renderer, brightness, editor, element
                    const auto& r = v_.renderers_;
                    if (!r.empty()) v_.set_renderer(r[rng() % r.size()]);
                    break;
                }
                case 5:
                    v_.set_brightness(int(rng() % 300) - 20);
                    break;
                case 6:
                    v_.show_tf_editor(rng() % 2);
                    if (rng() % 4 == 0)
                        v_.create_element(uni(0, 1), uni(0, 1), uni(0, 1), uni(0, 1));
                    break;
                case 7: {
                    const int nw = 64 + int(rng() % 400), nh = 64 + int(rng() % 300);
                    glfwSetWindowSize(v_.window_->handle(), nw, nh);
                    v_.resize(nw, nh);
                    break;
                }
            }
            frame();
        }
    }

    int run(const std::string& path) {
        std::ifstream f(path);
        if (!f) {
            v_.error_ = path + ": cannot read the script";
            return 2;
        }
        std::string line;
        int number = 0;
        frame();
        v_.error_.clear();  // start-up warnings (preferences) are on stderr already
        bool error_pending = false;
        while (std::getline(f, line) && !v_.quit_) {
            ++number;
            std::istringstream in(line);
            std::string cmd;
            if (!(in >> cmd) || cmd[0] == '#') continue;
            const auto fail = [&](const std::string& what) {
                v_.error_ = path + ": line " + std::to_string(number) + ": " + what;
                return 2;
            };
            // An error fails the script unless the next command expects it.
            if (error_pending && cmd != "expect-error") return fail(v_.error_);
            std::string a;
            double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
            if (cmd == "open" && in >> a) {
                v_.open_volume(a);
            } else if (cmd == "open-background" && in >> a) {
                v_.open_volume_in_background(a, ReadOptions{});
            } else if (cmd == "tf-open" && in >> a) {
                v_.open_tf(a);
            } else if (cmd == "tf-save" && in >> a) {
                v_.save_tf(a);
            } else if (cmd == "tf-automatic") {
                v_.use_automatic_tf();
            } else if (cmd == "gradient-filter" && in >> a) {
                GradientFilter f;
                if (!parse_gradient_filter(a, &f))
                    return fail("gradient-filter: expected one of " +
                                std::string(gradient_filter_names()) + ", got '" + a + "'");
                v_.prefs_.gradient_filter = f;
                v_.apply_gradient_filter();
            } else if (cmd == "renderer" && in >> a) {
                v_.set_renderer(a);
            } else if (cmd == "brightness" && in >> a) {
                // An integer, or +N / -N relative to the current brightness.
                char* end = nullptr;
                const long n = std::strtol(a.c_str(), &end, 10);
                if (*end != 0 || end == a.c_str() || n < -1000 || n > 1000)
                    return fail("brightness: expected an integer or +N/-N, got '" + a + "'");
                v_.set_brightness(a[0] == '+' || a[0] == '-' ? v_.brightness_ + int(n) : int(n));
            } else if (cmd == "drag" && in >> a >> x0 >> y0 >> x1 >> y1) {
                int steps = 8;
                in >> steps;
                drag(a == "right" ? 1 : 0, x0, y0, x1, y1, std::max(1, steps));
            } else if (cmd == "wheel" && in >> x0) {
                v_.scroll(x0);
            } else if (cmd == "key" && in >> a) {
                v_.key(a == "plus"    ? GLFW_KEY_EQUAL
                       : a == "minus" ? GLFW_KEY_MINUS
                       : a == "t"     ? GLFW_KEY_T
                                      : GLFW_KEY_R);
            } else if (cmd == "resize" && in >> x0 >> y0) {
                glfwSetWindowSize(v_.window_->handle(), int(x0), int(y0));
                v_.resize(int(x0), int(y0));
            } else if (cmd == "tf-editor" && in >> a) {
                v_.show_tf_editor(a == "show");
            } else if (cmd == "tf-element" && in >> x0 >> y0 >> x1 >> y1) {
                if (!(in >> a)) a = "ok";
                if (a != "ok" && a != "cancel" && a != "pending")
                    return fail("tf-element: expected ok, cancel or pending, got '" + a + "'");
                v_.create_element(x0, y0, x1, y1);
                if (a != "pending") v_.confirm_element(a == "ok");
            } else if (cmd == "wait") {
                if (!wait()) return fail("the view did not settle within 120 s");
            } else if (cmd == "frames" && in >> x0) {
                for (int i = 0; i < int(x0); ++i) frame();
            } else if (cmd == "screenshot" && in >> a) {
                // With alpha (tests count covered pixels); "opaque": as the Save screenshot
                // window's default, over black.
                std::string how;
                in >> how;
                v_.save_screenshot(a, how != "opaque");
            } else if (cmd == "stats" && in >> a) {
                const RenderStats& s = v_.stats_;
                try {
                    io::write_file_atomic(a, [&](std::FILE* out) {
                        std::fprintf(out,
                                     "renderer %s\npreview %d\ntotal_ms %.6g\nrays %lld\n"
                                     "samples %lld\ntexture_bytes %lld\ntexture_bytes_built "
                                     "%lld\nslices_drawn %lld\n",
                                     s.renderer.c_str(), v_.shown_preview_ ? 1 : 0, s.total_ms,
                                     (long long)s.rays, (long long)s.samples,
                                     (long long)s.texture_bytes, (long long)s.texture_bytes_built,
                                     (long long)s.slices_drawn);
                    });
                } catch (const std::exception& e) {
                    v_.show_error(e.what());
                }
            } else if (cmd == "window-screenshot" && in >> a) {
                v_.frame();  // draw, then read the back buffer before swapping
                v_.save_window_screenshot(a);
                v_.window_->swap_buffers();
            } else if (cmd == "random" && in >> x0 >> x1) {
                random_events(int(x0), unsigned(x1));
            } else if (cmd == "expect-error") {
                if (v_.error_.empty()) return fail("expected an error, there is none");
                v_.error_.clear();
                error_pending = false;
                continue;
            } else if (cmd == "quit") {
                break;
            } else {
                return fail("cannot parse '" + line + "'");
            }
            error_pending = !v_.error_.empty();
        }
        if (error_pending) {
            v_.error_ = path + ": " + v_.error_;
            return 2;
        }
        return 0;
    }

  private:
    Viewer& v_;
};

int run_viewer_script(Viewer& viewer, const std::string& path) {
    return ViewerScript(viewer).run(path);
}

}  // namespace vvis::app
