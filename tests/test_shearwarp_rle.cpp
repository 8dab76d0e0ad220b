// The shear-warp renderer's run-length encodings (cpu/shearwarp_rle.h) and what it keeps per
// TF: the RLE keeps exactly the samples the classification calls visible; encodings built
// with and without the voxel field and its bins are the same bit for bit; nearest stores each
// voxel's classified material; the material index; the caches go with a TF edit and a new
// min-opacity, and the voxel field outlives them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "core/generators.h"
#include "core/metrics.h"
#include "cpu/shearwarp.h"
#include "cpu/shearwarp_rle.h"
#include "cpu/shearwarp_shade.h"
#include "render_test_util.h"

namespace vvis {
namespace {

using test::box_item;
using test::ramp_tf;
using test::view_at;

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
    TfItem edge = box_item(0.3, 0.6, {0.1f, 0.1f, 0.1f}, 0.5, {0.5f, 0.4f, 0.3f});
    std::get<BoxItem>(edge.shape).gradient = {0.3, 0.8};
    TransferFunction tf;
    tf.items = {edge, box_item(0.7, 0.8, {0.1f, 0.3f, 0.1f}, 0.01)};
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
    one_d.items = {box_item(0.3, 0.45, {0.2f, 0.2f, 0.2f}, 0.5),
                   box_item(0.7, 0.8, {0.1f, 0.3f, 0.1f}, 0.0)};
    TfItem edge = box_item(0.3, 0.6, {0.1f, 0.1f, 0.1f}, 0.5, {0.5f, 0.4f, 0.3f});
    std::get<BoxItem>(edge.shape).gradient = {0.3, 0.8};
    by_gradient.items = {edge, box_item(0.7, 0.8, {0.1f, 0.3f, 0.1f}, 0.0)};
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
                    const float3 g = scene.gradients->at(idx);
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
    // must not mix up its dimensions), signed data and float data (no LUT).
    Volume uneven = make_noise({23, 11, 7}, VoxelType::UInt16, 5, 0, 65535);
    voxel_field_encodings_agree(make_marschner_lobb(24));
    voxel_field_encodings_agree(uneven);
    voxel_field_encodings_agree(signed_marschner_lobb(19));  // int16 from -16384
    voxel_field_encodings_agree(make_marschner_lobb(17, VoxelType::Float32));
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
    TfItem edge = box_item(0.3, 0.6, {0.1f, 0.1f, 0.1f}, 0.5, {0.5f, 0.4f, 0.3f});
    std::get<BoxItem>(edge.shape).gradient = {0.2, 0.7};
    TransferFunction by_gradient;
    by_gradient.items = {edge, box_item(0.7, 0.9, {0.2f, 0.3f, 0.1f}, 0.8, {0.3f, 0.3f, 0.3f})};
    int two_d_tfs = 0;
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
            const float3 g = scene.gradients->at(i);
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
        const bool two_d = table.gradient_bins() > 1;
        two_d_tfs += two_d;
        // The bins are read: with every gradient bin one higher, some encoding differs.
        SwBins shifted = bins;
        for (size_t i = 1; i < shifted.bins.size(); i += 2)
            shifted.bins[i] = uint16_t(std::min(shifted.bins[i] + 1, table.gradient_bins() - 1));
        int differing = 0;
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
                if (two_d) {
                    const ShearWarpEncoding d =
                        build_shearwarp_encoding(scene, axis, linear, 0, &field, &shifted);
                    differing += d.encoded != a.encoded || d.samples.size() != a.samples.size() ||
                                 std::memcmp(d.samples.data(), a.samples.data(),
                                             a.samples.size() * sizeof(SwSample)) != 0;
                }
            }
        }
        if (two_d) {
            EXPECT_GT(differing, 0);
        }
    }
    EXPECT_EQ(two_d_tfs, 1);  // the second TF has gradient bins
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
    TfItem edge = box_item(0.3, 0.6, {0.1f, 0.1f, 0.1f}, 0.5, {0.5f, 0.4f, 0.3f});
    std::get<BoxItem>(edge.shape).gradient = {0.3, 0.8};
    TransferFunction by_gradient;
    // The second box borders the first, so that cells kept for the first (linear) have
    // samples in the second, which min-opacity 0.05 makes invisible.
    by_gradient.items = {edge, box_item(0.6, 0.8, {0.1f, 0.3f, 0.1f}, 0.02)};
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
    unlit.items = {box_item(0.3, 0.6, {0.2f, 0.2f, 0.2f}, 0.5)};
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

}  // namespace
}  // namespace vvis
