// VolPack peer of bench_shearwarp (see volpack_peer.h for the mapping of conventions).
#include "peers/volpack_peer.h"

#include <tbb/parallel_for.h>
#include <volpack.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "classify/optics.h"
#include "cpu/camera.h"

namespace vvis::bench {

namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// The raw voxel VolPack classifies: two shading fields (the normal index for the colour
// table, the density byte for the material weights) and the gradient byte, which is a
// classification field only when the TF depends on the gradient length.
struct RawVoxel {
    uint16_t normal;
    uint8_t density;
    uint8_t gradient;
};
static_assert(sizeof(RawVoxel) == 4, "VolPack voxel layout");
constexpr int kNormalField = 0, kDensityField = 1, kGradientField = 2;

// Per-unit-extinction colour terms of a material (q / tau, DESIGN section 3): the colour a
// voxel shows, before VolPack multiplies it by the voxel's opacity.
struct ColourTerms {
    Rgb e, d, s;  // ambient/emissive, diffuse, specular
    float gloss = 1;
};

bool near(float a, float b) {
    return std::fabs(a - b) <= 1e-5f * std::max(1.0f, std::max(std::fabs(a), std::fabs(b)));
}
bool near(const Rgb& a, const Rgb& b) {
    return near(a.r, b.r) && near(a.g, b.g) && near(a.b, b.b);
}
bool grey(const Rgb& c) {
    return near(c.r, c.g) && near(c.r, c.b);
}
bool same(const ColourTerms& a, const ColourTerms& b) {
    return near(a.e, b.e) && near(a.d, b.d) && near(a.s, b.s) && near(a.gloss, b.gloss);
}
float channel(const Rgb& c, int k) {
    return k == 0 ? c.r : (k == 1 ? c.g : c.b);
}

void check(vpContext* vpc, vpResult r, const char* what) {
    if (r != VP_OK)
        throw std::runtime_error(std::string("VolPack ") + what + ": " +
                                 vpGetErrorString(vpGetError(vpc)));
}

}  // namespace

struct VolPackPeer::Impl {
    const Scene* scene = nullptr;
    VolPackOptions options;
    vpContext* vpc = nullptr;
    std::vector<RawVoxel> voxels;
    std::array<float, 256> density_table{}, gradient_table{};
    bool by_gradient = false;
    // Colour terms and quantised opacity per density byte.
    std::array<ColourTerms, 256> colour{};
    std::array<int, 256> opacity_byte{};
    bool uniform = true, grey_ok = true;
    float a_share = 1, d_share = 0;  // ambient : diffuse split of the colour-basis materials
    float gloss = 1;
    bool specular = false;
    std::vector<float> shade_table, weight_table;
    std::vector<uint8_t> pixels;
    int channels = 0;  // of the lookup shader currently set (0 = none yet)
    double prepare_ms = 0, stored_fraction = 0;
    std::string warning;

    ~Impl() {
        if (vpc) vpDestroyContext(vpc);
    }
    void note(const std::string& w) { warning += (warning.empty() ? "" : "; ") + w; }
    void build_tables();
    void build_voxels();
    void count_stored();
    void set_shader(int color_channels);
};

// Opacity and colour per density byte from classify's MaterialTable (nothing re-derived
// from the TF itself). A TF over (density, gradient length) becomes VolPack's product of
// a density table and a gradient table, exact only when the opacity table is separable.
void VolPackPeer::Impl::build_tables() {
    const Classification& cls = *scene->classification;
    const MaterialTable& table = cls.materials();
    const double sx = cls.sx();
    by_gradient = table.gradient_bins() > 1;
    // alpha per X spacing (VolPack corrects it by the sheared distance in slice spacings).
    const auto alpha_of = [&](int v, int w) {
        return segment_alpha(table.lookup(float(v) / 255.0f, float(w) / 255.0f).tau, sx);
    };
    std::array<int, 256> colour_w{};  // gradient byte whose material gives the colour
    if (!by_gradient) {
        for (int v = 0; v < 256; ++v) density_table[size_t(v)] = float(alpha_of(v, 0));
        gradient_table.fill(1.0f);
    } else {
        double max_error = 0;
        for (int v = 0; v < 256; ++v) {
            double best = 0;
            for (int w = 0; w < 256; ++w) {
                const double a = alpha_of(v, w);
                if (a > best) best = a, colour_w[size_t(v)] = w;
            }
            density_table[size_t(v)] = float(best);
        }
        for (int w = 0; w < 256; ++w) {
            double g = 0;
            for (int v = 0; v < 256; ++v)
                if (density_table[size_t(v)] > 0)
                    g = std::max(g, alpha_of(v, w) / density_table[size_t(v)]);
            gradient_table[size_t(w)] = float(std::min(1.0, g));
        }
        for (int v = 0; v < 256; ++v)
            for (int w = 0; w < 256; ++w)
                max_error = std::max(max_error,
                                     std::fabs(alpha_of(v, w) - double(density_table[size_t(v)]) *
                                                                    gradient_table[size_t(w)]));
        if (max_error > 1.0 / 255)
            note("opacity over (density, gradient) is not separable: max error " +
                 std::to_string(max_error));
    }
    // CacheVoxel truncates opacity * 255; a table value of (q + 0.5) / 255 makes it store
    // q = round(255 alpha) (exact only for a density-only TF, where the table is alpha).
    bool emission_only = false;
    for (int v = 0; v < 256; ++v) {
        const float a = density_table[size_t(v)];
        const int q = std::min(255, int(std::lround(double(a) * 255)));
        opacity_byte[size_t(v)] = q;
        if (!by_gradient) density_table[size_t(v)] = q == 0 ? 0 : (q == 255 ? 1 : (q + 0.5f) / 255);
        const Material& m = table.lookup(float(v) / 255.0f, float(colour_w[size_t(v)]) / 255.0f);
        if (q == 0) {
            if (m.tau <= 0 && !m.transparent()) emission_only = true;
            continue;
        }
        ColourTerms& c = colour[size_t(v)];
        const float inv = 1.0f / m.tau;
        c.e = {m.emission.r * inv, m.emission.g * inv, m.emission.b * inv};
        c.d = {m.diffuse.r * inv, m.diffuse.g * inv, m.diffuse.b * inv};
        c.s = {m.specular.r * inv, m.specular.g * inv, m.specular.b * inv};
        c.gloss = m.glossiness;
    }
    if (emission_only) note("emission without absorption is dropped (VolPack colour is x opacity)");
    // One material when every visible density has the same colour terms; otherwise colour
    // basis materials (ambient + diffuse per channel, in one common ratio) and a white
    // specular material, weighted per density byte.
    const ColourTerms* first = nullptr;
    bool ratio_ok = true, spec_ok = true;
    for (int v = 0; v < 256; ++v) {
        if (opacity_byte[size_t(v)] == 0) continue;
        const ColourTerms& c = colour[size_t(v)];
        grey_ok = grey_ok && grey(c.e) && grey(c.d) && grey(c.s);
        specular = specular || c.s.r > 0 || c.s.g > 0 || c.s.b > 0;
        if (!first) {
            first = &c;
            const float e = c.e.r + c.e.g + c.e.b, d = c.d.r + c.d.g + c.d.b;
            if (e + d > 0) a_share = e / (e + d), d_share = d / (e + d);
            gloss = c.gloss;
            continue;
        }
        uniform = uniform && same(c, *first);
        for (int k = 0; k < 3; ++k) {
            const float sum = channel(c.e, k) + channel(c.d, k);
            ratio_ok = ratio_ok && near(channel(c.e, k), a_share * sum);
        }
        spec_ok = spec_ok && grey(c.s) && (c.s.r == 0 || near(c.gloss, gloss));
    }
    if (!uniform && !ratio_ok) note("ambient:diffuse ratio varies over the TF (approximated)");
    if (!uniform && !spec_ok) note("specular colour or exponent varies over the TF (approximated)");
    if (uniform && first) gloss = first->gloss;
}

// Normal index (VolPack's 13-bit code of the direction, vpNormalIndex) of vvis's gradient
// n = -grad / |grad| in voxel-index axes (= world axes for isotropic spacing; index-space
// gradient g * spacing otherwise); 0 (VolPack's zero-normal entry, ambient only) where the
// gradient vanishes, as vvis's lighting terms are 0 there.
void VolPackPeer::Impl::build_voxels() {
    const Volume& vol = *scene->volume;
    const Dims dims = vol.dims();
    const Spacing sp = vol.spacing();
    const GradientField* g = scene->gradients.get();
    voxels.assign(size_t(dims.count()), RawVoxel{0, 0, 0});
    (void)vpNormalIndex(0, 0, 1);  // initialises VolPack's static normal tables once
    const float inv_max = g && g->max_length > 0 ? 1.0f / g->max_length : 0.0f;
    tbb::parallel_for(int64_t(0), dims.z, [&](int64_t k) {
        for (int64_t j = 0; j < dims.y; ++j) {
            for (int64_t i = 0; i < dims.x; ++i) {
                const size_t idx = vol.index(i, j, k);
                RawVoxel& r = voxels[idx];
                r.density = uint8_t(std::lround(double(vol.density(idx)) * 255));
                if (g) {
                    const float3 gr = g->at(idx);
                    const double gx = -gr.x * sp.x, gy = -gr.y * sp.y, gz = -gr.z * sp.z;
                    if (gx != 0 || gy != 0 || gz != 0)
                        r.normal = uint16_t(vpNormalIndex(gx, gy, gz));
                    r.gradient = uint8_t(
                        std::lround(std::clamp(g->length_at(idx) * inv_max, 0.0f, 1.0f) * 255));
                }
            }
        }
    });
    count_stored();
}

// Voxels VolPack keeps in its run-length encoding: classified opacity > VP_MIN_VOXEL_OPACITY.
void VolPackPeer::Impl::count_stored() {
    const Dims dims = scene->volume->dims();
    std::vector<int64_t> kept(size_t(dims.z), 0);
    tbb::parallel_for(int64_t(0), dims.z, [&](int64_t k) {
        const RawVoxel* r = voxels.data() + size_t(k) * size_t(dims.x * dims.y);
        for (int64_t n = 0; n < dims.x * dims.y; ++n, ++r) {
            const float a = density_table[r->density] * gradient_table[r->gradient];
            if (a > options.min_voxel_opacity) ++kept[size_t(k)];
        }
    });
    int64_t total = 0;
    for (int64_t n : kept) total += n;
    stored_fraction = dims.count() > 0 ? double(total) / double(dims.count()) : 0.0;
}

int VolPackPeer::materials(int color_channels) const {
    if (impl_->uniform) return 1;
    return (color_channels == 3 ? 3 : 1) + (impl_->specular ? 1 : 0);
}

// Lookup shader (vpSetLookupShader): colour table [normal][material][channel] filled by
// vpShadeTable from the materials, weight table [density byte][material].
void VolPackPeer::Impl::set_shader(int color_channels) {
    if (channels == color_channels) return;
    const int basis = uniform ? 1 : (color_channels == 3 ? 3 : 1);
    const int nm = uniform ? 1 : basis + (specular ? 1 : 0);
    shade_table.assign(size_t(VP_NORM_MAX + 1) * size_t(nm) * size_t(color_channels), 0.0f);
    weight_table.assign(size_t(256) * size_t(nm), 0.0f);
    check(vpc,
          vpSetLookupShader(vpc, color_channels, nm, kNormalField, shade_table.data(),
                            int(shade_table.size() * sizeof(float)), kDensityField,
                            weight_table.data(), int(weight_table.size() * sizeof(float))),
          "vpSetLookupShader");
    const auto material = [&](int m, const Rgb& a, const Rgb& d, const Rgb& s, float shiny) {
        const int id = VP_MATERIAL0 + m;
        check(vpc, vpSetMaterial(vpc, id, VP_AMBIENT, VP_BOTH_SIDES, a.r, a.g, a.b), "material");
        check(vpc, vpSetMaterial(vpc, id, VP_DIFFUSE, VP_BOTH_SIDES, d.r, d.g, d.b), "material");
        check(vpc, vpSetMaterial(vpc, id, VP_SPECULAR, VP_BOTH_SIDES, s.r, s.g, s.b), "material");
        check(vpc, vpSetMaterial(vpc, id, VP_SHINYNESS, VP_BOTH_SIDES, shiny, 0, 0), "material");
    };
    const Rgb zero{0, 0, 0}, white{1, 1, 1};
    if (uniform) {
        ColourTerms c;
        for (int v = 0; v < 256; ++v)
            if (opacity_byte[size_t(v)] > 0) {
                c = colour[size_t(v)];
                break;
            }
        material(0, c.e, c.d, c.s, c.gloss);  // grey shading uses the red components
        for (int v = 0; v < 256; ++v) weight_table[size_t(v)] = 1;
    } else {
        for (int k = 0; k < basis; ++k) {
            Rgb e = white;
            if (color_channels == 3)
                e = {k == 0 ? 1.0f : 0.0f, k == 1 ? 1.0f : 0.0f, k == 2 ? 1.0f : 0.0f};
            material(k, {a_share * e.r, a_share * e.g, a_share * e.b},
                     {d_share * e.r, d_share * e.g, d_share * e.b}, zero, 1);
        }
        if (specular) material(basis, zero, zero, white, gloss);
        for (int v = 0; v < 256; ++v) {
            if (opacity_byte[size_t(v)] == 0) continue;
            const ColourTerms& c = colour[size_t(v)];
            float* w = weight_table.data() + size_t(v) * size_t(nm);
            for (int k = 0; k < basis; ++k)
                w[k] = color_channels == 3 ? channel(c.e, k) + channel(c.d, k) : c.e.r + c.d.r;
            if (specular) w[basis] = c.s.r;
        }
    }
    channels = color_channels;
}

VolPackPeer::VolPackPeer(const Scene& scene, const VolPackOptions& options)
    : impl_(std::make_unique<Impl>()) {
    Impl& p = *impl_;
    p.scene = &scene;
    p.options = options;
    const Dims d = scene.volume->dims();
    if (std::max({d.x, d.y, d.z}) > VP_MAX_VOLUME_DIM)
        throw std::runtime_error("VolPack: a dimension exceeds VP_MAX_VOLUME_DIM");
    const auto t0 = std::chrono::steady_clock::now();
    p.build_tables();
    p.build_voxels();
    p.prepare_ms = ms_since(t0);

    p.vpc = vpCreateContext();
    vpContext* vpc = p.vpc;
    check(vpc, vpSetVolumeSize(vpc, int(d.x), int(d.y), int(d.z)), "vpSetVolumeSize");
    check(vpc, vpSetVoxelSize(vpc, sizeof(RawVoxel), 3, 2, p.by_gradient ? 2 : 1),
          "vpSetVoxelSize");
    check(vpc, vpSetVoxelField(vpc, kNormalField, 2, 0, VP_NORM_MAX), "vpSetVoxelField");
    check(vpc, vpSetVoxelField(vpc, kDensityField, 1, 2, 255), "vpSetVoxelField");
    check(vpc, vpSetVoxelField(vpc, kGradientField, 1, 3, 255), "vpSetVoxelField");
    const int vs = int(sizeof(RawVoxel));
    check(vpc,
          vpSetRawVoxels(vpc, p.voxels.data(), int(p.voxels.size() * sizeof(RawVoxel)), vs,
                         vs * int(d.x), vs * int(d.x * d.y)),
          "vpSetRawVoxels");
    check(vpc,
          vpSetClassifierTable(vpc, 0, kDensityField, p.density_table.data(),
                               int(sizeof(p.density_table))),
          "vpSetClassifierTable");
    if (p.by_gradient)
        check(vpc,
              vpSetClassifierTable(vpc, 1, kGradientField, p.gradient_table.data(),
                                   int(sizeof(p.gradient_table))),
              "vpSetClassifierTable");
    check(vpc, vpSetd(vpc, VP_MIN_VOXEL_OPACITY, options.min_voxel_opacity), "min opacity");
    check(vpc, vpSetd(vpc, VP_MAX_RAY_OPACITY, options.max_ray_opacity), "max ray opacity");
    // Headlight: a white light along world +Z, which the model matrix of render() maps onto
    // the viewing direction; set while the model matrix is the identity (vpSetLight
    // transforms the direction by the current model matrix).
    check(vpc, vpSetLight(vpc, VP_LIGHT0, VP_DIRECTION, 0, 0, 1), "vpSetLight");
    check(vpc, vpSetLight(vpc, VP_LIGHT0, VP_COLOR, 1, 1, 1), "vpSetLight");
    check(vpc, vpEnable(vpc, VP_LIGHT0, 1), "vpEnable");
    check(vpc, vpEnable(vpc, VP_LIGHT_BOTH_SIDES, 1), "vpEnable");  // |n.l|, as vvis
    check(vpc, vpEnable(vpc, VP_CLAMP_SHADE_TABLE, 0), "vpEnable");
    check(vpc, vpEnable(vpc, VP_DEPTH_CUE, 0), "vpEnable");
    p.set_shader(3);
}

VolPackPeer::~VolPackPeer() = default;

void VolPackPeer::set_min_voxel_opacity(double min_voxel_opacity) {
    impl_->options.min_voxel_opacity = min_voxel_opacity;
    check(impl_->vpc, vpSetd(impl_->vpc, VP_MIN_VOXEL_OPACITY, min_voxel_opacity), "min opacity");
    impl_->count_stored();
}

double VolPackPeer::classify() {
    const auto t0 = std::chrono::steady_clock::now();
    check(impl_->vpc, vpClassifyVolume(impl_->vpc), "vpClassifyVolume");
    return ms_since(t0);
}

Image VolPackPeer::render(const View& view, int color_channels, VolPackFrame* frame) {
    Impl& p = *impl_;
    vpContext* vpc = p.vpc;
    if (view.perspective) throw std::runtime_error("VolPack renders parallel projections only");
    if (color_channels == 1 && !p.grey_ok)
        throw std::runtime_error("VolPack grey shading: the TF has colour");
    p.set_shader(color_channels);
    const Scene& scene = *p.scene;
    const Camera cam = scene_camera(scene, view);
    const Dims d = scene.volume->dims();
    const Spacing sp = scene.volume->spacing();
    const double spacing[3] = {sp.x, sp.y, sp.z};
    const double s_norm = std::max({sp.x, sp.y, sp.z});
    const double maxdim = double(std::max({d.x, d.y, d.z}));
    // World (vvis) position of voxel index q: p = spacing * q; object (VolPack) position
    // o = (q - n/2) / maxdim (VPComputeViewTransform's prematrix). Eye = B (p - c) / L with
    // c the centre of the box of voxel centres, L = maxdim * s_norm, so
    //   eye = B (spacing / s_norm) o + B spacing * 0.5 / L,
    // the first term VolPack's model matrix, the second a shift of the window. B's rows are
    // right, -up, forward: VolPack composites as if the viewer were on the eye -Z side
    // (found by rendering: with rows right, up, -forward it shows the volume from behind),
    // and then its scanline 0 (clip y = -1, eye y = -1 with y pointing down) is the top.
    const Vec3 rows[3] = {cam.right, cam.up * -1.0, cam.forward};
    vpMatrix4 model = {{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 1}};
    double offset[2] = {0, 0};
    for (int r = 0; r < 3; ++r) {
        const double b[3] = {rows[r].x, rows[r].y, rows[r].z};
        for (int c = 0; c < 3; ++c) {
            model[r][c] = b[c] * spacing[c] / s_norm;
            if (r < 2) offset[r] += b[c] * spacing[c] * 0.5 / (maxdim * s_norm);
        }
    }
    // Window: VolPack samples output pixel x at eye left + x * pixel (its viewport maps
    // left..right onto 0..width, and the warp samples pixel x at x) and scanline y at
    // bottom + y * pixel; vvis's pixel centre px lies at (px + 0.5 - W/2) * pixel along
    // right and row py at (py + 0.5 - H/2) * pixel along -up.
    const double pixel = cam.pixel_size / (maxdim * s_norm);
    const double left = (0.5 - 0.5 * view.width) * pixel - offset[0];
    const double bottom = (0.5 - 0.5 * view.height) * pixel - offset[1];
    check(vpc, vpCurrentMatrix(vpc, VP_PROJECT), "vpCurrentMatrix");
    check(vpc, vpIdentityMatrix(vpc), "vpIdentityMatrix");
    check(vpc,
          vpWindow(vpc, VP_PARALLEL, left, left + view.width * pixel, bottom,
                   bottom + view.height * pixel, -2, 2),
          "vpWindow");
    check(vpc, vpCurrentMatrix(vpc, VP_MODEL), "vpCurrentMatrix");
    check(vpc, vpSetMatrix(vpc, model), "vpSetMatrix");
    const int bpp = color_channels == 3 ? 4 : 2;
    p.pixels.assign(size_t(view.width) * size_t(view.height) * size_t(bpp), 0);
    check(vpc,
          vpSetImage(vpc, p.pixels.data(), view.width, view.height, view.width * bpp,
                     color_channels == 3 ? VP_RGBA : VP_LUMINANCEA),
          "vpSetImage");
    VolPackFrame f;
    const auto t0 = std::chrono::steady_clock::now();
    check(vpc, vpShadeTable(vpc), "vpShadeTable");
    const auto t1 = std::chrono::steady_clock::now();
    check(vpc, vpRenderClassifiedVolume(vpc), "vpRenderClassifiedVolume");
    f.shade_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    f.render_ms = ms_since(t1);
    if (frame) *frame = f;
    // 8-bit associated (premultiplied) colour, scanline 0 at the top -> float.
    Image image(view.width, view.height);
    for (int y = 0; y < view.height; ++y) {
        const uint8_t* src = p.pixels.data() + size_t(y) * size_t(view.width) * size_t(bpp);
        for (int x = 0; x < view.width; ++x, src += bpp) {
            const float a = src[bpp - 1] / 255.0f;
            if (bpp == 4)
                image.set(x, y, src[0] / 255.0f, src[1] / 255.0f, src[2] / 255.0f, a);
            else
                image.set(x, y, src[0] / 255.0f, src[0] / 255.0f, src[0] / 255.0f, a);
        }
    }
    return image;
}

double VolPackPeer::rle_mb() const {
    double bytes = 0;
    for (int option : {VP_VIEW_X_SIZE, VP_VIEW_Y_SIZE, VP_VIEW_Z_SIZE}) {
        int size = 0;
        check(impl_->vpc, vpGeti(impl_->vpc, option, &size), "vpGeti");
        bytes += size;
    }
    return bytes / 1e6;
}

double VolPackPeer::prepare_ms() const {
    return impl_->prepare_ms;
}
bool VolPackPeer::grey_ok() const {
    return impl_->grey_ok;
}
double VolPackPeer::stored_fraction() const {
    return impl_->stored_fraction;
}
const std::string& VolPackPeer::warning() const {
    return impl_->warning;
}

}  // namespace vvis::bench
