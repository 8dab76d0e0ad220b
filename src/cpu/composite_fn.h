// The ray functions of the compositing ray casters (used by composite.cpp and, for
// raycast-2's exact segments, by the reference renderer). See raycast.h for the protocol.
#pragma once

#include "classify/optics.h"
#include "cpu/lighting.h"

namespace vvis {

// State shared by the three: accumulated colour and transmittance.
struct Accumulator {
    double r = 0, g = 0, b = 0, transmittance = 1;
    bool stopped = false;
    void reset() {
        r = g = b = 0;
        transmittance = 1;
        stopped = false;
    }
    // Adds a premultiplied contribution behind what is there; false when the ray is done.
    bool add(double cr, double cg, double cb, double alpha, double threshold) {
        r += transmittance * cr;
        g += transmittance * cg;
        b += transmittance * cb;
        transmittance *= 1 - alpha;
        if (1 - transmittance >= threshold) {
            stopped = true;
            return false;
        }
        return true;
    }
    void finish(float* p) const {
        p[0] = float(r), p[1] = float(g), p[2] = float(b), p[3] = float(1 - transmittance);
    }
};

struct Common {
    const Classification* classification;
    const uint8_t* visible;
    double inv_gradient_max;
    double threshold;
    Vec3f light, half;
};

inline Common common(const RayFrame& f, const uint8_t* visible) {
    return {f.scene->classification.get(),     visible,           f.inv_gradient_max,
            f.settings->termination_threshold, to_vec3f(f.light), to_vec3f(f.half)};
}

class Raycast1 {
  public:
    explicit Raycast1(const Common& c)
        : c_(c),
          table_(&c.classification->materials()),
          by_gradient_(table_->gradient_bins() > 1) {}
    void begin() { acc_.reset(); }
    void gap() {}
    bool relevant(int64_t brick) const { return c_.visible[brick] != 0; }
    template <class G>
    bool visit(GridSample& s, double, double to_next, const G& gradient) {
        if (to_next <= 0) return true;
        if (by_gradient_) gradient(s);
        const Material& m =
            table_->lookup(s.density, float(s.gradient_length * c_.inv_gradient_max));
        if (m.transparent()) return true;
        if (m.needs_lighting()) gradient(s);
        const LightTerms lt = m.needs_lighting()
                                  ? light_terms(s.gradient, s.gradient_length, c_.light, c_.half)
                                  : LightTerms{};
        const Rgb q = shade(m, lt.n_dot_l, lt.n_dot_h);
        const double w = segment_emission_weight(m.tau, to_next);
        return acc_.add(q.r * w, q.g * w, q.b * w, segment_alpha(m.tau, to_next), c_.threshold);
    }
    bool terminated() const { return acc_.stopped; }
    void finish(float* p) const { acc_.finish(p); }

  private:
    Common c_;
    const MaterialTable* table_;
    bool by_gradient_;
    Accumulator acc_;
};

// The front sample of the segment a segment-based ray function integrates next.
struct PreviousSample {
    GridSample sample;
    double length = 0;  // to the current sample
    bool valid = false;
    bool has_segment() const { return valid && length > 0; }
    void advance(const GridSample& s, double to_next) {
        sample = s;
        length = to_next;
        valid = true;
    }
};

// What raycast-2 and raycast-preint share: the accumulator, the front sample, brick
// relevance and the protocol calls other than visit (raycast.h).
class SegmentRayFunction {
  public:
    explicit SegmentRayFunction(const Common& c) : c_(c) {}
    void begin() {
        acc_.reset();
        prev_.valid = false;
    }
    void gap() { prev_.valid = false; }
    bool relevant(int64_t brick) const { return c_.visible[brick] != 0; }
    bool terminated() const { return acc_.stopped; }
    void finish(float* p) const { acc_.finish(p); }

  protected:
    Common c_;
    Accumulator acc_;
    PreviousSample prev_;
};

// Could the segment between densities a and b show anything (at any gradient length)?
inline bool segment_may_be_visible(const Visibility& v, float a, float b) {
    return v.any_visible(std::min(a, b), std::max(a, b), 0.0f, 1.0f);
}

class Raycast2 : public SegmentRayFunction {
  public:
    explicit Raycast2(const Common& c)
        : SegmentRayFunction(c),
          segments_(&c.classification->segments()),
          visibility_(&c.classification->visibility()) {
        lights_.light = c.light;
        lights_.half = c.half;
    }
    template <class G>
    bool visit(GridSample& s, double, double to_next, const G& gradient) {
        bool go = true;
        GridSample& front = prev_.sample;
        if (prev_.has_segment() && segment_may_be_visible(*visibility_, front.density, s.density)) {
            gradient(front);
            gradient(s);
            const RgbaD r =
                segments_->integrate(segment_sample(front, c_.inv_gradient_max),
                                     segment_sample(s, c_.inv_gradient_max), prev_.length, lights_);
            if (r.a > 0 || r.r > 0 || r.g > 0 || r.b > 0)
                go = acc_.add(r.r, r.g, r.b, r.a, c_.threshold);
        }
        prev_.advance(s, to_next);
        return go;
    }

  private:
    const SegmentIntegrator* segments_;
    const Visibility* visibility_;
    LightDirections lights_;
};

class RaycastPreint : public SegmentRayFunction {
  public:
    RaycastPreint(const Common& c, const PreIntegrationTable* table, bool lit)
        : SegmentRayFunction(c), table_(table), lit_(lit) {}
    template <class G>
    bool visit(GridSample& s, double, double to_next, const G& gradient) {
        bool go = true;
        GridSample& front = prev_.sample;
        const double length = prev_.length;
        if (prev_.has_segment()) {
            const PreIntegrated e = table_->lookup_bilinear(front.density, s.density);
            if (e.alpha > 0 || !(e.emission == Rgb{}) || !(e.diffuse == Rgb{}) ||
                !(e.specular == Rgb{})) {
                LightTerms lt;
                float gloss = 1;
                if (lit_) {
                    gradient(front);
                    gradient(s);
                    // The normal of the segment: the mean of its ends' gradients.
                    const float3 g{0.5f * (front.gradient.x + s.gradient.x),
                                   0.5f * (front.gradient.y + s.gradient.y),
                                   0.5f * (front.gradient.z + s.gradient.z)};
                    const float len = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
                    lt = light_terms(g, len, c_.light, c_.half);
                    gloss = table_->glossiness(0.5f * (front.density + s.density));
                }
                const double spec =
                    lt.n_dot_h > 0 ? double(specular_power(lt.n_dot_h, gloss)) : 0.0;
                double cr = e.emission.r + e.diffuse.r * lt.n_dot_l + e.specular.r * spec;
                double cg = e.emission.g + e.diffuse.g * lt.n_dot_l + e.specular.g * spec;
                double cb = e.emission.b + e.diffuse.b * lt.n_dot_l + e.specular.b * spec;
                double alpha = e.alpha;
                const double full = table_->delta();
                if (length < full * (1 - 1e-9)) {
                    // The last, shorter segment: opacity corrected to its length (exact for
                    // constant extinction), colour scaled with it.
                    const double corrected = correct_opacity(alpha, full, length);
                    const double scale = alpha > 0 ? corrected / alpha : length / full;
                    cr *= scale, cg *= scale, cb *= scale;
                    alpha = corrected;
                }
                go = acc_.add(cr, cg, cb, alpha, c_.threshold);
            }
        }
        prev_.advance(s, to_next);
        return go;
    }

  private:
    const PreIntegrationTable* table_;
    bool lit_;
};

}  // namespace vvis
