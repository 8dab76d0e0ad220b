#include "cpu/projection.h"

#include <limits>

#include "cpu/lighting.h"
#include "cpu/raycast.h"

namespace vvis {

namespace {

// Bricks a projection may skip: first-hit skips bricks entirely below its threshold, iso
// bricks whose range does not hold the isovalue; mip, minip and xray see every sample.
struct BrickFilter {
    const BrickGrid* bricks = nullptr;
    double lo = 0, hi = 1;  // relevant when the brick's range meets [lo, hi]
    bool skip = false;
    bool relevant(int64_t b) const {
        if (!skip) return true;
        const BrickRange& r = bricks->brick(b);
        return r.density_max >= lo && r.density_min <= hi;
    }
};

class Extremum {
  public:
    Extremum(bool maximum, const BrickFilter& f) : maximum_(maximum), filter_(f) {}
    void begin() {
        value_ = maximum_ ? -1.0f : 2.0f;
        any_ = false;
    }
    bool relevant(int64_t b) const { return filter_.relevant(b); }
    void gap() {}
    template <class G>
    bool visit(GridSample& s, double, double, const G&) {
        value_ = maximum_ ? std::max(value_, s.density) : std::min(value_, s.density);
        any_ = true;
        return true;
    }
    bool terminated() const { return false; }
    void finish(float* p) const {
        if (!any_) return;
        p[0] = p[1] = p[2] = value_;
        p[3] = 1;
    }

  private:
    bool maximum_;
    BrickFilter filter_;
    float value_ = 0;
    bool any_ = false;
};

// Average density along the ray inside the volume: the trapezoid rule over the segments.
class Average {
  public:
    void begin() {
        sum_ = length_ = 0;
        have_prev_ = false;
    }
    bool relevant(int64_t) const { return true; }
    void gap() {}
    template <class G>
    bool visit(GridSample& s, double, double to_next, const G&) {
        if (have_prev_) {
            sum_ += 0.5 * (prev_ + s.density) * prev_length_;
            length_ += prev_length_;
        }
        prev_ = s.density;
        prev_length_ = to_next;
        have_prev_ = true;
        return true;
    }
    bool terminated() const { return false; }
    void finish(float* p) const {
        if (!have_prev_) return;
        const float v = length_ > 0 ? float(sum_ / length_) : prev_;
        p[0] = p[1] = p[2] = v;
        p[3] = 1;
    }

  private:
    double sum_ = 0, length_ = 0, prev_length_ = 0;
    float prev_ = 0;
    bool have_prev_ = false;
};

// First sample at or above the threshold, shown in the TF's surface colour at that point.
class FirstHit {
  public:
    FirstHit(const RayFrame& f, const BrickFilter& filter)
        : classification_(f.scene->classification.get()),
          filter_(filter),
          threshold_(float(f.settings->hit_threshold)),
          inv_g_(f.inv_gradient_max),
          light_(to_vec3f(f.light)),
          half_(to_vec3f(f.half)),
          sx_(f.scene->volume->spacing().x) {}
    void begin() { hit_ = false; }
    void gap() {}
    bool relevant(int64_t b) const { return filter_.relevant(b); }
    template <class G>
    bool visit(GridSample& s, double, double, const G& gradient) {
        if (s.density < threshold_) return true;
        gradient(s);
        const LightTerms lt = light_terms(s.gradient, s.gradient_length, light_, half_);
        const Material& m =
            classification_->materials().lookup(s.density, float(s.gradient_length * inv_g_));
        color_ = surface_color(m, lt.n_dot_l, lt.n_dot_h, sx_);
        hit_ = true;
        return false;
    }
    bool terminated() const { return false; }
    void finish(float* p) const {
        if (!hit_) return;
        p[0] = color_.r, p[1] = color_.g, p[2] = color_.b, p[3] = 1;
    }

  private:
    const Classification* classification_;
    BrickFilter filter_;
    float threshold_;
    double inv_g_;
    Vec3f light_, half_;
    double sx_;
    Rgb color_;
    bool hit_ = false;
};

// The crossing of f in [lo, hi] (f(lo) = flo, f(hi) of the other sign or 0) to a bracket
// below tolerance, by bisection: the bracket's middle.
template <class F>
double bisect(double lo, double hi, double flo, double tolerance, F f) {
    while (hi - lo > tolerance) {
        const double mid = 0.5 * (lo + hi);
        const double fm = f(mid);
        if ((fm < 0) == (flo < 0) && fm != 0) {
            lo = mid;
            flo = fm;
        } else {
            hi = mid;
        }
    }
    return 0.5 * (lo + hi);
}

template <class T>
double density_at(const GridSampler<T>& s, Interpolation interp, const Vec3& o, const Vec3& d,
                  double t, const double inv_sp[3]) {
    return s
        .sample(interp, (o.x + d.x * t) * inv_sp[0], (o.y + d.y * t) * inv_sp[1],
                (o.z + d.z * t) * inv_sp[2], false)
        .density;
}

template <class T>
bool find_iso(const GridSampler<T>& sampler, const Scene& scene, const RenderSettings& settings,
              const Vec3& o, const Vec3& d, double t0, double t1, double step, double* t_hit,
              int64_t* samples = nullptr) {
    int64_t unused = 0;
    int64_t& taken = samples ? *samples : unused;  // density evaluations, for the stats
    const Spacing sp = scene.volume->spacing();
    const double inv_sp[3] = {1 / sp.x, 1 / sp.y, 1 / sp.z};
    const double iso = settings.isovalue;
    const double min_spacing = std::min({sp.x, sp.y, sp.z});
    double ta = t0;
    double fa = density_at(sampler, settings.interpolation, o, d, ta, inv_sp) - iso;
    ++taken;
    if (fa == 0) {
        *t_hit = ta;
        return true;
    }
    while (ta < t1) {
        const double tb = std::min(t1, ta + step);
        const double fb = density_at(sampler, settings.interpolation, o, d, tb, inv_sp) - iso;
        ++taken;
        if ((fa < 0) != (fb < 0) || fb == 0) {
            *t_hit = bisect(ta, tb, fa, 1e-4 * min_spacing, [&](double t) {
                ++taken;
                return density_at(sampler, settings.interpolation, o, d, t, inv_sp) - iso;
            });
            return true;
        }
        ta = tb;
        fa = fb;
    }
    return false;
}

}  // namespace

bool find_isosurface(const Scene& scene, const RenderSettings& settings, const Vec3& origin,
                     const Vec3& dir, double t0, double t1, double step, double* t_hit) {
    return visit_voxels(*scene.volume, [&](const auto* voxels) {
        using T = std::remove_cv_t<std::remove_pointer_t<decltype(voxels)>>;
        const GridSampler<T> sampler(*scene.volume, scene.gradients.get());
        return find_iso(sampler, scene, settings, origin, dir, t0, t1, step, t_hit);
    });
}

namespace {

// The first crossing of the isovalue between consecutive samples, refined by bisection
// (to a bracket below 1e-4 of the finest spacing) between their positions, Phong shaded
// with the interpolated gradient there. On the ray-casting scaffold, so it skips the bricks
// whose density range does not hold the isovalue: a skipped run of bricks is face-adjacent
// and its bricks share their boundary voxels, so all of it lies on one side of the
// isovalue, as the samples before and after the jump (both inside it) do. No crossing is
// lost, and the image is the one without skipping (the sphere 512^3 at 512^2: 43.1 M
// density evaluations without, 1.8 M with).
template <class T>
class Iso {
  public:
    Iso(const RayFrame& f, const GridSampler<T>& sampler, const BrickFilter& filter,
        std::atomic<int64_t>* refine_samples)
        : sampler_(sampler),
          filter_(filter),
          settings_(*f.settings),
          iso_(f.settings->isovalue),
          light_(to_vec3f(f.light)),
          half_(to_vec3f(f.half)),
          refine_samples_(refine_samples) {
        const Spacing sp = f.scene->volume->spacing();
        min_spacing_ = std::min({sp.x, sp.y, sp.z});
    }
    ~Iso() { *refine_samples_ += refined_; }
    Iso(const Iso&) = delete;
    Iso& operator=(const Iso&) = delete;

    void begin() { hit_ = have_prev_ = false; }
    void gap() {}  // the skipped samples lie on the same side as the ones around them
    bool relevant(int64_t b) const { return filter_.relevant(b); }
    template <class G>
    bool visit(GridSample& s, double t, double, const G&) {
        const double f = double(s.density) - iso_;
        if (!have_prev_ && f == 0) return shade(s.x, s.y, s.z);
        if (have_prev_ && ((prev_f_ < 0) != (f < 0) || f == 0)) {
            // Bisection between the two positions, in t (world units along the ray).
            const double ta = prev_t_, tb = t;
            const auto at = [&](double tm, double* p) {
                const double w = tb > ta ? (tm - ta) / (tb - ta) : 0;
                p[0] = prev_[0] + w * (s.x - prev_[0]);
                p[1] = prev_[1] + w * (s.y - prev_[1]);
                p[2] = prev_[2] + w * (s.z - prev_[2]);
            };
            double p[3];
            const double t_hit = bisect(ta, tb, prev_f_, 1e-4 * min_spacing_, [&](double tm) {
                at(tm, p);
                ++refined_;
                return double(sampler_.sample(settings_.interpolation, p[0], p[1], p[2], false)
                                  .density) -
                       iso_;
            });
            at(t_hit, p);
            return shade(p[0], p[1], p[2]);
        }
        prev_f_ = f;
        prev_t_ = t;
        prev_[0] = s.x, prev_[1] = s.y, prev_[2] = s.z;
        have_prev_ = true;
        return true;
    }
    bool terminated() const { return hit_; }  // an iso ray ends at its hit
    void finish(float* px) const {
        if (!hit_) return;
        px[0] = color_.r, px[1] = color_.g, px[2] = color_.b, px[3] = 1;
    }

  private:
    bool shade(double x, double y, double z) {
        const GridSample g = sampler_.linear(x, y, z, true);
        const LightTerms lt = light_terms(g.gradient, g.gradient_length, light_, half_);
        const PhongShading& ph = settings_.iso_shading;
        const double diffuse = ph.ambient + ph.diffuse * lt.n_dot_l;
        const double spec = ph.specular * std::pow(double(lt.n_dot_h), ph.exponent);
        const Rgb& c = settings_.iso_color;
        color_ = {float(std::min(1.0, c.r * diffuse + spec)),
                  float(std::min(1.0, c.g * diffuse + spec)),
                  float(std::min(1.0, c.b * diffuse + spec))};
        hit_ = true;
        return false;
    }

    const GridSampler<T>& sampler_;
    BrickFilter filter_;
    const RenderSettings& settings_;
    double iso_ = 0, min_spacing_ = 1;
    Vec3f light_, half_;
    std::atomic<int64_t>* refine_samples_;
    int64_t refined_ = 0;
    bool hit_ = false, have_prev_ = false;
    double prev_f_ = 0, prev_t_ = 0, prev_[3] = {0, 0, 0};
    Rgb color_;
};

}  // namespace

std::string ProjectionRenderer::name() const {
    switch (mode_) {
        case Mode::Maximum:
            return "mip";
        case Mode::Minimum:
            return "minip";
        case Mode::Average:
            return "xray";
        case Mode::FirstHit:
            return "first-hit";
        case Mode::Iso:
            break;
    }
    return "iso";
}

Image ProjectionRenderer::render(const Scene& scene, const View& view,
                                 const RenderSettings& settings, RenderStats* stats) {
    FrameScope frame_scope(name(), settings, view, stats);
    RenderStats& st = frame_scope.stats();
    const RayFrame frame = make_frame(scene, view, settings, step_length(scene, settings));
    st.setup_ms = frame_scope.elapsed_ms();
    const StatsTimer rays;
    BrickFilter filter;
    filter.bricks = scene.bricks.get();
    filter.skip = settings.empty_space_skipping && filter.bricks;
    if (mode_ == Mode::FirstHit) filter.lo = settings.hit_threshold, filter.hi = 1.0;
    // iso: the bricks whose range holds the isovalue, widened by a little for the rounding
    // of interpolated densities.
    if (mode_ == Mode::Iso)
        filter.lo = settings.isovalue - 1e-6, filter.hi = settings.isovalue + 1e-6;
    Image image = visit_voxels(*scene.volume, [&](const auto* voxels) {
        using T = std::remove_cv_t<std::remove_pointer_t<decltype(voxels)>>;
        const bool skip = settings.empty_space_skipping;
        const GridSampler<T> sampler(*scene.volume, scene.gradients.get());
        switch (mode_) {
            case Mode::Maximum:
            case Mode::Minimum: {
                BrickFilter none;
                const bool maximum = mode_ == Mode::Maximum;
                return cast_rays<Extremum>(
                    frame, view, false, sampler, [&] { return Extremum(maximum, none); }, &st);
            }
            case Mode::Average:
                return cast_rays<Average>(
                    frame, view, false, sampler, [] { return Average(); }, &st);
            case Mode::FirstHit:
                return cast_rays<FirstHit>(
                    frame, view, skip, sampler, [&] { return FirstHit(frame, filter); }, &st);
            case Mode::Iso:
                break;
        }
        std::atomic<int64_t> refined{0};
        Image im = cast_rays<Iso<T>>(
            frame, view, skip, sampler, [&] { return Iso<T>(frame, sampler, filter, &refined); },
            &st);
        st.samples += refined;  // density evaluations, the bisection's included
        return im;
    });
    st.render_ms = rays.ms();
    return frame_scope.finish(std::move(image));
}

}  // namespace vvis
