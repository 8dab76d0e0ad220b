// The viewer's menus and small windows (vvis manual chapter 3 and 5).
#include <imgui.h>

#include <algorithm>
#include <cstring>

#include "app/commands.h"
#include "app/viewer_app.h"
#include "core/progress.h"
#include "core/volume_io.h"

namespace vvis::app {

void convert_progress_observer(void* user, const char* label, int64_t done, int64_t total);

void Viewer::draw_menus() {
    if (!ImGui::BeginMainMenuBar()) return;
    if (ImGui::BeginMenu("File")) {
        if (ImGui::MenuItem("Open...")) show_open_ = true;
        if (ImGui::MenuItem("Convert...")) show_convert_ = true;
        if (ImGui::MenuItem("Information", nullptr, show_info_, volume_ != nullptr))
            show_info_ = !show_info_;
        if (ImGui::MenuItem("Save screenshot...", nullptr, false, !image_.empty()))
            show_screenshot_ = true;
        ImGui::Separator();
        if (ImGui::MenuItem("Quit")) quit();
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Edit")) {
        if (ImGui::MenuItem("Transfer function", "T", show_tf_editor_))
            show_tf_editor_ = !show_tf_editor_;
        if (ImGui::MenuItem("Preferences", nullptr, show_prefs_)) show_prefs_ = !show_prefs_;
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Renderer")) {
        for (const std::string& r : renderers_)
            if (ImGui::MenuItem(r.c_str(), nullptr, r == renderer_)) set_renderer(r);
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Display")) {
        if (ImGui::MenuItem("Set brightness...")) show_brightness_ = true;
        if (ImGui::MenuItem("Increment brightness", "+")) set_brightness(brightness_ + 10);
        if (ImGui::MenuItem("Decrement brightness", "-")) set_brightness(brightness_ - 10);
        ImGui::Separator();
        if (ImGui::MenuItem("Frame statistics", nullptr, show_stats_)) show_stats_ = !show_stats_;
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Help")) {
        if (ImGui::MenuItem("About")) show_about_ = true;
        ImGui::EndMenu();
    }
    // Status: renderer, frame time, errors.
    ImGui::Separator();
    ImGui::Text("%s  %.1f ms%s  brightness %d", renderer_.c_str(), frame_ms_,
                shown_preview_ ? " (preview)" : "", brightness_);
    if (!error_.empty()) {
        ImGui::Separator();
        ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%s", error_.c_str());
        if (ImGui::SmallButton("dismiss")) error_.clear();
    }
    if (!warning_.empty()) {
        ImGui::Separator();
        ImGui::TextColored(ImVec4(1, 0.85f, 0.3f, 1), "%s", warning_.c_str());
        if (ImGui::SmallButton("ok")) warning_.clear();
    }
    ImGui::EndMainMenuBar();
}

void Viewer::draw_windows() {
    if (show_open_) {
        // Read and prepared on a thread (gradients of a big volume take seconds), with the
        // command line's --raw and --spacing (vvis manual 3.2 "Open").
        ImGui::Begin("Open", &show_open_, ImGuiWindowFlags_AlwaysAutoResize);
        ImGui::InputText("volume file (a folder: DICOM series)", path_buffer_, sizeof path_buffer_);
        ImGui::InputText("raw layout WxHxD:type[:endian] (headerless files)", open_raw_,
                         sizeof open_raw_);
        ImGui::Checkbox("override the spacing", &open_override_spacing_);
        if (open_override_spacing_) ImGui::InputFloat3("spacing x, y, z", open_spacing_);
        if (open_job_) {
            ImGui::ProgressBar(float(open_job_->fraction.load()));
            std::lock_guard<std::mutex> lock(open_job_->mutex);
            ImGui::TextUnformatted(open_job_->label.empty() ? "reading" : open_job_->label.c_str());
        } else if (ImGui::Button("Open")) {
            ReadOptions ro;
            ro.raw_description = open_raw_;
            if (open_override_spacing_)
                ro.spacing =
                    Spacing{std::max(1e-6f, open_spacing_[0]), std::max(1e-6f, open_spacing_[1]),
                            std::max(1e-6f, open_spacing_[2])};
            open_volume_in_background(path_buffer_, ro);
        }
        ImGui::End();
    }
    if (show_info_ && volume_) {
        ImGui::Begin("Information", &show_info_, ImGuiWindowFlags_AlwaysAutoResize);
        const Dims d = volume_->dims();
        const Spacing s = volume_->spacing();
        ImGui::Text("file: %s", volume_->source.c_str());
        ImGui::Text("resolution: %lld x %lld x %lld", (long long)d.x, (long long)d.y,
                    (long long)d.z);
        ImGui::Text("slice thickness (spacing): %g %g %g", s.x, s.y, s.z);
        ImGui::Text("voxel type: %s", voxel_type_name(volume_->type()));
        ImGui::Text("value range: %g .. %g", volume_->value_min(), volume_->value_max());
        ImGui::End();
    }
    if (show_screenshot_) {
        ImGui::Begin("Save screenshot", &show_screenshot_, ImGuiWindowFlags_AlwaysAutoResize);
        ImGui::InputText("file (.png, .tif)", screenshot_path_, sizeof screenshot_path_);
        ImGui::Checkbox("transparent background (else over black, as shown)",
                        &screenshot_transparent_);
        ImGui::Text("%d x %d pixels (the rendered image)", image_.width, image_.height);
        if (ImGui::Button("Save")) {
            save_screenshot(screenshot_path_, screenshot_transparent_);
            show_screenshot_ = !error_.empty();
        }
        ImGui::End();
    }
    if (show_stats_) {
        // What the renderer reported for the image shown (RenderStats; vvis wrote these to
        // its log, manual 4.4 and 6.3).
        ImGui::Begin("Frame statistics", &show_stats_, ImGuiWindowFlags_AlwaysAutoResize);
        const RenderStats& s = stats_;
        const bool sw = s.renderer == "shearwarp";
        ImGui::Text("renderer %s, %d thread%s%s", s.renderer.c_str(), s.threads,
                    s.threads == 1 ? "" : "s", shown_preview_ ? ", preview" : "");
        ImGui::Text("image %d x %d", image_.width, image_.height);
        ImGui::Text("setup %.2f ms, classification %.2f ms, rendering %.2f ms, total %.2f ms",
                    s.setup_ms, s.classify_ms, s.render_ms, s.total_ms);
        if (sw) {
            // shearwarp counts voxels: rays = voxels in the volume (shearwarp.h).
            ImGui::Text("voxels processed: %lld of %lld (%.1f %%)", (long long)s.samples,
                        (long long)s.rays, s.rays > 0 ? 100.0 * double(s.samples) / s.rays : 0.0);
            ImGui::Text("samples skipped in transparent runs: %lld", (long long)s.bricks_skipped);
            ImGui::Text("intermediate pixels terminated early: %lld", (long long)s.rays_terminated);
        } else if (s.rays > 0 || s.samples > 0) {
            ImGui::Text("rays %lld, samples %lld (%.1f per ray)", (long long)s.rays,
                        (long long)s.samples, s.rays > 0 ? double(s.samples) / s.rays : 0.0);
            ImGui::Text("empty bricks skipped %lld, rays terminated early %lld (%.1f %%)",
                        (long long)s.bricks_skipped, (long long)s.rays_terminated,
                        s.rays > 0 ? 100.0 * double(s.rays_terminated) / s.rays : 0.0);
        }
        if (s.texture_bytes > 0)
            ImGui::Text("textures %s (built this frame %s), %lld slices drawn",
                        human_bytes(double(s.texture_bytes)).c_str(),
                        human_bytes(double(s.texture_bytes_built)).c_str(),
                        (long long)s.slices_drawn);
        ImGui::End();
    }
    if (show_brightness_) {
        ImGui::Begin("Brightness", &show_brightness_, ImGuiWindowFlags_AlwaysAutoResize);
        int b = brightness_;
        if (ImGui::SliderInt("0..255 (128 neutral)", &b, 0, 255)) set_brightness(b);
        ImGui::End();
    }
    if (show_about_) {
        ImGui::Begin("About vvis", &show_about_, ImGuiWindowFlags_AlwaysAutoResize);
        ImGui::Text("vvis 0.1: volume rendering of 3D scalar fields");
        ImGui::Text("after the 2006 Heidelberg vvis; Dear ImGui %s", ImGui::GetVersion());
        ImGui::End();
    }
    if (show_prefs_) {
        ImGui::Begin("Preferences", &show_prefs_, ImGuiWindowFlags_AlwaysAutoResize);
        bool changed = false;
        ImGui::TextUnformatted("Texture method");
        changed |= ImGui::SliderInt("texture size 2^k", &prefs_.texture_size_exponent, 4, 11);
        ImGui::SameLine();
        ImGui::Text("= %d", prefs_.texture_size());
        changed |= ImGui::SliderInt("slices 2^k", &prefs_.slices_exponent, 4, 11);
        ImGui::SameLine();
        ImGui::Text("= %d", prefs_.slices());
        ImGui::Text("texture memory: %s per stack (RGBA8)",
                    human_bytes(double(prefs_.stack_bytes())).c_str());
        changed |= ImGui::SliderInt("stacks shown (2: the two best, blended)",
                                    &prefs_.texture_stacks, 1, 2);
        prefs_.texture_stacks = std::clamp(prefs_.texture_stacks, 1, 2);
        {
            const char* formats[] = {"rgba8", "rgba4", "rgba16f"};
            int f = 0;
            for (int k = 0; k < 3; ++k)
                if (prefs_.texture_format == formats[k]) f = k;
            if (ImGui::Combo("texel format", &f, "rgba8\0rgba4\0rgba16f\0")) {
                prefs_.texture_format = formats[f];
                changed = true;
            }
        }
        float tol = float(prefs_.texture_reclassify);
        if (ImGui::SliderFloat("re-classify after a slab change of (0 = once)", &tol, 0.0f, 0.2f,
                               "%.3f")) {
            prefs_.texture_reclassify = std::clamp(double(tol), 0.0, 1.0);
            changed = true;
        }
        changed |= ImGui::Checkbox("texture-preint: gradient-aware slabs (slower)",
                                   &prefs_.preint_gradient_aware);
        ImGui::TextUnformatted("Ray casting");
        changed |= ImGui::InputInt("image width (0 = window)", &prefs_.image_width);
        changed |= ImGui::InputInt("image height (0 = window)", &prefs_.image_height);
        changed |= ImGui::InputInt("preview size", &prefs_.preview_size);
        float step = float(prefs_.step);
        if (ImGui::SliderFloat("integration step", &step, 0.0625f, 4.0f, "%.4f",
                               ImGuiSliderFlags_Logarithmic)) {
            prefs_.step = step;
            changed = true;
        }
        ImGui::TextUnformatted("Gradients (shading, 2D transfer functions)");
        int filter = prefs_.gradient_filter == GradientFilter::FourthOrder ? 1 : 0;
        if (ImGui::Combo("gradient filter", &filter, "central differences\0fourth order\0")) {
            prefs_.gradient_filter =
                filter == 1 ? GradientFilter::FourthOrder : GradientFilter::Central;
            apply_gradient_filter();
            changed = true;
        }
        ImGui::TextUnformatted("Shear-warp");
        float min_opacity = float(prefs_.shearwarp_min_opacity);
        if (ImGui::SliderFloat("min voxel opacity (0 = exact)", &min_opacity, 0.0f, 0.2f, "%.3f")) {
            prefs_.shearwarp_min_opacity = std::clamp(double(min_opacity), 0.0, 1.0);
            changed = true;
        }
        changed |= ImGui::SliderInt("intermediate pixels per voxel",
                                    &prefs_.shearwarp_intermediate_scale, 1, 4);
        prefs_.shearwarp_intermediate_scale = std::clamp(prefs_.shearwarp_intermediate_scale, 1, 8);
        ImGui::TextUnformatted("Display");
        changed |= ImGui::SliderInt("default brightness", &prefs_.brightness, 0, 255);
        prefs_.image_width = std::clamp(prefs_.image_width, 0, 8192);
        prefs_.image_height = std::clamp(prefs_.image_height, 0, 8192);
        prefs_.preview_size = std::clamp(prefs_.preview_size, 16, 4096);
        if (changed) dirty_ = true;
        if (ImGui::Button("Save")) save_prefs();
        ImGui::SameLine();
        ImGui::Text("%s", prefs_path_.c_str());
        ImGui::End();
    }
    if (show_convert_) {
        // Any readable volume to any writable format (vvis manual 3.2 "Convert"), a TIFF
        // series as a quoted glob; the spacing is the input's unless overridden (TIFF
        // series carry none: 1, 1, 1).
        ImGui::Begin("Convert", &show_convert_, ImGuiWindowFlags_AlwaysAutoResize);
        ImGui::InputText("input (a volume file, or TIFF files as a glob)", convert_input_,
                         sizeof convert_input_);
        ImGui::Checkbox("override the spacing", &convert_override_spacing_);
        if (convert_override_spacing_) ImGui::InputFloat3("spacing x, y, z", convert_spacing_);
        ImGui::InputText("output (.dat, .nrrd, .nii.gz ...)", convert_output_,
                         sizeof convert_output_);
        const bool running = convert_running() || open_job_;
        if (!running && ImGui::Button("Convert")) start_convert();
        if (convert_job_) {
            ImGui::ProgressBar(float(convert_job_->fraction.load()));
            std::lock_guard<std::mutex> lock(convert_job_->mutex);
            ImGui::TextUnformatted(convert_job_->message.c_str());
        }
        ImGui::End();
    }
}

bool Viewer::convert_running() const {
    return convert_job_ && !convert_job_->done;
}

void Viewer::start_convert() {
    if (convert_thread_.joinable()) convert_thread_.join();
    auto job = std::make_shared<ConvertJob>();
    convert_job_ = job;
    const std::string in = convert_input_, out = convert_output_;
    ReadOptions ro;
    if (convert_override_spacing_)
        ro.spacing =
            Spacing{std::max(1e-6f, convert_spacing_[0]), std::max(1e-6f, convert_spacing_[1]),
                    std::max(1e-6f, convert_spacing_[2])};
    convert_thread_ = std::thread([job, in, out, ro] {
        set_progress_observer(convert_progress_observer, job.get(), job);  // this thread's work
        std::string message;
        try {
            check_outputs({in}, {{out, "output"}});
            const Volume v = read_volume(in, ro);
            write_volume(v, out);
            const Dims d = v.dims();
            message = "wrote " + out + " (" + std::to_string(d.x) + " x " + std::to_string(d.y) +
                      " x " + std::to_string(d.z) + ")";
            job->fraction = 1.0;
        } catch (const std::exception& e) {
            message = e.what();
        }
        set_progress_observer(nullptr, nullptr);
        std::lock_guard<std::mutex> lock(job->mutex);
        job->message = message;
        job->done = true;
    });
}

void convert_progress_observer(void* user, const char*, int64_t done, int64_t total) {
    auto* job = static_cast<ConvertJob*>(user);
    if (total > 0) job->fraction.store(double(done) / double(total));
}

}  // namespace vvis::app
