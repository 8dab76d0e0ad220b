// The viewer's data: opening volumes (on the UI thread or in the background, with
// progress), their gradients and histograms, and the transfer function (the user's kept
// across volumes, or the automatic one), installed as the scene the renderers draw.
#include <mutex>
#include <optional>
#include <thread>

#include "app/viewer_app.h"
#include "classify/suggest.h"
#include "classify/tf_xml.h"
#include "core/error.h"
#include "core/gradient.h"
#include "core/io/io_util.h"
#include "core/progress.h"

namespace vvis::app {

namespace {

// The viewer's scenes: gradients always (iso and first-hit shade; they exist anyway for the
// 2D histogram), made with the preference's filter.
SceneOptions scene_options(std::shared_ptr<const GradientField> gradients, GradientFilter filter) {
    SceneOptions so;
    so.need_gradients = true;
    so.gradients = std::move(gradients);
    so.gradient_filter = filter;
    return so;
}

// The gradients with `filter` and what depends on them (the 2D histogram, the scene), into *l.
void derive_from_gradients(LoadedVolume* l, GradientFilter filter) {
    l->gradients = std::make_shared<const GradientField>(compute_gradients(*l->volume, filter));
    l->histogram_2d = compute_histogram_2d(*l->volume, *l->gradients, 256, 256,
                                           data_density_range(*l->volume, 256));
    l->scene = std::make_shared<const Scene>(
        prepare_scene(*l->volume, l->tf, scene_options(l->gradients, filter)));
}

// Everything opening a volume needs before it is shown; throws what the reader throws.
// keep: the user's TF, which the scene is made with instead of the automatic one.
LoadedVolume load_volume(const std::string& path, const ReadOptions& read, GradientFilter filter,
                         std::optional<TransferFunction> keep, uint64_t tf_version) {
    LoadedVolume l;
    l.volume = std::make_shared<Volume>(read_volume(path, read));
    l.automatic = automatic_transfer_function(*l.volume);
    l.kept_tf = keep.has_value();
    l.tf = keep ? std::move(*keep) : l.automatic;
    l.tf_version = tf_version;
    const std::vector<IsovalueSuggestion> best = suggest_isovalues(*l.volume, 1);
    l.isovalue = best.empty() ? 0.5 : best.front().density;  // iso, first-hit
    l.histogram = compute_histogram(*l.volume, 256, data_density_range(*l.volume, 256));
    derive_from_gradients(&l, filter);
    return l;
}

}  // namespace

void open_progress_observer(void* user, const char* label, int64_t done, int64_t total) {
    auto* job = static_cast<OpenJob*>(user);
    if (total > 0) job->fraction.store(double(done) / double(total));
    std::lock_guard<std::mutex> lock(job->mutex);
    job->label = label ? label : "";
}

void Viewer::open_volume(const std::string& path, const ReadOptions& read) {
    try {
        show_volume(load_volume(path, read, prefs_.gradient_filter,
                                tf_is_users_ ? std::optional(tf_) : std::nullopt, tf_version_));
    } catch (const std::exception& e) {
        show_error(e.what());  // the previous volume and TF stay
    }
}

void Viewer::open_volume_in_background(const std::string& path, const ReadOptions& read) {
    if (open_job_ || convert_running()) return;  // one job (and progress observer) at a time
    auto job = std::make_shared<OpenJob>();
    open_job_ = job;
    const GradientFilter filter = prefs_.gradient_filter;
    std::optional<TransferFunction> keep;
    if (tf_is_users_) keep = tf_;
    const uint64_t version = tf_version_;
    open_thread_ = std::thread([job, path, read, filter, keep, version] {
        // This thread's work only: the renderer's (shear-warp's encodings) stays off the bar.
        set_progress_observer(open_progress_observer, job.get(), job);
        std::optional<LoadedVolume> result;
        std::string error;
        try {
            result = load_volume(path, read, filter, keep, version);
        } catch (const std::exception& e) {
            error = e.what();
        }
        set_progress_observer(nullptr, nullptr);
        std::lock_guard<std::mutex> lock(job->mutex);
        job->result = std::move(result);
        job->error = error;
        job->done = true;
    });
}

void Viewer::finish_open() {
    if (!open_job_ || !open_job_->done) return;
    open_thread_.join();
    const std::shared_ptr<OpenJob> job = std::move(open_job_);
    open_job_.reset();
    if (!job->error.empty()) {
        show_error(job->error);
        return;
    }
    try {
        show_volume(std::move(*job->result));
        show_open_ = false;
    } catch (const std::exception& e) {
        show_error(e.what());  // the previous volume and TF stay
    }
}

void Viewer::show_volume(LoadedVolume l) {
    // What can throw first (out of memory on a big volume), the members after: on an error
    // the previous volume, TF and scene stay as they were. The preference may have changed
    // while the volume loaded in the background, and so may the user's TF (opened or
    // edited meanwhile): the scene is then made again with the TF as it is now.
    // The TF the scene must have: the user's as it is now, or the volume's automatic one.
    const bool tf_stale =
        l.kept_tf != tf_is_users_ || (tf_is_users_ && l.tf_version != tf_version_);
    if (tf_stale) l.tf = tf_is_users_ ? tf_ : l.automatic;
    if (l.gradients->filter != prefs_.gradient_filter)
        derive_from_gradients(&l, prefs_.gradient_filter);  // the scene too, with l.tf
    else if (tf_stale)
        l.scene = std::make_shared<const Scene>(
            prepare_scene(*l.volume, l.tf, scene_options(l.gradients, prefs_.gradient_filter)));
    isovalue_ = l.isovalue;
    volume_ = std::move(l.volume);  // the scene points at *volume_, which does not move
    gradients_ = std::move(l.gradients);
    histogram_ = std::move(l.histogram);
    histogram_2d_ = std::move(l.histogram_2d);
    scene_ = std::move(l.scene);
    automatic_tf_ = std::move(l.automatic);
    tf_ = std::move(l.tf);
    ++tf_version_;
    edited_tf_ = tf_;
    pending_.reset();
    selected_ = editing_ = -1;
    gl_renderer_.reset();  // its stacks belong to the old volume
    dirty_ = true;
    upload_histograms();
    error_.clear();
    if (tf_is_users_)  // said, as opening a volume used to replace it silently
        show_warning("kept your transfer function" +
                     (tf_path_.empty() ? std::string(" (edited)") : " (" + tf_path_ + ")") +
                     " for " + volume_->source +
                     "; the editor's Automatic button gives this volume's own");
    else
        set_tf_path("");  // the automatic TF has no file
}

void Viewer::install_tf(TransferFunction tf) {
    if (volume_) {
        SceneOptions so = scene_options(gradients_, prefs_.gradient_filter);
        so.previous = scene_;  // its bricks, when only the classification changes
        scene_ = std::make_shared<const Scene>(prepare_scene(*volume_, tf, so));
    }
    tf_ = std::move(tf);
    ++tf_version_;
    edited_tf_ = tf_;
    gl_renderer_.reset();  // its stacks belong to the old classification
    dirty_ = true;
}

void Viewer::set_tf(TransferFunction tf) {
    install_tf(std::move(tf));
    tf_is_users_ = true;
}

void Viewer::use_automatic_tf() {
    if (!volume_) return;
    install_tf(automatic_tf_);
    tf_is_users_ = false;
    set_tf_path("");
    warning_.clear();
}

void Viewer::apply_gradient_filter() {
    const GradientFilter f = prefs_.gradient_filter;
    if (!volume_ || (gradients_ && gradients_->filter == f)) return;
    try {
        auto g = std::make_shared<const GradientField>(compute_gradients(*volume_, f));
        Histogram2D h =
            compute_histogram_2d(*volume_, *g, 256, 256, data_density_range(*volume_, 256));
        gradients_ = std::move(g);
        histogram_2d_ = std::move(h);
    } catch (const std::exception& e) {
        // Out of memory on a big volume: the old gradients and their filter stay.
        if (gradients_) prefs_.gradient_filter = gradients_->filter;
        show_error(e.what());
        return;
    }
    upload_histograms();
    const TransferFunction edited = edited_tf_;  // unapplied edits stay in the editor
    install_tf(tf_);
    edited_tf_ = edited;
}

void Viewer::open_tf(const std::string& path) {
    try {
        TransferFunction tf = load_transfer_function(path);
        set_tf(std::move(tf));
        set_tf_path(path);
        error_.clear();
        if (!volume_) show_warning(path + ": used for the volume you open next");
    } catch (const std::exception& e) {
        show_error(e.what());  // the previous TF stays
    }
}

void Viewer::set_tf_path(const std::string& path) {
    tf_path_ = path;
    std::snprintf(tf_path_buffer_, sizeof tf_path_buffer_, "%s", path.c_str());
}

void Viewer::save_tf(const std::string& path) {
    try {
        if (path.empty()) throw InputError("transfer function", "file", "no file name given");
        // Never onto the open volume's files (its header, data file, series slices), as the
        // command line refuses it too.
        if (volume_) io::check_not_an_input(path, "transfer function", volume_->files);
        save_transfer_function(edited_tf_, path);
        set_tf_path(path);
    } catch (const std::exception& e) {
        show_error(e.what());
    }
}

}  // namespace vvis::app
