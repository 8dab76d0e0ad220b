#include "gl/slices.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "classify/optics.h"
#include "cpu/lighting.h"
#include "cpu/sampler.h"

namespace vvis::gl {

namespace {

template <class F>
void with_sampler(const Scene& scene, F&& f) {
    visit_voxels(*scene.volume, [&](const auto* voxels) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(voxels)>>;
        const GridSampler<T> sampler(*scene.volume, scene.gradients.get());
        f(sampler);
    });
}

// Voxel coordinates of texel (j, k) of slice m.
void texel_voxel(const Scene& scene, const StackGeometry& g, int m, int j, int k, double p[3]) {
    const Spacing sp = scene.volume->spacing();
    const double s[3] = {sp.x, sp.y, sp.z};
    double w[3];
    w[g.axis] = g.position(m);
    w[g.u] = g.size_u > 1 ? g.extent[g.u] * j / double(g.size_u - 1) : 0;
    w[g.v] = g.size_v > 1 ? g.extent[g.v] * k / double(g.size_v - 1) : 0;
    for (int a = 0; a < 3; ++a) p[a] = w[a] / s[a];
}

// Calls f(j, k, sample) for every texel of slice m, rows in parallel.
template <class F>
void for_each_texel(const Scene& scene, const StackGeometry& g, int m, bool with_gradient, F&& f) {
    with_sampler(scene, [&](const auto& sampler) {
        tbb::parallel_for(0, g.size_v, [&](int k) {
            for (int j = 0; j < g.size_u; ++j) {
                double p[3];
                texel_voxel(scene, g, m, j, k, p);
                f(j, k, sampler.sample(Interpolation::Linear, p[0], p[1], p[2], with_gradient));
            }
        });
    });
}

double inverse_gradient_max(const Scene& scene) {
    return scene.gradients && scene.gradients->max_length > 0
               ? 1.0 / double(scene.gradients->max_length)
               : 0.0;
}

}  // namespace

int next_power_of_two(int n) {
    int p = 1;
    while (p < n && p < (1 << 30)) p *= 2;
    return p;
}

bool is_power_of_two(int n) {
    return n > 0 && (n & (n - 1)) == 0;
}

double StackGeometry::texcoord(int a, double world) const {
    const int n = a == u ? size_u : size_v;
    if (!(extent[a] > 0)) return 0.5;
    return (world / extent[a] * (n - 1) + 0.5) / n;
}

StackGeometry stack_geometry(const Scene& scene, int axis, int texture_size, int slices) {
    const Dims d = scene.volume->dims();
    const int64_t n[3] = {d.x, d.y, d.z};
    StackGeometry g;
    g.axis = axis;
    g.u = axis == 0 ? 1 : 0;
    g.v = axis == 2 ? 1 : 2;
    for (int a = 0; a < 3; ++a) g.extent[a] = scene.box_max[a];
    const int largest = int(std::min<int64_t>(1 << 14, std::max({n[0], n[1], n[2]})));
    const int t = texture_size > 0 ? texture_size : next_power_of_two(std::max(2, largest));
    g.size_u = g.size_v = t;
    g.slices =
        slices > 0 ? slices : next_power_of_two(int(std::clamp<int64_t>(n[axis], 2, 1 << 14)));
    return g;
}

StackChoice choose_stacks(const Camera& camera) {
    StackChoice c;
    const double f[3] = {camera.forward.x, camera.forward.y, camera.forward.z};
    for (int a = 0; a < 3; ++a) c.cosine[a] = std::fabs(f[a]);
    int order[3] = {0, 1, 2};
    std::stable_sort(order, order + 3, [&](int a, int b) { return c.cosine[a] > c.cosine[b]; });
    std::copy(order, order + 3, c.order);
    return c;
}

void classify_slice(const Scene& scene, const StackGeometry& g, int m, const SliceShading& sh,
                    float* rgba) {
    const MaterialTable& table = scene.classification->materials();
    const bool with_gradient = scene.gradients != nullptr;
    const double inv_g = inverse_gradient_max(scene);
    const Vec3f light = to_vec3f(sh.light);
    // S slices stand for S - 1 slabs: the two end slices, on the box faces, stand for half
    // a slab each (trapezoid rule), so a ray crosses exactly the box's optical depth.
    const double delta = (m == 0 || m == g.slices - 1) ? 0.5 * sh.delta_ray : sh.delta_ray;
    for_each_texel(scene, g, m, with_gradient, [&](int j, int k, const GridSample& s) {
        float* out = rgba + 4 * (size_t(k) * size_t(g.size_u) + size_t(j));
        const Material& mat = table.lookup(s.density, float(s.gradient_length * inv_g));
        if (mat.transparent() || !(delta > 0)) {
            out[0] = out[1] = out[2] = out[3] = 0;
            return;
        }
        const LightTerms lt = mat.needs_lighting() && s.has_gradient
                                  ? light_terms(s.gradient, s.gradient_length, light, light)
                                  : LightTerms{};
        const Rgb q = shade(mat, lt.n_dot_l, lt.n_dot_h);
        const double w = segment_emission_weight(mat.tau, delta);
        out[0] = float(q.r * w);
        out[1] = float(q.g * w);
        out[2] = float(q.b * w);
        out[3] = float(segment_alpha(mat.tau, delta));
    });
}

void integrate_slab(const Scene& scene, const StackGeometry& g, int front, int back,
                    const SliceShading& sh, float* rgba) {
    const SegmentIntegrator& segments = scene.classification->segments();
    const bool with_gradient = scene.gradients != nullptr;
    const double inv_g = inverse_gradient_max(scene);
    LightDirections lights;
    lights.light = lights.half = to_vec3f(sh.light);
    with_sampler(scene, [&](const auto& sampler) {
        tbb::parallel_for(0, g.size_v, [&](int k) {
            for (int j = 0; j < g.size_u; ++j) {
                double pf[3], pb[3];
                texel_voxel(scene, g, front, j, k, pf);
                texel_voxel(scene, g, back, j, k, pb);
                const GridSample f =
                    sampler.sample(Interpolation::Linear, pf[0], pf[1], pf[2], with_gradient);
                const GridSample b =
                    sampler.sample(Interpolation::Linear, pb[0], pb[1], pb[2], with_gradient);
                const RgbaD c = segments.integrate(segment_sample(f, inv_g),
                                                   segment_sample(b, inv_g), sh.delta_ray, lights);
                float* out = rgba + 4 * (size_t(k) * size_t(g.size_u) + size_t(j));
                out[0] = float(c.r), out[1] = float(c.g), out[2] = float(c.b), out[3] = float(c.a);
            }
        });
    });
}

void sample_slice(const Scene& scene, const StackGeometry& g, int m, const Vec3& light, bool lit,
                  float* out) {
    const bool with_gradient = lit && scene.gradients != nullptr;
    const Vec3f l = to_vec3f(light);
    const int channels = lit ? 3 : 1;
    for_each_texel(scene, g, m, with_gradient, [&](int j, int k, const GridSample& s) {
        float* o = out + channels * (size_t(k) * size_t(g.size_u) + size_t(j));
        o[0] = s.density;
        if (lit) {
            const LightTerms lt =
                s.has_gradient ? light_terms(s.gradient, s.gradient_length, l, l) : LightTerms{};
            o[1] = lt.n_dot_l;
            o[2] = lt.n_dot_h;
        }
    });
}

}  // namespace vvis::gl
