// The viewer's state and its parts (internal to src/app).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/preferences.h"
#include "app/render_worker.h"
#include "classify/transfer_function.h"
#include "core/histogram.h"
#include "core/volume_io.h"
#include "gl/draw.h"
#include "gl/window.h"

namespace vvis::app {

struct ViewerOptions {
    std::string file, tf, script, prefs;
    ReadOptions read;  // for file: --raw, --spacing, --series
    int width = 900, height = 700;
    bool hidden = false;
};

// What opening a volume computes before it can be shown (off the UI thread for File > Open).
struct LoadedVolume {
    std::shared_ptr<Volume> volume;
    std::shared_ptr<const GradientField> gradients;
    TransferFunction automatic;  // the automatic TF for this volume
    TransferFunction tf;         // the scene's: the user's TF kept, or the automatic one
    bool kept_tf = false;        // tf is the user's
    uint64_t tf_version = 0;     // Viewer::tf_version_ when the load began
    double isovalue = 0.5;
    Histogram1D histogram;
    Histogram2D histogram_2d;
    std::shared_ptr<const Scene> scene;  // of volume, gradients and tf
};

// The viewer's background jobs (File > Convert, File > Open): progress, and the result once
// done is set.
struct ConvertJob {
    std::atomic<double> fraction{0};
    std::atomic<bool> done{false};
    std::mutex mutex;
    std::string message;
};
struct OpenJob {
    std::atomic<double> fraction{0};
    std::atomic<bool> done{false};
    std::mutex mutex;
    std::string label, error;
    std::optional<LoadedVolume> result;
};

class Viewer {
  public:
    explicit Viewer(const ViewerOptions& options);
    ~Viewer();
    int run();

    // --- actions: the menus, keys, mouse and the script all call these ---
    // Reads and prepares a volume, then shows it; on an error the old one stays.
    void open_volume(const std::string& path, const ReadOptions& read = {});
    // The same on a thread, with progress in the Open window (File > Open).
    void open_volume_in_background(const std::string& path, const ReadOptions& read);
    void open_tf(const std::string& path);
    void save_tf(const std::string& path);  // the editor's TF ("" is an error)
    // The user's TF (the editor, a file): re-classifies (gradients reused) and re-renders.
    // It stays when another volume is opened; without a volume it waits for one.
    void set_tf(TransferFunction tf);
    void use_automatic_tf();  // the open volume's automatic TF instead of the user's
    // Recomputes the gradients (and the 2D histogram) when the preferences name another
    // filter than the current gradients', and re-classifies with them.
    void apply_gradient_filter();
    void set_renderer(const std::string& name);
    void set_brightness(int b);
    void mouse_button(int button, bool down, double x, double y);
    void mouse_move(double x, double y);
    void scroll(double dy);
    void key(int key);
    void resize(int width, int height);
    // The rendered image, as shown (over black, opaque) or with its alpha (transparent).
    void save_screenshot(const std::string& path, bool transparent = false);
    void save_window_screenshot(const std::string& path);  // the whole window, UI included
    void show_tf_editor(bool show) { show_tf_editor_ = show; }
    // The editor's rectangle drag on the 2D histogram, in normalised (sqrt gradient,
    // density) coordinates: a new box element, pending in the material editor until
    // confirm_element (manual 4.3.3: "OK" creates it, first in the list, "Cancel" does not).
    void create_element(double x0, double y0, double x1, double y1);
    void confirm_element(bool ok);
    bool element_pending() const { return pending_.has_value(); }
    void frame();          // one iteration of the main loop
    bool settled() const;  // the newest view is shown at full quality
    void quit() { quit_ = true; }
    const std::string& error() const { return error_; }
    const std::vector<std::string>& renderer_list() const { return renderers_; }

  private:
    friend class ViewerScript;
    void draw_menus();
    void draw_windows();
    void draw_tf_editor();
    void draw_material_editor();
    void request_render();
    void show_error(const std::string& message);
    // Something done, but not quite as asked (shown in the status bar until dismissed).
    void show_warning(const std::string& message);
    RenderSettings settings(bool preview) const;
    View view_for(bool preview) const;
    void upload_histograms();
    void set_tf_path(const std::string& path);  // and the editor's file field
    void render_material_preview();
    void start_convert();
    bool convert_running() const;
    void show_volume(LoadedVolume loaded);  // installs what open_volume computed
    void install_tf(TransferFunction tf);   // the scene with tf (set_tf, use_automatic_tf)
    const TransferFunction* kept_tf() const { return tf_is_users_ ? &tf_ : nullptr; }
    void finish_open();  // the background open, once done

    ViewerOptions options_;
    std::unique_ptr<gl::Window> window_;
    std::shared_ptr<gl::Context> context_;
    Preferences prefs_;
    Preferences saved_prefs_;  // what the file says (read at start-up, or saved since)
    std::string prefs_path_;
    void save_prefs();  // prefs_ into the file, keeping what they do not change

    // The data: volume, its gradients and histograms, the TF and the scene made from them.
    std::shared_ptr<Volume> volume_;
    std::shared_ptr<const GradientField> gradients_;
    Histogram1D histogram_;
    Histogram2D histogram_2d_;
    TransferFunction tf_, automatic_tf_;
    bool tf_is_users_ = false;  // tf_ came from a file or the editor: kept across volumes
    uint64_t tf_version_ = 0;   // counts the changes of tf_
    std::string tf_path_;
    std::shared_ptr<const Scene> scene_;

    // View and rendering.
    std::vector<std::string> renderers_;
    std::string renderer_;
    double azimuth_ = 30, elevation_ = 20, zoom_ = 1;
    int brightness_ = 128;
    double isovalue_ = 0.5;
    RenderWorker worker_;
    uint64_t generation_ = 0, shown_generation_ = 0;
    bool shown_preview_ = false, dirty_ = true;
    double preview_fraction_ = 1;  // of the preferred preview size (next_preview_fraction)
    std::unique_ptr<Renderer> gl_renderer_;  // GL renderers draw on the UI thread
    std::string gl_renderer_name_;
    // The renderers render at neutral brightness (raw_image_); what is shown is that image
    // scaled by the brightness (apply_brightness), so + and - need no new frame.
    Image raw_image_, image_;
    void show_image(Image raw);  // raw_image_ = raw, image_ and its texture from it
    gl::Texture image_texture_;
    double frame_ms_ = 0;
    RenderStats stats_;  // of the image shown
    int fb_width_ = 0, fb_height_ = 0;

    // Input.
    int button_ = -1;  // held mouse button, -1 none
    double last_x_ = 0, last_y_ = 0;

    // Windows.
    bool show_tf_editor_ = false, show_info_ = false, show_prefs_ = false, show_about_ = false;
    bool show_open_ = false, show_screenshot_ = false, show_convert_ = false;
    bool show_brightness_ = false, manual_apply_ = false, quit_ = false;
    bool show_stats_ = false, screenshot_transparent_ = false;
    std::string error_;
    std::string warning_;
    TransferFunction edited_tf_;  // the editor's copy (applied at once unless manual)
    int selected_ = -1, editing_ = -1;
    std::optional<TfItem> pending_;  // a new element in the material editor, not yet created
    TfItem* edited_item();           // the material editor's element (pending or editing_)
    bool drag_on_histogram_ = false;
    int dragged_point_ = -1;  // the selected curve's point held by the mouse
    double drag_x0_ = 0, drag_y0_ = 0;
    gl::Texture histogram_texture_, preview_texture_;
    char path_buffer_[1024] = {0};             // File > Open
    char screenshot_path_[1024] = "vvis.tif";  // File > Save screenshot
    char tf_path_buffer_[1024] = {0};          // the editor's TF file (Open, Save As)
    // Convert wizard.
    char convert_input_[1024] = {0}, convert_output_[1024] = {0};
    float convert_spacing_[3] = {1, 1, 1};
    bool convert_override_spacing_ = false;
    std::thread convert_thread_;
    std::shared_ptr<ConvertJob> convert_job_;
    // File > Open: read options and the background job.
    char open_raw_[128] = {0};
    bool open_override_spacing_ = false;
    float open_spacing_[3] = {1, 1, 1};
    std::thread open_thread_;
    std::shared_ptr<OpenJob> open_job_;
};

}  // namespace vvis::app
