// shearwarp against the reference at axis-aligned, oblique and exactly diagonal views (with
// stated PSNR), the constant slab, thread invariance, caching, and the run-length encoding
// skipping exactly the samples the classification calls invisible.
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
#include "cpu/shearwarp_rle.h"
#include "cpu/shearwarp_shade.h"
#include "cpu/shearwarp_warp.h"
#include "render_test_util.h"

namespace vvis {
namespace {

TfItem box(double d0, double d1, Rgb emissive, double absorptivity, Rgb diffuse = {}) {
    return test::box_item(d0, d1, emissive, absorptivity, diffuse);
}

TransferFunction ramp_tf(double opacity) {
    TfItem it;
    CurveItem c;
    c.points = {
        {0.44, {1, 1, 1}, 0.0}, {0.56, {1, 0.8f, 0.6f}, opacity}, {1.0, {1, 0.8f, 0.6f}, opacity}};
    c.shading = {0.2, 0.7, 0.3, 20};
    it.shape = c;
    TransferFunction tf;
    tf.items = {it};
    return tf;
}

View view_at(double azimuth, double elevation, int size = 96) {
    View v;
    v.width = v.height = size;
    v.azimuth = azimuth;
    v.elevation = elevation;
    return v;
}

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

// Marschner-Lobb as int16 with values from -16384: signed keys wrap (lut_key), so the
// encoding's min/max over stored values is checked where the order of values and keys differ.
Volume signed_marschner_lobb(int n) {
    const Volume ml = make_marschner_lobb(n, VoxelType::Int16);
    Volume v(ml.dims(), VoxelType::Int16, ml.spacing());
    for (size_t i = 0; i < size_t(ml.voxel_count()); ++i)
        v.voxels<int16_t>()[i] = int16_t(ml.voxels<int16_t>()[i] - 16384);
    v.update_value_range();
    return v;
}

// The per-TF material index: every relevant cell maps to a distinct material equal to the
// cell's own, every other cell to 0 (not visible); a TF of two boxes over density x gradient
// has 256 x 256 cells and two materials; with min-opacity, the box below it drops out.
TEST(ShearWarp, MaterialIndexMapsCellsToTheirDistinctMaterials) {
    TfItem edge = box(0.3, 0.6, {0.1f, 0.1f, 0.1f}, 0.5, {0.5f, 0.4f, 0.3f});
    std::get<BoxItem>(edge.shape).gradient = {0.3, 0.8};
    TransferFunction tf;
    tf.items = {edge, box(0.7, 0.8, {0.1f, 0.3f, 0.1f}, 0.01)};
    const Volume v = make_marschner_lobb(24);
    const Scene scene = prepare_scene(v, tf);
    const MaterialTable& table = scene.classification->materials();
    ASSERT_GT(table.gradient_bins(), 1);
    const double sx = scene.volume->spacing().x;
    for (double min_opacity : {0.0, 0.05}) {
        SCOPED_TRACE("min-opacity " + std::to_string(min_opacity));
        const SwRelevance relevance(table, sx, min_opacity);
        const sw_composite::SwMaterials m = sw_composite::sw_materials(table, relevance);
        EXPECT_EQ(m.distinct.size(), min_opacity > 0 ? 1u : 2u);
        int64_t wrong = 0, relevant = 0;
        for (int g = 0; g < table.gradient_bins(); ++g) {
            for (int d = 0; d < table.density_bins(); ++d) {
                const size_t cell = size_t(g) * size_t(table.density_bins()) + size_t(d);
                const uint32_t id = m.id[cell];
                wrong += m.visible[cell] != (id != 0);
                wrong += (id != 0) != relevance.relevant(d, g);
                if (id == 0) continue;
                ++relevant;
                const Material &a = m.distinct[id - 1], &b = table.at_bins(d, g);
                wrong += !(a.tau == b.tau && a.emission == b.emission && a.diffuse == b.diffuse &&
                           a.specular == b.specular && a.glossiness == b.glossiness);
            }
        }
        EXPECT_EQ(wrong, 0);
        EXPECT_GT(relevant, 1000);
    }
}

// Every sample the encoding drops is one the MaterialTable calls transparent; every kept
// one could be visible: nearest per voxel, linear per cell over its bin range (density bins
// between the corners' x gradient bins from 0 to the corners' largest). For a 1D TF on
// every voxel type (8- and 16-bit data take the encoder's path over stored values), and a
// TF whose boxes bound the gradient length.
TEST(ShearWarp, RunLengthEncodingSkipsExactlyTheInvisibleSamples) {
    TransferFunction one_d, by_gradient;
    one_d.items = {box(0.3, 0.45, {0.2f, 0.2f, 0.2f}, 0.5), box(0.7, 0.8, {0.1f, 0.3f, 0.1f}, 0.0)};
    TfItem edge = box(0.3, 0.6, {0.1f, 0.1f, 0.1f}, 0.5, {0.5f, 0.4f, 0.3f});
    std::get<BoxItem>(edge.shape).gradient = {0.3, 0.8};
    by_gradient.items = {edge, box(0.7, 0.8, {0.1f, 0.3f, 0.1f}, 0.0)};
    const Volume volumes[] = {make_marschner_lobb(24), make_marschner_lobb(24, VoxelType::UInt16),
                              signed_marschner_lobb(24),
                              make_marschner_lobb(24, VoxelType::Float32)};
    ASSERT_LT(volumes[2].value_min(), -10000);
    for (int tc = 0; tc < 5; ++tc) {  // test case: volume and TF
        const Volume& v = volumes[tc < 4 ? tc : 0];
        SCOPED_TRACE(std::string(voxel_type_name(v.type())) + (tc == 4 ? ", gradient bins" : ""));
        const Scene scene = prepare_scene(v, tc < 4 ? one_d : by_gradient);
        const MaterialTable& table = scene.classification->materials();
        const bool gradient_bins = table.gradient_bins() > 1;
        ASSERT_EQ(gradient_bins, tc == 4);
        ShearWarpRenderer r;
        for (int axis = 0; axis < 3; ++axis) {
            for (bool linear : {false, true}) {
                const auto e = r.encoding(scene, axis, linear);
                const int64_t stride[3] = {1, v.dims().x, v.dims().x * v.dims().y};
                const auto index = [&](int u, int vv, int w) {
                    u = std::min(u, e->nu - 1), vv = std::min(vv, e->nv - 1);
                    return size_t(w * stride[axis] + u * stride[e->axis_u] +
                                  vv * stride[e->axis_v]);
                };
                const auto bin = [&](size_t idx) {
                    return table.density_bin(
                        float(std::lround(v.density(idx) * 65535.0) / 65535.0));
                };
                const auto gradient_bin = [&](size_t idx) {
                    if (!gradient_bins) return 0;
                    const float3& g = scene.gradients->gradient[idx];
                    const double q_scale = 32767.0 / scene.gradients->max_length;
                    const double q[3] = {double(std::lround(g.x * q_scale)),
                                         double(std::lround(g.y * q_scale)),
                                         double(std::lround(g.z * q_scale))};
                    return table.gradient_bin(
                        float(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) / 32767.0));
                };
                int64_t kept = 0, wrong = 0;
                for (int w = 0; w < e->nw; ++w) {
                    const SwSlice& sl = e->slices[size_t(w)];
                    for (int row = 0; row < e->nv; ++row) {
                        std::vector<uint8_t> in_run(size_t(e->nu), 0);
                        for (int k = sl.row_begin[size_t(row)]; k < sl.row_begin[size_t(row) + 1];
                             ++k)
                            for (int u = sl.runs[size_t(k)].start;
                                 u < sl.runs[size_t(k)].start + sl.runs[size_t(k)].length; ++u)
                                in_run[size_t(u)] = 1;
                        for (int u = 0; u < e->nu; ++u) {
                            bool visible = false;
                            if (linear) {
                                const size_t c[4] = {index(u, row, w), index(u + 1, row, w),
                                                     index(u, row + 1, w),
                                                     index(u + 1, row + 1, w)};
                                int d0 = 1 << 30, d1 = -1, g1 = 0;
                                for (size_t idx : c)
                                    d0 = std::min(d0, bin(idx)), d1 = std::max(d1, bin(idx)),
                                    g1 = std::max(g1, gradient_bin(idx));
                                for (int d = d0; d <= d1; ++d)
                                    for (int g = 0; g <= g1; ++g)
                                        visible = visible || !table.at_bins(d, g).transparent();
                            } else {
                                const size_t idx = index(u, row, w);
                                visible = !table.at_bins(bin(idx), gradient_bin(idx)).transparent();
                            }
                            kept += in_run[size_t(u)];
                            wrong += in_run[size_t(u)] != uint8_t(visible);
                        }
                    }
                }
                EXPECT_EQ(wrong, 0) << "axis " << axis << (linear ? " linear" : " nearest")
                                    << (gradient_bins ? ", gradient bins" : "");
                EXPECT_EQ(kept, e->encoded);
                EXPECT_GT(kept, 0);
                EXPECT_LT(kept, int64_t(e->nu) * e->nv * e->nw);
            }
        }
    }
}

TEST(ShearWarp, EncodingsAreCachedUntilTheClassificationChanges) {
    const Volume v = make_marschner_lobb(24);
    const Scene a = prepare_scene(v, ramp_tf(0.5));
    ShearWarpRenderer r;
    RenderSettings s;
    RenderStats st;
    r.render(a, view_at(10, 5, 32), s, &st);
    EXPECT_TRUE(r.last_frame().rle_built);
    r.render(a, view_at(20, -5, 32), s, &st);  // same principal axis
    EXPECT_FALSE(r.last_frame().rle_built);
    EXPECT_GT(st.samples, 0);
    EXPECT_EQ(st.rays, v.voxel_count());
    EXPECT_GT(r.last_frame().fraction_processed(), 0.0);
    EXPECT_LT(r.last_frame().fraction_processed(), 1.0);
    const Scene b = prepare_scene(v, ramp_tf(0.9));
    r.render(b, view_at(20, -5, 32), s, &st);
    EXPECT_TRUE(r.last_frame().rle_built);
}

// Whether built from the voxel field or straight from the voxels and float gradients, an
// encoding is the same bit for bit, for a 1D TF and one whose boxes bound the gradient
// length (so pass 1 bins gradients too), on every axis in both modes.
void voxel_field_encodings_agree(const Volume& v);
void nearest_encoding_stores_materials(const Scene& scene, const SwVoxels& field,
                                       const ShearWarpEncoding& e);

TEST(ShearWarp, VoxelFieldGivesTheSameEncodings) {
    // A cube, an uneven 16-bit box (the field's x-major copy, which axis 0 is planned from,
    // must not mix up its dimensions) and signed data.
    Volume uneven = make_noise({23, 11, 7}, VoxelType::UInt16, 5, 0, 65535);
    voxel_field_encodings_agree(make_marschner_lobb(24));
    voxel_field_encodings_agree(uneven);
    voxel_field_encodings_agree(signed_marschner_lobb(19));  // int16 from -16384
}

// Two encodings of the same axis and mode are the same, bit for bit.
void expect_same_encodings(const ShearWarpEncoding& a, const ShearWarpEncoding& b) {
    EXPECT_EQ(a.encoded, b.encoded);
    ASSERT_EQ(a.samples.size(), b.samples.size());
    EXPECT_EQ(std::memcmp(a.samples.data(), b.samples.data(), a.samples.size() * sizeof(SwSample)),
              0);
    ASSERT_EQ(a.slices.size(), b.slices.size());
    for (size_t w = 0; w < a.slices.size(); ++w) {
        const SwSlice &sa = a.slices[w], &sb = b.slices[w];
        ASSERT_EQ(sa.row_begin, sb.row_begin);
        ASSERT_EQ(sa.runs.size(), sb.runs.size());
        for (size_t k = 0; k < sa.runs.size(); ++k) {
            EXPECT_EQ(sa.runs[k].start, sb.runs[k].start);
            EXPECT_EQ(sa.runs[k].length, sb.runs[k].length);
            EXPECT_EQ(sa.runs[k].data, sb.runs[k].data);
        }
    }
}

// Encodings built with and without the voxel field (and, under a TF with gradient bins, the
// bin field) are the same, bit for bit.
void voxel_field_encodings_agree(const Volume& v) {
    SCOPED_TRACE(std::to_string(v.dims().x) + "x" + std::to_string(v.dims().y) + "x" +
                 std::to_string(v.dims().z));
    TfItem edge = box(0.3, 0.6, {0.1f, 0.1f, 0.1f}, 0.5, {0.5f, 0.4f, 0.3f});
    std::get<BoxItem>(edge.shape).gradient = {0.2, 0.7};
    TransferFunction by_gradient;
    by_gradient.items = {edge, box(0.7, 0.9, {0.2f, 0.3f, 0.1f}, 0.8, {0.3f, 0.3f, 0.3f})};
    for (const TransferFunction& tf : {ramp_tf(0.5), by_gradient}) {
        SceneOptions with_gradients;
        with_gradients.need_gradients = true;
        const Scene scene = prepare_scene(v, tf, with_gradients);
        ASSERT_TRUE(scene.gradients && !scene.gradients->empty());
        const SwVoxels field = build_shearwarp_voxels(v, scene.gradients.get());
        ASSERT_EQ(field.samples.size(), size_t(v.voxel_count()));
        // The field: the density and the gradient rounded half away from zero.
        const double inv_gmax = 32767.0 / scene.gradients->max_length;
        int64_t wrong = 0;
        for (size_t i = 0; i < field.samples.size(); ++i) {
            const SwSample& q = field.samples[i];
            const float3& g = scene.gradients->gradient[i];
            const double c[3] = {g.x * inv_gmax, g.y * inv_gmax, g.z * inv_gmax};
            wrong += q.density != std::lround(v.density(i) * 65535.0);
            for (int a = 0; a < 3; ++a)
                wrong += q.g[a] != std::lround(std::clamp(c[a], -32767.0, 32767.0));
        }
        EXPECT_EQ(wrong, 0);
        // Under the TF with gradient bins also from the bin field (pass 1 reads its bins).
        const MaterialTable& table = scene.classification->materials();
        const SwBins bins = build_shearwarp_bins(v, field, table);
        ASSERT_EQ(bins.bins.size(), 2 * field.samples.size());
        EXPECT_EQ(bins.density_bins, table.density_bins());
        EXPECT_EQ(bins.gradient_bins, table.gradient_bins());
        for (int axis = 0; axis < 3; ++axis) {
            for (bool linear : {false, true}) {
                const ShearWarpEncoding a = build_shearwarp_encoding(scene, axis, linear, 0);
                const ShearWarpEncoding b =
                    build_shearwarp_encoding(scene, axis, linear, 0, &field);
                const ShearWarpEncoding c =
                    build_shearwarp_encoding(scene, axis, linear, 0, &field, &bins);
                SCOPED_TRACE(std::string("axis ") + std::to_string(axis) +
                             (linear ? " linear" : " nearest"));
                EXPECT_GT(a.encoded, 0);
                expect_same_encodings(a, b);
                expect_same_encodings(a, c);
                if (!linear) nearest_encoding_stores_materials(scene, field, b);
            }
        }
    }
}

// A nearest encoding's samples carry their voxel's material-table cell (in place of the
// density): the cell classify gives the voxel's quantised density and gradient, and one the
// TF makes visible.
void nearest_encoding_stores_materials(const Scene& scene, const SwVoxels& field,
                                       const ShearWarpEncoding& e) {
    ASSERT_TRUE(e.stored_materials);
    const MaterialTable& table = scene.classification->materials();
    const Dims d = scene.volume->dims();
    const int64_t stride[3] = {1, d.x, d.x * d.y};
    int64_t wrong = 0, invisible = 0, checked = 0;
    for (int w = 0; w < e.nw; ++w) {
        const SwSlice& slice = e.slices[size_t(w)];
        for (int v = 0; v < e.nv; ++v) {
            for (int k = slice.row_begin[size_t(v)]; k < slice.row_begin[size_t(v) + 1]; ++k) {
                const SwRun& run = slice.runs[size_t(k)];
                for (int u = run.start; u < run.start + run.length; ++u) {
                    const SwSample& q = field.samples[size_t(
                        w * stride[e.axis] + v * stride[e.axis_v] + u * stride[e.axis_u])];
                    const float gx = q.g[0], gy = q.g[1], gz = q.g[2];
                    // (The composite's own float expressions: no bin edge may flip.)
                    const float length = std::sqrt(gx * gx + gy * gy + gz * gz) * (1.0f / 32767.0f);
                    const int db = table.density_bin(float(q.density) * (1.0f / 65535.0f));
                    const int gb = table.gradient_bins() > 1 ? table.gradient_bin(length) : 0;
                    const int cell = e.samples[size_t(run.data + u - run.start)].density;
                    wrong += cell != gb * table.density_bins() + db;
                    invisible += table.at_bins(db, gb).transparent();
                    ++checked;
                }
            }
        }
    }
    EXPECT_GT(checked, 0);
    EXPECT_EQ(wrong, 0);
    EXPECT_EQ(invisible, 0);
}

// What the renderer keeps per TF (encodings, material index) goes with a TF edit and a new
// min-opacity: its next image is a fresh renderer's, bit for bit, under 1D and 2D TFs.
TEST(ShearWarp, AfterATransferFunctionEditTheImageIsAFreshRenderers) {
    const Volume v = make_marschner_lobb(24);
    TfItem edge = box(0.3, 0.6, {0.1f, 0.1f, 0.1f}, 0.5, {0.5f, 0.4f, 0.3f});
    std::get<BoxItem>(edge.shape).gradient = {0.3, 0.8};
    TransferFunction by_gradient;
    // The second box borders the first, so that cells kept for the first (linear) have
    // samples in the second, which min-opacity 0.05 makes invisible.
    by_gradient.items = {edge, box(0.6, 0.8, {0.1f, 0.3f, 0.1f}, 0.02)};
    const Scene a = prepare_scene(v, ramp_tf(0.5));
    const Scene b = prepare_scene(v, by_gradient);
    const Scene c = prepare_scene(v, ramp_tf(0.9));
    const View view = view_at(30, 20, 48);
    const auto same = [](const Image& x, const Image& y) {
        return x.rgba.size() == y.rgba.size() &&
               std::memcmp(x.rgba.data(), y.rgba.data(), x.rgba.size() * sizeof(float)) == 0;
    };
    // Nearest too: its encodings store the classified cells.
    for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest}) {
        SCOPED_TRACE(interpolation_name(interp));
        ShearWarpRenderer r;  // the registry's: options from the settings
        RenderSettings s;
        s.interpolation = interp;
        r.render(a, view, s, nullptr);
        for (const Scene* next : {&b, &c, &b}) {
            const Image kept = r.render(*next, view, s, nullptr);
            EXPECT_TRUE(same(kept, ShearWarpRenderer().render(*next, view, s, nullptr)));
        }
        const RenderSettings exact = s;
        s.shearwarp.min_opacity = 0.05;  // drops the second box of by_gradient
        const Image kept = r.render(b, view, s, nullptr);
        EXPECT_TRUE(same(kept, ShearWarpRenderer().render(b, view, s, nullptr)));
        EXPECT_FALSE(same(kept, ShearWarpRenderer().render(b, view, exact, nullptr)));
    }
}

// The voxel field is made once per volume and gradients: a new TF on the same gradients
// (as the viewer's editor makes) rebuilds the encodings from it.
TEST(ShearWarp, VoxelFieldOutlivesTransferFunctionChanges) {
    const Volume v = make_marschner_lobb(24);
    const Scene a = prepare_scene(v, ramp_tf(0.5));
    ASSERT_TRUE(a.gradients);
    ShearWarpRenderer r;
    RenderSettings s;
    RenderStats st;
    r.render(a, view_at(10, 5, 32), s, &st);
    EXPECT_GT(r.last_frame().voxels_ms, 0.0);
    const auto field = r.voxel_field();
    ASSERT_TRUE(field);
    SceneOptions same_gradients;
    same_gradients.gradients = a.gradients;
    const Scene b = prepare_scene(v, ramp_tf(0.9), same_gradients);
    r.render(b, view_at(10, 5, 32), s, &st);
    EXPECT_TRUE(r.last_frame().rle_built);
    EXPECT_EQ(r.last_frame().voxels_ms, 0.0);
    EXPECT_EQ(r.voxel_field(), field);
    // New gradients (another volume, or recomputed): a new field.
    const Scene c = prepare_scene(v, ramp_tf(0.9));
    r.render(c, view_at(10, 5, 32), s, &st);
    EXPECT_GT(r.last_frame().voxels_ms, 0.0);
    EXPECT_NE(r.voxel_field(), field);
    // A TF without lighting needs no gradients: no field (the encodings read the voxels).
    TransferFunction unlit;
    unlit.items = {box(0.3, 0.6, {0.2f, 0.2f, 0.2f}, 0.5)};
    const Scene d = prepare_scene(v, unlit);
    ASSERT_FALSE(d.gradients && !d.gradients->empty());
    r.render(d, view_at(10, 5, 32), s, &st);
    EXPECT_EQ(r.voxel_field(), nullptr);
    EXPECT_GT(st.samples, 0);
}

TEST(ShearWarp, MinOpacityDropsFaintMaterialsOnly) {
    const Volume v = make_marschner_lobb(24);
    const Scene scene = prepare_scene(v, ramp_tf(0.5));
    ShearWarpRenderer exact, thresholded({0.05, 1});
    RenderSettings s;
    RenderStats a, b;
    const Image ia = exact.render(scene, view_at(30, 30, 48), s, &a);
    const Image ib = thresholded.render(scene, view_at(30, 30, 48), s, &b);
    EXPECT_LT(b.samples, a.samples);
    EXPECT_GT(psnr(ia, ib), 25);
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
