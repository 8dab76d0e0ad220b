// CPU renderers against analytic cases first (constant slab, planted maximum, isosurface
// on a sphere, the view convention), then invariances (threads, skipping, step halving).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <memory>

#include "classify/optics.h"
#include "core/error.h"
#include "core/generators.h"
#include "core/metrics.h"
#include "cpu/camera.h"
#include "cpu/projection.h"
#include "cpu/registry.h"
#include "render_test_util.h"

namespace vvis {
namespace {

using test::box_item;

Image render(const std::string& name, const Scene& scene, const View& view, const RenderSettings& s,
             RenderStats* stats = nullptr) {
    register_cpu_renderers();
    return create_renderer(name)->render(scene, view, s, stats);
}

View small_view(int w = 32, int h = 32) {
    View v;
    v.width = w;
    v.height = h;
    return v;
}

// A constant slab: every ray along -Z crosses (nz-1)*sz of constant tau and q.
TEST(CpuRender, ConstantSlabTransmitsExpMinusTauL) {
    const Spacing sp{0.5, 0.5, 0.25};
    Volume v = make_constant({9, 9, 17}, VoxelType::UInt8, 128, sp);
    TransferFunction tf;
    tf.items = {box_item(0.4, 0.6, {0.3f, 0.2f, 0.1f}, 0.7)};
    const Scene scene = prepare_scene(v, tf);
    const double sx = sp.x, tau = 0.7 / sx, L = 16 * sp.z;
    const double expect_alpha = 1 - std::exp(-tau * L);
    const double expect_red = 0.3 / sx * expect_alpha / tau;
    RenderSettings s;
    s.termination_threshold = 1;
    View view = small_view(3, 3);
    view.zoom = 4;  // every pixel inside the slab's face
    for (const char* name : {"raycast-2", "raycast-1", "raycast-preint", "reference"}) {
        for (double step : {1.0, 0.3}) {
            s.step = step;
            const Image img = render(name, scene, view, s);
            const float* p = img.pixel(1, 1);
            EXPECT_NEAR(p[3], expect_alpha, 1e-5) << name << " step " << step;
            EXPECT_NEAR(p[0], expect_red, 1e-5) << name << " step " << step;
        }
    }
}

// A linear ramp along z and a TF whose extinction changes with density: raycast-1's error
// against the reference falls as the step halves; raycast-2 is far closer at every step.
TEST(CpuRender, ErrorFallsAsTheStepHalves) {
    Volume v = make_ramp({17, 17, 65}, VoxelType::Float32, {1, 1, 1}, 0, 0, 1.0);
    TransferFunction tf;
    for (int i = 0; i < 8; ++i)
        tf.items.push_back(
            box_item(i / 8.0, (i + 1) / 8.0, {0.05f * i, 0.1f, 0.3f}, 0.02 * (i + 1)));
    const Scene scene = prepare_scene(v, tf);
    RenderSettings s;
    s.termination_threshold = 1;
    View view = small_view(8, 8);
    view.zoom = 3;
    const Image ref = render("reference", scene, view, s);
    double previous = 1e9;
    for (double step : {4.0, 2.0, 1.0, 0.5}) {
        s.step = step;
        const double e1 = rmse(render("raycast-1", scene, view, s), ref);
        const double e2 = rmse(render("raycast-2", scene, view, s), ref);
        EXPECT_LT(e1, previous) << step;
        EXPECT_LT(e2, 1e-5) << step;  // piecewise-constant boxes on a linear ramp: exact
        previous = e1;
    }
}

TEST(CpuRender, MipFindsAPlantedMaximum) {
    Volume v = make_noise({20, 20, 20}, VoxelType::UInt16, 3, 0, 30000);
    v.voxels<uint16_t>()[v.index(10, 10, 10)] = 60000;
    v.update_value_range();
    const Scene scene = prepare_scene(v, TransferFunction{});
    View view = small_view(1, 1);  // one ray through the centre of the box: (9.5, 9.5, z)
    RenderSettings s;
    s.interpolation = Interpolation::Nearest;
    const Image img = render("mip", scene, view, s);
    EXPECT_NEAR(img.pixel(0, 0)[0], 60000.0 / 65535.0, 1e-6);
    const Image minimum = render("minip", scene, view, s);
    EXPECT_LE(minimum.pixel(0, 0)[0], 30000.0 / 65535.0);
}

// Along a ray through a row of voxel centres, trilinear reconstruction of the distance to
// an integer centre is exactly piecewise linear, so the refined hit must lie on the radius.
TEST(CpuRender, IsosurfaceHitOnASphereLiesOnTheRadius) {
    const int n = 41;
    const double c = 20, radius = 13.37;
    Volume v({n, n, n}, VoxelType::Float32);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                v.voxels<float>()[v.index(i, j, k)] =
                    float(std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c)));
    v.update_value_range();  // 0 .. max distance
    SceneOptions with_gradients;
    with_gradients.need_gradients = true;
    const Scene scene = prepare_scene(v, TransferFunction{}, with_gradients);
    RenderSettings s;
    s.isovalue = (radius - v.value_min()) / (v.value_max() - v.value_min());
    const Vec3 centre{c, c, c};
    const Vec3 dirs[6] = {{0, 0, -1}, {0, 0, 1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
    for (const Vec3& d : dirs) {
        const Vec3 origin = centre - d * 30.0;
        double t0, t1, t;
        ASSERT_TRUE(clip_to_box(origin, d, scene.box_max, &t0, &t1));
        ASSERT_TRUE(find_isosurface(scene, s, origin, d, t0, t1, 1.0, &t));
        const double r = ((origin + d * t) - centre).length();
        EXPECT_NEAR(r, radius, 1e-3);
    }
}

// A marker voxel at +X, +Y, +Z corner region: where the view convention puts it.
TEST(CpuRender, OrientationFollowsTheViewConvention) {
    const int n = 21;
    Volume v({n, n, n}, VoxelType::UInt8);
    v.voxels<uint8_t>()[v.index(17, 15, 10)] = 255;  // right (+X) and up (+Y) of the centre
    v.update_value_range();
    const Scene scene = prepare_scene(v, TransferFunction{});
    RenderSettings s;
    View view = small_view(60, 60);
    const auto brightest = [&](const View& vw, int* bx, int* by) {
        const Image img = render("mip", scene, vw, s);
        float best = -1;
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x)
                if (img.pixel(x, y)[0] > best) best = img.pixel(x, y)[0], *bx = x, *by = y;
    };
    int x, y;
    // Azimuth 0: looking along -Z, +X right, +Y up (row 0 at the top).
    brightest(view, &x, &y);
    EXPECT_GT(x, 30);
    EXPECT_LT(y, 30);
    // Azimuth 90: the camera sits on +X looking along -X; +Z is to the left... so +X
    // points at the camera and the marker's +Y still shows up; its z = centre.
    view.azimuth = 90;
    brightest(view, &x, &y);
    EXPECT_NEAR(x, 30, 2);
    EXPECT_LT(y, 30);
    // Elevation 90: looking down -Y from above, +X right, -Z up.
    view.azimuth = 0;
    view.elevation = 90;
    brightest(view, &x, &y);
    EXPECT_GT(x, 30);
    EXPECT_NEAR(y, 30, 2);
}

TEST(CpuRender, ImagesDoNotDependOnTheThreadCount) {
    const Volume v = make_marschner_lobb(24);
    TransferFunction tf;
    tf.items = {box_item(0.4, 0.7, {0.2f, 0.3f, 0.4f}, 0.8, {0.5f, 0.5f, 0.5f})};
    const Scene scene = prepare_scene(v, tf);
    View view = small_view(40, 30);
    view.azimuth = 33;
    view.elevation = 21;
    RenderSettings s;
    s.step = 0.5;
    register_cpu_renderers();
    for (const std::string& name : renderer_names("cpu")) {
        Image one, two;
        {
            tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
            one = render(name, scene, view, s);
        }
        {
            tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
            two = render(name, scene, view, s);
        }
        ASSERT_EQ(one.rgba.size(), two.rgba.size());
        EXPECT_EQ(std::memcmp(one.rgba.data(), two.rgba.data(), one.rgba.size() * sizeof(float)), 0)
            << name;
    }
}

TEST(CpuRender, ANewTfReusesTheBricksOfThePreviousScene) {
    const Volume v = make_sphere({40, 36, 32}, VoxelType::UInt8, 10, 200, 0, 2);
    TransferFunction a, b;
    a.items = {box_item(0.3, 1.0, {0.4f, 0.3f, 0.2f}, 0.6, {0.6f, 0.6f, 0.6f})};
    b.items = {box_item(0.5, 1.0, {0.1f, 0.3f, 0.5f}, 0.9, {0.6f, 0.6f, 0.6f})};
    SceneOptions so;
    so.need_gradients = true;
    const auto first = std::make_shared<const Scene>(prepare_scene(v, a, so));
    // The viewer's path: the same gradients and the previous scene.
    so.gradients = first->gradients;
    so.previous = first;
    const Scene second = prepare_scene(v, b, so);
    EXPECT_EQ(second.gradients, first->gradients);
    EXPECT_EQ(second.bricks, first->bricks) << "the TF does not change the bricks";
    // The same as built afresh: visibility and leaps, and so the image.
    SceneOptions fresh_options;
    fresh_options.need_gradients = true;
    const Scene fresh = prepare_scene(v, b, fresh_options);
    EXPECT_EQ(second.brick_visible, fresh.brick_visible);
    EXPECT_EQ(second.brick_leap, fresh.brick_leap);
    // Other gradients (another filter) or another brick size: new bricks.
    SceneOptions other = so;
    other.gradient_filter = GradientFilter::FourthOrder;
    EXPECT_NE(prepare_scene(v, b, other).bricks, first->bricks);
    other = so;
    other.brick_size = 4;
    EXPECT_NE(prepare_scene(v, b, other).bricks, first->bricks);
    // A previous scene without gradients cannot give gradient ranges to one that has them.
    TransferFunction unlit;  // emission and absorption only: no gradients needed
    unlit.items = {box_item(0.3, 1.0, {0.4f, 0.3f, 0.2f}, 0.6)};
    const auto plain = std::make_shared<const Scene>(prepare_scene(v, unlit));
    ASSERT_EQ(plain->gradients, nullptr);
    other = so;
    other.previous = plain;
    EXPECT_NE(prepare_scene(v, b, other).bricks, plain->bricks);
}

TEST(CpuRender, SkippingChangesTheWorkNotTheImage) {
    // A sparse scene: a small sphere in a big empty volume, TF visible only on it.
    const Volume v = make_sphere({48, 40, 36}, VoxelType::UInt8, 8, 200, 0, 2);
    TransferFunction tf;
    tf.items = {box_item(0.3, 1.0, {0.4f, 0.3f, 0.2f}, 0.6, {0.6f, 0.6f, 0.6f})};
    const Scene scene = prepare_scene(v, tf);
    View view = small_view(48, 48);
    view.azimuth = 25;
    view.elevation = -17;
    RenderSettings s;
    s.step = 0.7;
    s.hit_threshold = 0.3;
    s.isovalue = 0.3;
    for (const char* name :
         {"raycast-1", "raycast-2", "raycast-preint", "first-hit", "iso", "reference"}) {
        RenderStats with, without;
        s.empty_space_skipping = true;
        const Image a = render(name, scene, view, s, &with);
        s.empty_space_skipping = false;
        const Image b = render(name, scene, view, s, &without);
        EXPECT_GT(with.bricks_skipped, 0) << name;
        EXPECT_LT(with.samples, without.samples) << name;
        EXPECT_LE(max_abs_error(a, b), 1e-6) << name;
        double alpha = 0;
        for (size_t i = 3; i < a.rgba.size(); i += 4) alpha = std::max(alpha, double(a.rgba[i]));
        EXPECT_GT(alpha, 0.1) << name << ": the sphere must be visible";
    }
}

// A constant gradient is the largest everywhere: interpolated lengths can round above the
// field's max_length, and a box whose gradient range ends at 1 must still hold them (it
// dropped them in raycast-2 and reference once the gradients were stored as halves: a
// 2^3 ramp lost 15 % of its alpha). The same image as a box reaching 1.01.
TEST(CpuRender, ABoxUpToTheLargestGradientHoldsAConstantGradient) {
    register_cpu_renderers();
    for (const Dims& dims : {Dims{2, 2, 2}, Dims{32, 32, 32}}) {
        const Volume v = make_ramp(dims, VoxelType::UInt8, {1, 1, 1}, 255.0 / dims.x, 0, 0);
        TransferFunction to1, beyond;
        TfItem item = box_item(0.05, 1.0, {0.3f, 0.2f, 0.1f}, 0.4, {0.5f, 0.5f, 0.5f});
        to1.items = {item};
        std::get<BoxItem>(item.shape).gradient.max = 1.01;
        beyond.items = {item};
        SceneOptions so;
        so.need_gradients = true;
        View view = small_view(24, 24);
        view.azimuth = 30;
        view.elevation = 20;
        for (const char* name : {"raycast-1", "raycast-2", "reference"}) {
            const Image a = render(name, prepare_scene(v, to1, so), view, RenderSettings{});
            const Image b = render(name, prepare_scene(v, beyond, so), view, RenderSettings{});
            EXPECT_LE(max_abs_error(a, b), 1e-6) << name << " " << dims.x;
        }
    }
}

TEST(CpuRender, EarlyTerminationErrorIsBoundedByOneMinusThreshold) {
    const Volume v = make_constant({9, 9, 33}, VoxelType::UInt8, 200);
    TransferFunction tf;
    tf.items = {box_item(0.0, 1.0, {0.5f, 0.5f, 0.5f}, 0.5)};
    const Scene scene = prepare_scene(v, tf);
    View view = small_view(4, 4);
    view.zoom = 3;
    RenderSettings s;
    s.termination_threshold = 1;
    const Image full = render("raycast-2", scene, view, s);
    s.termination_threshold = 0.95;
    RenderStats st;
    const Image early = render("raycast-2", scene, view, s, &st);
    EXPECT_GT(st.rays_terminated, 0);
    // Colour values are per unit opacity at most 0.5/0.5 = 1 here, so the colour error is
    // bounded by the transmittance left, 1 - threshold.
    EXPECT_LE(max_abs_error(full, early), 1 - 0.95);
    EXPECT_GT(max_abs_error(full, early), 0.0);
}

TEST(CpuRender, BrightnessScalesColourOnly) {
    const Volume v = make_constant({5, 5, 5}, VoxelType::UInt8, 200);
    TransferFunction tf;
    tf.items = {box_item(0.0, 1.0, {0.1f, 0.1f, 0.1f}, 0.2)};
    const Scene scene = prepare_scene(v, tf);
    RenderSettings s;
    const Image a = render("raycast-2", scene, small_view(4, 4), s);
    s.brightness = 255;
    const Image b = render("raycast-2", scene, small_view(4, 4), s);
    EXPECT_NEAR(b.pixel(2, 2)[0], 255.0 / 128.0 * a.pixel(2, 2)[0], 1e-6);
    EXPECT_EQ(b.pixel(2, 2)[3], a.pixel(2, 2)[3]);
}

TEST(CpuRender, RegistryListsEveryRendererAndRejectsUnknownNames) {
    register_cpu_renderers();
    const std::vector<std::string> names = renderer_names("cpu");
    for (const char* expected : {"raycast-1", "raycast-2", "raycast-preint", "mip", "minip", "xray",
                                 "first-hit", "iso", "reference"})
        EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
    try {
        create_renderer("raycast-9");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("raycast-2"), std::string::npos);
    }
    RenderSettings bad;
    bad.step = 0;
    EXPECT_THROW(bad.validate(), InputError);
}

TEST(CpuRender, ReferenceOnTheAnalyticFieldIsCloseToTheGrid) {
    const Volume v = make_marschner_lobb(41);
    TransferFunction tf;
    TfItem it;
    CurveItem c;
    c.points = {{0.44, {1, 1, 1}, 0.0}, {0.56, {1, 1, 1}, 0.3}};
    c.shading = {0.2, 0.7, 0.3, 20};
    it.shape = c;
    tf.items = {it};
    const Scene scene = prepare_scene(v, tf);
    View view = small_view(24, 24);
    view.elevation = 30;
    RenderSettings s;
    s.step = 1.0 / 16;
    const Image grid = render("reference", scene, view, s);
    s.analytic = "ml";
    const Image analytic = render("reference", scene, view, s);
    // The grid misses the fine ripples, but the images agree broadly (and differ).
    const double e = rmse(grid, analytic);
    EXPECT_GT(e, 1e-4);
    EXPECT_LT(e, 0.15);
}

}  // namespace
}  // namespace vvis

namespace vvis {
namespace {

// Regression cases from review: each once changed the image when skipping was on.
void expect_skipping_exact(const Scene& scene, const View& view, RenderSettings s,
                           std::initializer_list<const char*> names, const char* what) {
    for (const char* name : names) {
        s.empty_space_skipping = true;
        RenderStats st;
        const Image a = render(name, scene, view, s, &st);
        s.empty_space_skipping = false;
        const Image b = render(name, scene, view, s);
        EXPECT_LE(max_abs_error(a, b), 1e-6) << what << ": " << name;
    }
}

TEST(CpuRender, SkippingIsExactWhereASegmentEntersAnEmptyBrick) {
    // Density rises along z; the first bricks are invisible, the segment entering the
    // visible region starts in them (step 2, and step 1 with a finer z spacing).
    for (const auto& [step, sz] : {std::pair{2.0, 1.0}, std::pair{1.0, 0.5}}) {
        const Volume v = make_ramp({12, 12, 64}, VoxelType::UInt8, {1, 1, sz}, 0, 0, 4.0 / sz);
        TransferFunction tf;
        tf.items = {box_item(0.26, 1.0, {0.2f, 0.2f, 0.2f}, 0.02)};
        const Scene scene = prepare_scene(v, tf);
        View view = small_view(8, 8);
        view.azimuth = 180;  // looking along +Z, from the empty end
        view.zoom = 3;
        RenderSettings s;
        s.step = step;
        expect_skipping_exact(scene, view, s, {"raycast-1", "raycast-2", "raycast-preint"}, "ramp");
    }
}

TEST(CpuRender, SkippingIsExactForLowGradientItemsBetweenOppositeGradients) {
    Volume v({32, 32, 32}, VoxelType::UInt8);
    for (int k = 0; k < 32; ++k)
        for (int j = 0; j < 32; ++j)
            for (int i = 0; i < 32; ++i)
                v.voxels<uint8_t>()[v.index(i, j, k)] = ((i / 2) % 2) ? 255 : 0;
    v.update_value_range();
    TransferFunction tf;
    TfItem it = box_item(0.0, 1.0, {0.3f, 0.3f, 0.3f}, 0.5);
    std::get<BoxItem>(it.shape).gradient = {0.0, 0.3};
    tf.items = {it};
    const Scene scene = prepare_scene(v, tf);
    View view = small_view(25, 24);
    view.zoom = 2;
    RenderSettings s;
    s.step = 0.5;
    expect_skipping_exact(scene, view, s, {"raycast-1", "raycast-2"}, "stripes");
}

TEST(CpuRender, SkippingAgreesWithTheNearestBinOfTheMaterialTable) {
    const Volume v = make_constant({12, 12, 12}, VoxelType::UInt16, 12747);  // density 0.194507
    TransferFunction tf;
    tf.items = {box_item(0.1955, 0.21, {0.5f, 0.5f, 0.5f}, 0.8)};
    const Scene scene = prepare_scene(v, tf);
    View view = small_view(6, 6);
    view.zoom = 2;
    expect_skipping_exact(scene, view, RenderSettings{}, {"raycast-1"}, "16-bit");
}

// A run of empty bricks costs two samples, whichever way the ray crosses it: a thin shell on
// the 64^3 test sphere, seen along -z and along +z (before, positions on a brick's lower
// face belonged to the brick being left, so each empty brick cost one sample more looking
// along -z: here 14080 samples against 11766, 1.20x). Images as without skipping, at those
// views and an oblique one.
TEST(CpuRender, SkippingCostsTheSameInBothDirections) {
    const Volume v = make_test_sphere(64);
    TfItem it;
    CurveItem c;
    c.points = {{0.44, {1, 1, 1}, 0.0}, {0.5, {1, 0.8f, 0.6f}, 0.3}, {0.56, {1, 1, 1}, 0.0}};
    it.shape = c;
    TransferFunction tf;
    tf.items = {it};
    const Scene scene = prepare_scene(v, tf);
    for (const char* name : {"raycast-2", "raycast-preint"}) {
        int64_t samples[2] = {0, 0};
        for (int i = 0; i < 2; ++i) {
            View view = small_view(32, 32);
            view.azimuth = i == 0 ? 0 : 180;
            RenderStats st;
            render(name, scene, view, RenderSettings{}, &st);
            samples[i] = st.samples;
            expect_skipping_exact(scene, view, RenderSettings{}, {name}, "shell");
        }
        EXPECT_LT(
            double(std::max(samples[0], samples[1])) / double(std::min(samples[0], samples[1])),
            1.1)
            << name << ": " << samples[0] << " against " << samples[1];
        std::printf("%s: %lld against %lld samples\n", name, (long long)samples[0],
                    (long long)samples[1]);
        expect_skipping_exact(scene, test::view_at(33, 21, 32), RenderSettings{}, {name},
                              "oblique");
    }
}

TEST(CpuRender, SegmentIntegrationSeesEveryItem) {
    const Volume v = make_constant({8, 8, 8}, VoxelType::UInt8, 200);
    TransferFunction tf;
    for (int i = 0; i < 40; ++i) tf.items.push_back(box_item(0.0, 0.01, {1, 1, 1}, 1.0));
    tf.items.push_back(box_item(0.5, 1.0, {0.5f, 0.5f, 0.5f}, 2.0));  // item 41 covers the data
    const Scene scene = prepare_scene(v, tf);
    View view = small_view(4, 4);
    view.zoom = 3;
    for (const char* name : {"raycast-1", "raycast-2", "reference"}) {
        const Image img = render(name, scene, view, RenderSettings{});
        EXPECT_GT(img.pixel(2, 2)[3], 0.99) << name;
    }
}

// mip, minip and xray show densities: a lit TF's gradients (16 bytes per voxel) are not made
// for them; iso makes its own normals' gradients.
TEST(CpuRender, RenderersThatIgnoreTheTfDoNotPayForItsGradients) {
    const Volume v = make_marschner_lobb(16);
    register_cpu_renderers();
    for (const char* name : {"mip", "minip", "xray", "iso", "first-hit", "raycast-1"}) {
        const std::unique_ptr<Renderer> r = create_renderer(name);
        SceneOptions so;
        so.need_gradients = r->needs_gradients();
        so.tf_gradients = r->uses_transfer_function();
        const Scene scene = prepare_scene(v, test::ramp_tf(0.3), so);  // lit
        const bool tf_free = std::string(name) == "mip" || std::string(name) == "minip" ||
                             std::string(name) == "xray";
        EXPECT_EQ(scene.gradients == nullptr, tf_free) << name;
        EXPECT_EQ(r->uses_transfer_function(),
                  std::string(name) == "first-hit" || std::string(name) == "raycast-1")
            << name;
    }
}

// iso's stats count the densities it evaluated, the bisection's included (they said 0).
TEST(CpuRender, IsoReportsTheSamplesItTook) {
    const Volume v = make_test_sphere(32);
    SceneOptions so;
    so.need_gradients = true;  // iso's normals
    const Scene scene = prepare_scene(v, test::ramp_tf(0.3), so);
    RenderSettings s;
    s.isovalue = 0.5;
    RenderStats st;
    render("iso", scene, small_view(16, 16), s, &st);
    EXPECT_GT(st.rays_terminated, 0);     // rays that hit the sphere
    EXPECT_GT(st.samples, 16 * st.rays);  // a march of many samples per ray
}

TEST(CpuRender, BadViewsAreRejected) {
    const Volume v = make_constant({4, 4, 4}, VoxelType::UInt8, 10);
    const Scene scene = prepare_scene(v, TransferFunction{});
    View view = small_view(4, 4);
    view.zoom = 0;
    EXPECT_THROW(render("raycast-1", scene, view, RenderSettings{}), InputError);
    view.zoom = 1;
    view.perspective = true;
    view.field_of_view = 180;
    EXPECT_THROW(render("mip", scene, view, RenderSettings{}), InputError);
}

}  // namespace
}  // namespace vvis
