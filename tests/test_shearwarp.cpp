// shearwarp against the reference at axis-aligned, oblique and exactly diagonal views (with
// stated PSNR), the constant slab, thread invariance, every pixel written, the options, the
// footprint and the warp (the encodings and what is kept per TF: test_shearwarp_rle.cpp).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/generators.h"
#include "core/metrics.h"
#include "cpu/registry.h"
#include "cpu/shearwarp.h"
#include "cpu/shearwarp_warp.h"
#include "render_test_util.h"

namespace vvis {
namespace {

TfItem box(double d0, double d1, Rgb emissive, double absorptivity, Rgb diffuse = {}) {
    return test::box_item(d0, d1, emissive, absorptivity, diffuse);
}

using test::ramp_tf;
using test::view_at;

Image reference(const Scene& scene, const View& view) {
    register_cpu_renderers();
    RenderSettings s;
    s.step = 0.25;  // fine enough for a yardstick at these sizes
    return create_renderer("reference")->render(scene, view, s, nullptr);
}

TEST(ShearWarp, ConstantSlabTransmitsExpMinusTauL) {
    const Spacing sp{0.5, 0.5, 0.25};
    Volume v = make_constant({9, 9, 17}, VoxelType::UInt8, 128, sp);
    TransferFunction tf;
    tf.items = {box(0.4, 0.6, {0.3f, 0.2f, 0.1f}, 0.7)};
    const Scene scene = prepare_scene(v, tf);
    const double tau = 0.7 / sp.x, L = 16 * sp.z;
    const double alpha = 1 - std::exp(-tau * L);
    RenderSettings s;
    s.termination_threshold = 1;
    View view = view_at(0, 0, 3);
    view.zoom = 4;
    ShearWarpRenderer r;
    for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest}) {
        s.interpolation = interp;
        const Image img = r.render(scene, view, s, nullptr);
        EXPECT_NEAR(img.pixel(1, 1)[3], alpha, 1e-5);
        EXPECT_NEAR(img.pixel(1, 1)[0], 0.3 / sp.x * alpha / tau, 1e-5);
    }
}

// The smooth test sphere with a lit ramp TF: PSNR against the reference (same grid, step
// 1/4). Measured: 34.0 dB axis-aligned, 35.8-36.8 dB oblique (linear); nearest 36.7 dB.
TEST(ShearWarp, MatchesTheReferenceAtAxisAlignedAndObliqueViews) {
    const Volume v = make_test_sphere(40);
    const Scene scene = prepare_scene(v, ramp_tf(0.5));
    ShearWarpRenderer r;
    RenderSettings s;
    struct Case {
        double azimuth, elevation, min_psnr;
    };
    for (const Case& c : {Case{0, 0, 32}, Case{90, 0, 32}, Case{0, 90, 32}, Case{30, 20, 34},
                          Case{-130, -35, 34}}) {
        const View view = view_at(c.azimuth, c.elevation);
        const Image ref = reference(scene, view);
        s.interpolation = Interpolation::Linear;
        EXPECT_GT(psnr(r.render(scene, view, s, nullptr), ref), c.min_psnr)
            << "azimuth " << c.azimuth << " elevation " << c.elevation;
        s.interpolation = Interpolation::Nearest;
        EXPECT_GT(psnr(r.render(scene, view, s, nullptr), ref), c.min_psnr - 4)
            << "nearest, azimuth " << c.azimuth << " elevation " << c.elevation;
    }
}

// Azimuth 45 (x and z tie) and azimuth 45, elevation 35.26 (all three tie). The image has no
// holes (no empty pixel where the reference is mostly opaque) and matches the views a hair
// to either side.
TEST(ShearWarp, ExactDiagonalRendersWithoutGaps) {
    const Volume v = make_test_sphere(32);
    TransferFunction tf;
    tf.items = {box(0.2, 1.0, {0.5f, 0.4f, 0.3f}, 0.3)};
    const Scene scene = prepare_scene(v, tf);
    ShearWarpRenderer r;
    RenderSettings s;
    const double diagonal = std::atan(1 / std::sqrt(2.0)) * 180 / 3.14159265358979323846;
    for (double el : {0.0, diagonal}) {
        const View view = view_at(45, el, 64);
        const Image img = r.render(scene, view, s, nullptr);
        const Image ref = reference(scene, view);
        int holes = 0;
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x)
                if (ref.pixel(x, y)[3] > 0.5f && img.pixel(x, y)[3] < 0.1f) ++holes;
        EXPECT_EQ(holes, 0) << "elevation " << el;
        // Measured 26.6 dB (46.2 dB without the hard TF edge at grazing rays).
        EXPECT_GT(psnr(img, ref), 25) << "elevation " << el;
        for (double d : {-1e-3, 1e-3}) {
            const Image near = r.render(scene, view_at(45 + d, el + d, 64), s, nullptr);
            EXPECT_GT(psnr(img, near), 30) << "elevation " << el << " offset " << d;
        }
    }
}

TEST(ShearWarp, ImagesDoNotDependOnTheThreadCount) {
    const Volume v = make_marschner_lobb(32);
    const Scene scene = prepare_scene(v, ramp_tf(0.3));
    RenderSettings s;
    for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest}) {
        s.interpolation = interp;
        for (const View& view : {view_at(33, 21, 80), view_at(200, -60, 80)}) {
            Image one, two;
            {
                tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
                ShearWarpRenderer r;
                one = r.render(scene, view, s, nullptr);
            }
            {
                tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
                ShearWarpRenderer r;
                two = r.render(scene, view, s, nullptr);
            }
            EXPECT_EQ(
                std::memcmp(one.rgba.data(), two.rgba.data(), one.rgba.size() * sizeof(float)), 0);
        }
    }
}

// The image comes without a zero fill (the warp writes every pixel), and a freed image's
// block is handed out again (core/memory.h): a buffer full of NaN from a previous frame
// must leave no trace, around the volume's footprint as much as inside it.
TEST(ShearWarp, WritesEveryPixelOfAReusedImageBuffer) {
    const Volume v = make_marschner_lobb(24);
    const Scene scene = prepare_scene(v, ramp_tf(0.3));
    RenderSettings s;
    for (const View& view : {view_at(0, 0, 512), view_at(33, 21, 512), view_at(45, 35.26, 512)}) {
        ShearWarpRenderer r;
        const Image clean = r.render(scene, view, s, nullptr);
        size_t background = 0;
        for (size_t i = 3; i < clean.rgba.size(); i += 4) background += clean.rgba[i] == 0;
        EXPECT_GT(background, clean.pixel_count() / 10);  // the footprint does not fill it
        {
            Image dirty(view.width, view.height);  // 4 MiB: a large block
            std::fill(dirty.rgba.begin(), dirty.rgba.end(), std::nanf(""));
        }
        const Image again = r.render(scene, view, s, nullptr);
        size_t nan = 0;
        for (float x : again.rgba) nan += std::isnan(x);
        EXPECT_EQ(nan, 0u);
        EXPECT_EQ(
            std::memcmp(clean.rgba.data(), again.rgba.data(), clean.rgba.size() * sizeof(float)),
            0);
    }
}

// The registry's renderer takes its options from each render's settings (the command line
// and the viewer pass them so), and the image is the one a renderer with those options fixed
// renders; a renderer constructed with options keeps them whatever the settings say.
TEST(ShearWarp, OptionsComeWithTheSettings) {
    register_cpu_renderers();
    const Volume v = make_marschner_lobb(24);
    const Scene scene = prepare_scene(v, ramp_tf(0.5));
    const View view = view_at(30, 30, 48);
    auto from_registry = create_renderer("shearwarp");
    RenderSettings s;
    s.shearwarp.min_opacity = 0.05;
    s.shearwarp.intermediate_scale = 2;
    RenderStats a, b, c;
    const Image ia = from_registry->render(scene, view, s, &a);
    ShearWarpRenderer fixed({0.05, 2});
    const Image ib = fixed.render(scene, view, RenderSettings{}, &b);
    EXPECT_EQ(a.samples, b.samples);
    EXPECT_EQ(ia.rgba, ib.rgba);
    // Back to the defaults: the cached encodings of min-opacity 0.05 are not reused.
    const Image ic = from_registry->render(scene, view, RenderSettings{}, &c);
    ShearWarpRenderer exact;
    RenderStats d;
    EXPECT_EQ(ic.rgba, exact.render(scene, view, RenderSettings{}, &d).rgba);
    EXPECT_EQ(c.samples, d.samples);
    EXPECT_NE(c.samples, a.samples);
    RenderSettings bad;
    bad.shearwarp.min_opacity = -0.1;
    EXPECT_THROW(from_registry->render(scene, view, bad, nullptr), InputError);
    bad.shearwarp = {0, 0};
    EXPECT_THROW(from_registry->render(scene, view, bad, nullptr), InputError);
    EXPECT_THROW(fixed.set_options({2, 1}), InputError);
}

TEST(ShearWarp, RegisteredAndRejectsPerspective) {
    register_cpu_renderers();
    auto r = create_renderer("shearwarp");
    const Volume v = make_constant({4, 4, 4}, VoxelType::UInt8, 10);
    const Scene scene = prepare_scene(v, ramp_tf(0.5));
    View view = view_at(0, 0, 8);
    view.perspective = true;
    EXPECT_THROW(r->render(scene, view, RenderSettings{}, nullptr), InputError);
}

// The warp's analytic footprint of the box: per image row exactly the pixels whose rays
// clip_to_box says meet it, at axis-aligned, diagonal and oblique views, odd and even sizes.
TEST(ShearWarp, FootprintRowsMatchTheRayBoxTestExactly) {
    const double box_max[3] = {16 * 1.0, 8 * 1.5, 11 * 0.7};
    const double extent = std::max({17 * 1.0, 9 * 1.5, 12 * 0.7});
    const double diagonal = std::atan(1 / std::sqrt(2.0)) * 180 / 3.14159265358979323846;
    int64_t pixels = 0;
    for (int size : {64, 65}) {
        for (double zoom : {1.0, 2.5}) {
            for (const auto& [az, el] : std::vector<std::pair<double, double>>{{0, 0},
                                                                               {90, 0},
                                                                               {0, 90},
                                                                               {180, -90},
                                                                               {45, 0},
                                                                               {45, diagonal},
                                                                               {33, 21},
                                                                               {-130, -35},
                                                                               {200, -60}}) {
                View view = view_at(az, el, size);
                view.zoom = zoom;
                const Camera camera = make_camera(view, box_max, extent);
                const SwFootprint footprint(camera, box_max);
                for (int py = 0; py < size; ++py) {
                    int first, last;
                    footprint.row(py, &first, &last);
                    for (int px = 0; px < size; ++px) {
                        Vec3 o, d;
                        camera.ray(px, py, &o, &d);
                        double t0, t1;
                        const bool hit = clip_to_box(o, d, box_max, &t0, &t1);
                        EXPECT_EQ(hit, px >= first && px <= last)
                            << "view " << az << "/" << el << " size " << size << " zoom " << zoom
                            << " pixel " << px << "," << py;
                        pixels += hit;
                    }
                }
            }
        }
    }
    EXPECT_GT(pixels, 0);
}

// Nearest and linear stay deterministic and agree in coverage: every pixel the warp fills
// with linear interpolation is filled with nearest too (same footprint, same warp).
TEST(ShearWarp, NearestAndLinearCoverTheSamePixels) {
    const Volume v = make_test_sphere(24);
    TransferFunction tf;
    tf.items = {box(0.0, 1.0, {0.5f, 0.4f, 0.3f}, 0.3)};  // every voxel visible
    const Scene scene = prepare_scene(v, tf);
    ShearWarpRenderer r;
    RenderSettings s;
    for (const View& view : {view_at(33, 21, 48), view_at(0, 0, 48), view_at(-130, -35, 48)}) {
        s.interpolation = Interpolation::Linear;
        const Image a = r.render(scene, view, s, nullptr);
        s.interpolation = Interpolation::Nearest;
        const Image b = r.render(scene, view, s, nullptr);
        int differ = 0;
        for (int y = 0; y < a.height; ++y)
            for (int x = 0; x < a.width; ++x)
                differ += (a.pixel(x, y)[3] > 0) != (b.pixel(x, y)[3] > 0);
        EXPECT_EQ(differ, 0);
    }
}

// Axis-aligned views put warp positions within rounding of intermediate pixel centres
// (found by the stress suite: a weight of -1e-17 once made alpha negative). No channel may
// go below 0 or alpha above 1, for small images, random dims and anisotropic spacing.
TEST(ShearWarp, AxisAlignedWarpNeverGoesNegative) {
    TransferFunction tf;
    // Sparse: transparent intermediate pixels beside visible ones.
    tf.items = {box(0.8, 1.0, {0.5f, 0.4f, 0.3f}, 2.0, {0.3f, 0.3f, 0.3f})};
    RenderSettings s;
    uint32_t seed = 12345;
    const auto next = [&] {  // a fixed sequence in [0, 1)
        seed = seed * 1664525u + 1013904223u;
        return double(seed >> 8) / double(1u << 24);
    };
    const auto dim = [&] { return int64_t(2 + int(next() * 11)); };
    const auto spacing = [&] { return 0.1 + 9.9 * next(); };
    int64_t pixels = 0;
    for (int k = 0; k < 300; ++k) {
        Volume w = make_noise({dim(), dim(), dim()}, VoxelType::UInt8, uint64_t(k), 0, 255);
        w.set_spacing({spacing(), spacing(), spacing()});
        const Scene scene = prepare_scene(w, tf);
        ShearWarpRenderer r;
        s.interpolation = k % 2 ? Interpolation::Nearest : Interpolation::Linear;
        for (double az : {0.0, 90.0, 180.0, 270.0}) {
            for (double el : {-90.0, 0.0, 90.0}) {
                for (int size = 2; size <= 7; ++size) {
                    View view = view_at(az, el, size);
                    view.height = 2 + (size + k) % 6;
                    const Image img = r.render(scene, view, s, nullptr);
                    for (size_t i = 0; i < img.rgba.size(); ++i) {
                        ASSERT_GE(img.rgba[i], 0.0f)
                            << az << "/" << el << " size " << size << " spacing case " << k;
                        if (i % 4 == 3) {
                            ASSERT_LE(img.rgba[i], 1.0f + 1e-6f);
                            pixels += img.rgba[i] > 0;
                        }
                    }
                }
            }
        }
    }
    EXPECT_GT(pixels, 0);
}

// A 40 x 32 x 24 uint8 volume with spacing (1, 1.5, 2) holding a ball of radius 6 (world
// units, surface smoothed over 2) around the world point centre.
Volume anisotropic_ball(const double centre[3]) {
    Volume v({40, 32, 24}, VoxelType::UInt8, {1.0, 1.5, 2.0});
    uint8_t* p = v.voxels<uint8_t>();
    for (int64_t k = 0; k < 24; ++k)
        for (int64_t j = 0; j < 32; ++j)
            for (int64_t i = 0; i < 40; ++i) {
                const double dx = i - centre[0], dy = 1.5 * j - centre[1], dz = 2.0 * k - centre[2];
                const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
                p[v.index(i, j, k)] = uint8_t(std::lround(255 * smooth_ball(r, 6, 2)));
            }
    v.update_value_range();
    return v;
}

// Pixels the reference shows (alpha > 0.05) that img leaves empty; *shown counts the former.
int missing_pixels(const Image& img, const Image& ref, int* shown = nullptr) {
    int missing = 0, seen = 0;
    for (size_t i = 3; i < img.rgba.size(); i += 4) {
        seen += ref.rgba[i] > 0.05f;
        missing += ref.rgba[i] > 0.05f && !(img.rgba[i] > 0.0f);
    }
    if (shown) *shown = seen;
    return missing;
}

// A small ball near a corner of an anisotropic volume: the warp leaves out the pixels whose
// taps all lie outside the composited part of the intermediate image, so nothing the
// reference shows may be missing, at views with shears of either sign on every axis.
TEST(ShearWarp, AnOffCentreObjectIsWarpedWhole) {
    const double centre[3] = {9, 37.5, 34};  // clear of the box's faces
    const Volume v = anisotropic_ball(centre);
    const Scene scene = prepare_scene(v, ramp_tf(0.6));
    ShearWarpRenderer r;
    RenderSettings s;
    for (double az : {0.0, 35.0, 100.0, 160.0, 215.0, 300.0}) {
        for (double el : {-40.0, 25.0, 80.0}) {
            const View view = view_at(az, el, 80);
            const Image ref = reference(scene, view);
            for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest}) {
                s.interpolation = interp;
                const Image img = r.render(scene, view, s, nullptr);
                int shown = 0;
                const int missing = missing_pixels(img, ref, &shown);
                const char* name = interp == Interpolation::Linear ? "linear" : "nearest";
                EXPECT_GT(shown, 100) << az << "/" << el;
                EXPECT_EQ(missing, 0) << name << " " << az << "/" << el;
                EXPECT_GT(psnr(img, ref), 30) << name << " " << az << "/" << el;
            }
        }
    }
}

// A ball cut by the face x = 0 of an anisotropic box: rays that meet the box for less than
// a slab near that face, and the first and last slices, are where the slab bookkeeping
// (slab_fraction, the trapezoidal weights along the ray) matters. Before it, linear lost a line
// of pixels at az 35 (7 pixels with reference alpha up to 0.35).
TEST(ShearWarp, AnObjectCutByAFaceKeepsItsSilhouette) {
    const double centre[3] = {3, 25.5, 24};  // 3 inside the face x = 0: cut by it
    const Volume v = anisotropic_ball(centre);
    const Scene scene = prepare_scene(v, ramp_tf(0.6));
    ShearWarpRenderer r;
    RenderSettings s;
    for (double az : {35.0, 100.0, 160.0, 215.0, 300.0}) {
        for (double el : {-40.0, 0.0, 25.0}) {
            const View view = view_at(az, el, 80);
            const Image ref = reference(scene, view);
            for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest}) {
                s.interpolation = interp;
                const Image img = r.render(scene, view, s, nullptr);
                const int missing = missing_pixels(img, ref);
                const bool linear = interp == Interpolation::Linear;
                // nearest: up to 2 pixels where its half-voxel rounding moves the thin rim of
                // the ball below the TF's threshold (az 80: the nearest voxels of a ray at
                // r = 5.7-6.2 lie at r >= 6.2).
                EXPECT_LE(missing, linear ? 0 : 2) << az << "/" << el << (linear ? " linear" : "");
                EXPECT_GT(psnr(img, ref), linear ? 37 : 34) << az << "/" << el;
            }
        }
    }
}
}  // namespace
}  // namespace vvis
