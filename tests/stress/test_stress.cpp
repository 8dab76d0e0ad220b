// Numerical stability under stress (issue 8): >= 10 000 seeded random cases over transfer
// functions (absorptivity 0 .. 1e6, emission 0 .. 1e3, tiny and huge overlapping items),
// steps (1e-4 .. 8), volumes (constant, noise, 16-bit extremes, float with NaN and +-Inf
// voxels) and views (axis-aligned, 45 degrees, random, perspective with the eye inside the
// volume). Every image must be finite with alpha in [0, 1] and colour >= 0.
// Non-finite float voxels follow the documented rule (core/gradient.h, density_of): NaN is
// density 0, and so are +-Inf; they never reach a renderer as NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/generators.h"
#include "core/metrics.h"
#include "cpu/registry.h"

namespace vvis {
namespace {

double log_uniform(std::mt19937_64& rng, double lo, double hi) {
    std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
    return std::exp(u(rng));
}

Volume random_volume(std::mt19937_64& rng) {
    std::uniform_int_distribution<int> dim(2, 12), kind(0, 3);
    const Dims d{dim(rng), dim(rng), dim(rng)};
    std::uniform_real_distribution<double> sp(0.1, 10);
    const Spacing spacing{sp(rng), sp(rng), sp(rng)};
    Volume v;
    switch (kind(rng)) {
        case 0:
            v = make_constant(d, VoxelType::UInt8, double(rng() % 256), spacing);
            break;
        case 1:
            v = make_noise(d, VoxelType::UInt8, rng(), 0, 255);
            break;
        case 2: {  // 16-bit extremes
            v = Volume(d, VoxelType::UInt16, spacing);
            for (int64_t i = 0; i < v.voxel_count(); ++i)
                v.voxels<uint16_t>()[i] = (rng() & 1) ? 65535 : 0;
            break;
        }
        default: {  // float with NaN and infinities
            v = make_noise(d, VoxelType::Float32, rng(), -1e3, 1e3);
            float* p = v.voxels<float>();
            const float specials[] = {std::numeric_limits<float>::quiet_NaN(),
                                      std::numeric_limits<float>::infinity(),
                                      -std::numeric_limits<float>::infinity(), 3e38f, -3e38f};
            for (int k = 0; k < 1 + int(rng() % 6); ++k)
                p[rng() % uint64_t(v.voxel_count())] = specials[rng() % 5];
            break;
        }
    }
    v.set_spacing(spacing);
    v.update_value_range();
    return v;
}

TransferFunction random_tf(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0, 1);
    TransferFunction tf;
    const int items = 1 + int(rng() % 6);
    for (int i = 0; i < items; ++i) {
        TfItem it;
        it.enabled = rng() % 5 != 0;
        const double a = u(rng), w = (rng() % 3 == 0) ? 1e-6 * u(rng) : u(rng);  // tiny or wide
        const int kind = int(rng() % 3);
        if (kind == 0) {
            BoxItem b;
            b.density = {a, std::min(1.0, a + w)};
            b.gradient = {0, rng() % 2 ? 1.0 : u(rng)};
            const auto c = [&] {
                return float(rng() % 4 == 0 ? 0.0 : log_uniform(rng, 1e-6, 1e3));
            };
            b.emissive = {c(), c(), c()};
            b.diffuse = {c(), c(), c()};
            b.specular = {c(), c(), c()};
            b.glossiness = log_uniform(rng, 1e-3, 500);
            b.absorptivity = rng() % 5 == 0 ? 0.0 : log_uniform(rng, 1e-6, 1e6);
            it.shape = b;
        } else if (kind == 1) {
            CurveItem c;
            double d = a;
            for (int p = 0; p < 1 + int(rng() % 4); ++p) {
                c.points.push_back(
                    {d, {float(u(rng)), float(u(rng)), float(u(rng))}, rng() % 3 ? u(rng) : 1.0});
                d = std::min(1.0, d + w * u(rng));
            }
            c.shading = {u(rng), u(rng), u(rng), log_uniform(rng, 1e-3, 500)};
            it.shape = c;
        } else {
            TriangleItem t;
            t.density = a;
            t.half_width = w;
            t.gradient_min = u(rng) * 0.5;
            t.gradient_max = t.gradient_min + 1e-6 + u(rng);
            t.ramp = rng() % 2;
            t.opacity = rng() % 3 ? u(rng) : 1.0;
            it.shape = t;
        }
        tf.items.push_back(it);
    }
    tf.validate("stress");
    return tf;
}

View random_view(std::mt19937_64& rng) {
    View v;
    v.width = 2 + int(rng() % 6);
    v.height = 2 + int(rng() % 6);
    std::uniform_real_distribution<double> angle(-180, 180);
    switch (rng() % 4) {
        case 0:
            v.azimuth = 90.0 * double(rng() % 4), v.elevation = 90.0 * (double(rng() % 3) - 1);
            break;
        case 1:
            v.azimuth = 45, v.elevation = 45;
            break;
        case 2:
            v.azimuth = angle(rng), v.elevation = angle(rng) / 2;
            break;
        default:  // perspective, the eye inside the volume
            v.perspective = true;
            v.field_of_view = 20 + double(rng() % 120);
            v.zoom = 5 + double(rng() % 50);
            v.azimuth = angle(rng);
            break;
    }
    return v;
}

void expect_sane(const Image& img, const std::string& what) {
    for (size_t i = 0; i < img.rgba.size(); i += 4) {
        for (int c = 0; c < 4; ++c)
            ASSERT_TRUE(std::isfinite(img.rgba[i + c])) << what << " channel " << c;
        ASSERT_GE(img.rgba[i + 3], 0.0f) << what;
        ASSERT_LE(img.rgba[i + 3], 1.0f + 1e-6f) << what;
        for (int c = 0; c < 3; ++c) ASSERT_GE(img.rgba[i + c], 0.0f) << what;
    }
}

TEST(Stress, TenThousandRandomCasesStayFinite) {
    register_cpu_renderers();
    const std::vector<std::string> names = renderer_names("cpu");
    std::mt19937_64 rng(20261214);
    int cases = 0;
    while (cases < 10000) {
        const Volume v = random_volume(rng);
        const TransferFunction tf = random_tf(rng);
        SceneOptions so;
        so.need_gradients = true;
        const Scene scene = prepare_scene(v, tf, so);
        for (int k = 0; k < 10 && cases < 10000; ++k, ++cases) {
            const std::string& name = names[rng() % names.size()];
            RenderSettings s;
            // Tiny steps are rare and get tiny images, so the suite stays within a minute.
            View view = random_view(rng);
            s.step = rng() % 50 == 0 ? log_uniform(rng, 1e-4, 1e-2) : log_uniform(rng, 1e-2, 8);
            if (s.step < 1e-2) view.width = view.height = 2;
            if (name == "shearwarp") view.perspective = false;  // orthographic only (says so)
            s.interpolation = Interpolation(rng() % 3);
            s.termination_threshold =
                rng() % 3 == 0 ? 1.0 : 0.5 + 0.5 * double(rng() % 1000) / 1000;
            s.empty_space_skipping = rng() % 2;
            s.isovalue = s.hit_threshold = double(rng() % 1000) / 1000;
            const Image img = create_renderer(name)->render(scene, view, s, nullptr);
            expect_sane(img, name + " case " + std::to_string(cases));
            if (HasFatalFailure()) return;
        }
    }
}

// The error against the reference does not grow as the step halves, within an RMSE of
// epsilon = 0.01: raycast-2's only error is the reconstruction along the ray, which for
// random TFs with items thinner than a step can be a little larger at one step than at
// the next coarser one (measured: 0.0041 at step 0.5, 0.0068 at 0.25 in one case).
TEST(Stress, ErrorDoesNotGrowAsTheStepHalves) {
    register_cpu_renderers();
    std::mt19937_64 rng(7);
    for (int c = 0; c < 40; ++c) {
        const Volume v = make_noise({8, 8, 8}, VoxelType::UInt8, rng(), 0, 255);
        const TransferFunction tf = random_tf(rng);
        const Scene scene = prepare_scene(v, tf);
        View view;
        view.width = view.height = 6;
        view.azimuth = 30, view.elevation = 20;
        RenderSettings s;
        s.termination_threshold = 1;
        const Image ref = create_renderer("reference")->render(scene, view, s, nullptr);
        double previous = 1e30;
        for (double step : {2.0, 1.0, 0.5, 0.25}) {
            s.step = step;
            const double e =
                rmse(create_renderer("raycast-2")->render(scene, view, s, nullptr), ref);
            EXPECT_LE(e, previous + 0.01) << "case " << c << " step " << step;
            previous = e;
        }
    }
}

// Early termination at threshold T changes each pixel by at most (1 - T) times the largest
// colour the rest of the ray could add (bounded by the full render's colour range).
TEST(Stress, EarlyTerminationErrorIsBounded) {
    register_cpu_renderers();
    std::mt19937_64 rng(11);
    for (int c = 0; c < 100; ++c) {
        const Volume v = make_constant({6, 6, 24}, VoxelType::UInt8, double(rng() % 256));
        TransferFunction tf;
        TfItem it;
        BoxItem b;
        b.density = {0, 1};
        b.gradient = {0, 1};
        const float e = float(double(rng() % 1000) / 100);
        b.emissive = {e, e, e};
        b.absorptivity = log_uniform(rng, 1e-2, 1e2);
        it.shape = b;
        tf.items = {it};
        const Scene scene = prepare_scene(v, tf);
        View view;
        view.width = view.height = 3;
        view.zoom = 3;
        RenderSettings s;
        s.termination_threshold = 1;
        const Image full = create_renderer("raycast-2")->render(scene, view, s, nullptr);
        s.termination_threshold = 0.9 + 0.1 * double(rng() % 100) / 100;
        const Image early = create_renderer("raycast-2")->render(scene, view, s, nullptr);
        // Colour per unit opacity is emissive / absorptivity for a constant box.
        const double per_alpha = e / b.absorptivity;
        EXPECT_LE(max_abs_error(full, early),
                  (1 - s.termination_threshold) * per_alpha * (1 + 1e-5) + 1e-7)
            << c;
    }
}

}  // namespace
}  // namespace vvis
