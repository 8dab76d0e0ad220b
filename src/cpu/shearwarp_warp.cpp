// The shear-warp renderer's warp (shearwarp_warp.h). The map from final pixels to the
// intermediate image is affine for an orthographic view (Lacroute & Levoy 1994, section
// 3): it is evaluated per pixel from the row's start, each row clipped analytically to the
// footprint of the volume's box, instead of a ray and a box clip per pixel.
#include "cpu/shearwarp_warp.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "core/cpu_dispatch.h"
#include "core/memory.h"

namespace vvis {

namespace {
constexpr double kMargin = 1e-4;  // pixels: closer than this to the hull's edge -> exact test
// Intermediate pixels: the clip to the touched pixels keeps positions this close outside,
// so that the rounding of a position (~1e-13 here) never cuts a tap of nonzero weight.
constexpr double kTapMargin = 1e-6;

// An RGBA pixel as one SSE vector (GCC/Clang vector extensions).
typedef float v4f __attribute__((vector_size(16)));
// The two taps of one intermediate row that a pixel reads, side by side (AVX: one register).
typedef float v8f __attribute__((vector_size(32)));
typedef int32_t v4i __attribute__((vector_size(16)));
typedef double v4d __attribute__((vector_size(32)));
typedef int64_t v4l __attribute__((vector_size(32)));
inline v4f load(const float* p) {
    v4f v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
// A bilinear pixel from the taps of its cell: row y0 from p0 (x0 and x0 + 1 side by side:
// one AVX register), row y0 + 1 from p1, weighted by w0 = (w00 w00 w00 w00 w10 w10 w10 w10)
// and w1 = (w01 .. w11 ..). Summed as (t00 w00 + t01 w01) + (t10 w10 + t11 w11): the same
// operations in the one-pixel path and the four-pixel path, so the image does not depend on
// which ran. (The AVX vectors go by reference: by value they would change the ABI of a
// call between code built with and without AVX, -Wpsabi; all of it is inlined anyway.)
inline v4f bilinear(const float* p0, const float* p1, const v8f& w0, const v8f& w1) {
    v8f t0, t1;
    std::memcpy(&t0, p0, sizeof t0);
    std::memcpy(&t1, p1, sizeof t1);
    const v8f s = t0 * w0 + t1 * w1;
    return __builtin_shufflevector(s, s, 0, 1, 2, 3) + __builtin_shufflevector(s, s, 4, 5, 6, 7);
}

}  // namespace

SwFootprint::SwFootprint(const Camera& camera, const double box_max[3])
    : camera_(&camera), box_max_(box_max) {
    Vec3 o00, o10, o01, d;
    camera.ray(0, 0, &o00, &d);
    camera.ray(1, 0, &o10, &d);
    camera.ray(0, 1, &o01, &d);
    // Pixel -> ray origin is affine with orthogonal steps a (along a row) and b (down).
    const Vec3 a = o10 - o00, b = o01 - o00;
    const double aa = a.dot(a), bb = b.dot(b);
    for (int k = 0; k < 8; ++k) {
        const Vec3 c{k & 1 ? box_max[0] : 0.0, k & 2 ? box_max[1] : 0.0, k & 4 ? box_max[2] : 0.0};
        cx_[k] = (c - o00).dot(a) / aa;
        cy_[k] = (c - o00).dot(b) / bb;
    }
}

bool SwFootprint::hits(int px, int py) const {
    Vec3 o, d;
    camera_->ray(px, py, &o, &d);
    double t0, t1;
    return clip_to_box(o, d, box_max_, &t0, &t1);
}

// The line meets the hull of the corners in the hull of its meetings with the segments
// between any two corners.
bool SwFootprint::interval(double y, double* lo, double* hi) const {
    double l = std::numeric_limits<double>::infinity(), h = -l;
    for (int i = 0; i < 8; ++i) {
        for (int j = i + 1; j < 8; ++j) {
            const double yi = cy_[i], yj = cy_[j];
            if ((yi - y) * (yj - y) > 0) continue;
            if (yi == yj) {
                l = std::min({l, cx_[i], cx_[j]}), h = std::max({h, cx_[i], cx_[j]});
                continue;
            }
            const double x = cx_[i] + (y - yi) / (yj - yi) * (cx_[j] - cx_[i]);
            l = std::min(l, x), h = std::max(h, x);
        }
    }
    *lo = l, *hi = h;
    return l <= h;
}

void SwFootprint::row(int py, int* first, int* last) const {
    // Candidates: the union of the intervals a hair above and below; sure: their
    // intersection shrunk by the margin. Candidates that are not sure get the exact test.
    double cand_lo = std::numeric_limits<double>::infinity(), cand_hi = -cand_lo;
    double sure_lo = -cand_lo, sure_hi = cand_lo;
    for (double dy : {-kMargin, 0.0, kMargin}) {
        double lo, hi;
        if (!interval(py + dy, &lo, &hi)) {
            sure_lo = 1, sure_hi = 0;  // empty
            continue;
        }
        cand_lo = std::min(cand_lo, lo), cand_hi = std::max(cand_hi, hi);
        sure_lo = std::max(sure_lo, lo + kMargin), sure_hi = std::min(sure_hi, hi - kMargin);
    }
    *first = 1, *last = 0;
    if (!(cand_lo <= cand_hi)) return;
    const double w = camera_->width;
    int a = int(std::max(0.0, std::ceil(cand_lo - kMargin)));
    int b = int(std::min(w - 1, std::floor(cand_hi + kMargin)));
    const auto sure = [&](int px) { return px >= sure_lo && px <= sure_hi; };
    while (a <= b && !sure(a) && !hits(a, py)) ++a;
    while (b >= a && !sure(b) && !hits(b, py)) --b;
    *first = a, *last = b;
}

namespace {

// The hull of the touched intervals (cover[4y+2..3]) of any range of intermediate rows in
// O(1): sparse tables of their minima and maxima (level k: rows [y, y + 2^k)).
class SwTouched {
  public:
    explicit SwTouched(const std::vector<int>& cover) : h_(int(cover.size() / 4)) {
        lo_.emplace_back(size_t(h_)), hi_.emplace_back(size_t(h_));
        for (int y = 0; y < h_; ++y)
            lo_[0][size_t(y)] = cover[4 * size_t(y) + 2],
            hi_[0][size_t(y)] = cover[4 * size_t(y) + 3];
        for (int k = 1; (1 << k) <= h_; ++k) {
            const size_t n = size_t(h_ - (1 << k) + 1), half = size_t(1) << (k - 1);
            lo_.emplace_back(n), hi_.emplace_back(n);
            for (size_t y = 0; y < n; ++y) {
                lo_[size_t(k)][y] = std::min(lo_[size_t(k) - 1][y], lo_[size_t(k) - 1][y + half]);
                hi_[size_t(k)][y] = std::max(hi_[size_t(k) - 1][y], hi_[size_t(k) - 1][y + half]);
            }
        }
    }
    // Rows [y0, y1] clamped to the image; false when none of them was touched.
    bool hull(int y0, int y1, int* lo, int* hi) const {
        y0 = std::max(y0, 0), y1 = std::min(y1, h_ - 1);
        if (y0 > y1) return false;
        int k = 0;
        while ((2 << k) <= y1 - y0 + 1) ++k;
        const size_t a = size_t(y0), b = size_t(y1 - (1 << k) + 1);
        *lo = std::min(lo_[size_t(k)][a], lo_[size_t(k)][b]);
        *hi = std::max(hi_[size_t(k)][a], hi_[size_t(k)][b]);
        return *lo <= *hi;
    }

  private:
    int h_;
    std::vector<std::vector<int>> lo_, hi_;
};

// Output rows [row_begin, row_end) of sw_warp; compiled for x86-64-v3 and the baseline
// (core/cpu_dispatch.h: the same image either way), with what it calls inlined (flatten).
struct WarpRows {
    const float* in;
    const int *cov, *lo, *hi;
    // fast[y0 W + x0], x0 in [-1, W - 1], y0 in [-1, H - 1]: 1 where the four taps of cell
    // (x0, y0) are all covered (y0 + 1 < H, lo[y0] <= x0 <= hi[y0]), else 0.
    const uint8_t* fast;
    int W, H, width;
    double x00, y00, dxx, dyx, dxy, dyy;
    // The box of intermediate positions whose taps can meet a touched pixel (open bounds).
    double tx_lo, tx_hi, ty_lo, ty_hi;
    const SwTouched* touched;  // the touched interval of a range of rows
    const SwFootprint* footprint;
    Image* image;
};

// Narrows [*first, *last] to pixels px whose position p0 + px * dp lies surely inside the
// open interval (lo, hi) (empty: *first > *last): by a margin of 1e-9 plus the rounding of
// p0 + px * dp, relative to its terms (a fixed margin let a pixel at p0 ~ -4e7 land exactly
// on hi).
inline void inner_line(double p0, double dp, double lo, double hi, int* first, int* last) {
    const double reach = std::max(std::fabs(double(*first)), std::fabs(double(*last)));
    const double m =
        1e-9 + 1e-14 * (std::fabs(p0) + std::fabs(dp) * reach + std::fabs(lo) + std::fabs(hi));
    if (dp == 0) {
        if (!(p0 > lo + m && p0 < hi - m)) *first = *last + 1;
        return;
    }
    double a = (lo + m - p0) / dp, b = (hi - m - p0) / dp;
    if (a > b) std::swap(a, b);
    if (!(a == a && b == b)) {  // NaN: nothing is sure
        *first = *last + 1;
        return;
    }
    // Strictly inside: px > a and px < b; a bound beyond the row keeps the row's end.
    if (a >= *first) *first = a >= double(*last) ? *last + 1 : int(std::floor(a)) + 1;
    if (b <= *last) *last = b <= double(*first) ? *first - 1 : int(std::ceil(b)) - 1;
}

// Narrows [*first, *last] to the pixels px whose position p0 + px * dp may lie in the open
// interval (lo, hi); the bounds are rounded outwards, so the pixels cut off lie outside.
inline void clip_line(double p0, double dp, double lo, double hi, int* first, int* last) {
    if (dp == 0) {
        if (!(p0 > lo && p0 < hi)) *first = 1, *last = 0;
        return;
    }
    double a = (lo - p0) / dp, b = (hi - p0) / dp;
    if (a > b) std::swap(a, b);
    // Beyond the row (or NaN) leaves that side as it is.
    if (a > *first) *first = a > double(*last) ? *last + 1 : int(std::floor(a));
    if (b < *last) *last = b < double(*first) ? *first - 1 : int(std::ceil(b));
}

VVIS_CPU_CLONES __attribute__((flatten)) void warp_rows(const WarpRows& a, int row_begin,
                                                        int row_end) {
    const float* in = a.in;
    const int *cov = a.cov, *lo = a.lo, *hi = a.hi;
    const uint8_t* fast = a.fast;
    const int W = a.W, H = a.H, width = a.width;
    const double x00 = a.x00, y00 = a.y00, dxx = a.dxx, dyx = a.dyx, dxy = a.dxy, dyy = a.dyy;
    const SwFootprint& footprint = *a.footprint;
    Image* image = a.image;
    for (int py = row_begin; py != row_end; ++py) {
        int first, last;
        footprint.row(py, &first, &last);
        const double bx = x00 + py * dxy, by = y00 + py * dyy;
        // Pixels whose taps all miss the touched box come out exactly 0 either way: they are
        // zero-filled with those outside the footprint.
        clip_line(bx, dxx, a.tx_lo, a.tx_hi, &first, &last);
        clip_line(by, dyx, a.ty_lo, a.ty_hi, &first, &last);
        // Then to the hull of the touched intervals of the rows this row's taps read.
        if (first <= last) {
            const double ya = by + first * dyx, yb = by + last * dyx;
            int lo_x, hi_x;
            if (!a.touched->hull(int(std::floor(std::min(ya, yb))),
                                 int(std::floor(std::max(ya, yb))) + 1, &lo_x, &hi_x))
                first = 1, last = 0;
            else
                clip_line(bx, dxx, double(lo_x) - 1 - kTapMargin, double(hi_x) + 1 + kTapMargin,
                          &first, &last);
        }
        float* out = image->pixel(0, py);
        // Every pixel is written (the image comes without a zero fill): empty outside
        // the footprint and where no tap is covered.
        if (first > last) first = width, last = width - 1;
        std::memset(out, 0, sizeof(float) * 4 * size_t(first));
        std::memset(out + 4 * size_t(last + 1), 0, sizeof(float) * 4 * size_t(width - 1 - last));
        // One pixel (also the edges of the footprint and the leftovers of the loop below).
        const auto one = [&](int px) {
            const double x = bx + px * dxx, y = by + px * dyx;
            float* o = out + 4 * size_t(px);
            if (!(x > -1 && y > -1 && x < W && y < H)) {
                o[0] = o[1] = o[2] = o[3] = 0;
                return;
            }
            // floor(x) for x > -1 as a truncation of x + 1 (one cvttsd2si; std::floor
            // is a long SSE2 emulation without SSE4.1 and was the warp's hottest
            // code). Where x + 1 rounds up to an integer (x within an ulp below one, or in
            // (-1e-16, 0)), x0 is one more than floor(x) and fx = x - x0 a hair below 0:
            // clamped to 0, the weights of that tap pair are 1 and 0 instead of 0 and 1,
            // the same pixel value.
            const int x0 = int(x + 1.0) - 1, y0 = int(y + 1.0) - 1;
            const float fx = std::max(float(x - x0), 0.0f), fy = std::max(float(y - y0), 0.0f);
            if (y0 >= 0 && y0 + 1 < H && x0 >= lo[y0] && x0 <= hi[y0]) {
                const float* p0 = in + 4 * (size_t(y0) * size_t(W) + size_t(x0));
                const float w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy,
                            w11 = fx * fy;
                const v8f row0 = {w00, w00, w00, w00, w10, w10, w10, w10};
                const v8f row1 = {w01, w01, w01, w01, w11, w11, w11, w11};
                const v4f r = bilinear(p0, p0 + 4 * size_t(W), row0, row1);
                std::memcpy(o, &r, sizeof r);
                return;
            }
            const float wt[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
            const int xs[4] = {x0, x0 + 1, x0, x0 + 1}, ys[4] = {y0, y0, y0 + 1, y0 + 1};
            float acc[4] = {0, 0, 0, 0}, weight = 0;
            for (int k = 0; k < 4; ++k) {
                if (ys[k] < 0 || ys[k] >= H || xs[k] < cov[4 * size_t(ys[k])] ||
                    xs[k] > cov[4 * size_t(ys[k]) + 1])
                    continue;
                const float* p = in + 4 * (size_t(ys[k]) * size_t(W) + size_t(xs[k]));
                for (int ch = 0; ch < 4; ++ch) acc[ch] += wt[k] * p[ch];
                weight += wt[k];
            }
            if (!(weight > 1e-6f)) {
                o[0] = o[1] = o[2] = o[3] = 0;
                return;
            }
            for (int ch = 0; ch < 4; ++ch) o[ch] = acc[ch] / weight;
        };
        // Four pixels at a time of [ia, ib], the pixels surely inside (-1, W) x (-1, H) (the
        // margin covers the rounding of bx + px dxx, ~1e-13 here), where all four are fully
        // covered: the positions, floors and weights as vectors (lane by lane the same
        // operations as one(), so the same image), then per pixel its four taps. The others,
        // at the row's ends and the footprint's edges, one by one.
        int ia = first, ib = last;
        inner_line(bx, dxx, -1.0, double(W), &ia, &ib);
        inner_line(by, dyx, -1.0, double(H), &ia, &ib);
        int px = first;
        for (; px < std::min(ia, last + 1); ++px) one(px);
        for (; px + 3 <= ib; px += 4) {
            const v4d pv = {double(px), double(px + 1), double(px + 2), double(px + 3)};
            const v4d x = bx + pv * dxx, y = by + pv * dyx;
            const v4i x0 = __builtin_convertvector(x + 1.0, v4i) - 1;
            const v4i y0 = __builtin_convertvector(y + 1.0, v4i) - 1;
            // Inside, x0 in [-1, W - 1] and y0 in [-1, H - 1]: fast[] is defined there.
            const v4i idx = y0 * W + x0;
            if (!(fast[idx[0]] & fast[idx[1]] & fast[idx[2]] & fast[idx[3]])) {
                for (int k = 0; k < 4; ++k) one(px + k);
                continue;
            }
            const v4f zero = {0, 0, 0, 0};
            v4f fx = __builtin_convertvector(x - __builtin_convertvector(x0, v4d), v4f);
            v4f fy = __builtin_convertvector(y - __builtin_convertvector(y0, v4d), v4f);
            fx = fx < zero ? zero : fx;  // std::max(fx, 0) of one(), -0 included
            fy = fy < zero ? zero : fy;
            const v4f w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy,
                      w11 = fx * fy;
            // Pixel k's weights: lanes k and 4 + k of these, spread over the halves by a
            // shuffle (built lane by lane instead, the warp took 0.48 -> 0.65 ms on ML).
            const v8f row0 = __builtin_shufflevector(w00, w10, 0, 1, 2, 3, 4, 5, 6, 7);
            const v8f row1 = __builtin_shufflevector(w01, w11, 0, 1, 2, 3, 4, 5, 6, 7);
            const auto pixel = [&](auto k) {
                constexpr int K = decltype(k)::value;
                const float* p0 = in + 4 * ptrdiff_t(idx[K]);
                const v8f w0 =
                    __builtin_shufflevector(row0, row0, K, K, K, K, K + 4, K + 4, K + 4, K + 4);
                const v8f w1 =
                    __builtin_shufflevector(row1, row1, K, K, K, K, K + 4, K + 4, K + 4, K + 4);
                const v4f r = bilinear(p0, p0 + 4 * size_t(W), w0, w1);
                std::memcpy(out + 4 * size_t(px + K), &r, sizeof r);
            };
            pixel(std::integral_constant<int, 0>{});
            pixel(std::integral_constant<int, 1>{});
            pixel(std::integral_constant<int, 2>{});
            pixel(std::integral_constant<int, 3>{});
        }
        for (; px <= last; ++px) one(px);
    }
}

}  // namespace

void sw_warp(const SwFactor& f, const Camera& camera, const double box_max[3],
             const double spacing[3], const float* inter, const std::vector<int>& cover,
             Image* image) {
    // Final pixel -> intermediate position: the ray through the pixel meets the
    // intermediate plane at X = u_P - w_P su + tu (likewise Y), P the pixel's point on the
    // camera plane in voxel units.
    const auto intermediate = [&](double px, double py, double* x, double* y) {
        Vec3 o, d;
        camera.ray(px, py, &o, &d);
        const double p[3] = {o.x / spacing[0], o.y / spacing[1], o.z / spacing[2]};
        *x = f.scale * (p[f.axis_u] - p[f.axis] * f.su + f.tu);
        *y = f.scale * (p[f.axis_v] - p[f.axis] * f.sv + f.tv);
    };
    double x00, y00, x10, y10, x01, y01;
    intermediate(0, 0, &x00, &y00);
    intermediate(1, 0, &x10, &y10);
    intermediate(0, 1, &x01, &y01);
    const double dxx = x10 - x00, dyx = y10 - y00, dxy = x01 - x00, dyy = y01 - y00;
    const int W = f.width, H = f.height;
    // Rows y and y + 1 both covered on [both_lo[y], both_hi[y]]: the four taps of a pixel
    // there need no coverage test and no renormalisation.
    std::vector<int> both_lo(size_t(std::max(H, 1)), 1), both_hi(size_t(std::max(H, 1)), 0);
    for (int y = 0; y + 1 < H; ++y) {
        both_lo[size_t(y)] = std::max(cover[4 * size_t(y)], cover[4 * size_t(y + 1)]);
        both_hi[size_t(y)] = std::min(cover[4 * size_t(y) + 1], cover[4 * size_t(y + 1) + 1]) - 1;
    }
    // The box of touched pixels [X0, X1] x [Y0, Y1]: a tap pair x0, x0 + 1 meets it only
    // for x in (X0 - 1, X1 + 1), likewise y.
    int X0 = W, X1 = -1, Y0 = H, Y1 = -1;
    for (int y = 0; y < H; ++y) {
        const int lo_y = cover[4 * size_t(y) + 2], hi_y = cover[4 * size_t(y) + 3];
        if (lo_y > hi_y) continue;
        X0 = std::min(X0, lo_y), X1 = std::max(X1, hi_y);
        Y0 = std::min(Y0, y), Y1 = y;
    }
    // Nothing touched: the box is (0, 1)^2, and the per-row hull cuts every pixel.
    if (X0 > X1) X0 = Y0 = 1, X1 = Y1 = 0;
    const SwTouched touched(cover);
    const SwFootprint footprint(camera, box_max);
    const float* in = inter;
    const int* cov = cover.data();
    const int* lo = both_lo.data();
    const int* hi = both_hi.data();
    // The cells' fast flags, with a guard row before (y0 = -1, and x0 = -1 of row 0). The
    // last column is never fast (a cell there has no right-hand taps; both_hi <= W - 2), so
    // x0 = -1 of row y0 reads a zero. Rows in parallel: at intermediate scale 8 the table of
    // a large volume has hundreds of MB.
    LargeVector<uint8_t> fast_cells(size_t(W) * size_t(H + 1) + 1);  // not zero-filled
    uint8_t* fast = fast_cells.data() + W + 1;
    std::memset(fast_cells.data(), 0, size_t(W) + 1);
    tbb::parallel_for(tbb::blocked_range<int>(0, H), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            uint8_t* row = fast + size_t(y) * size_t(W);
            std::memset(row, 0, size_t(W));
            // One memset (a byte loop here reloaded its bound hi[y] per byte, as the stores
            // may alias it, and was not vectorised: 80 of the sphere's 320 us of warp).
            const int a = std::max(lo[y], 0), b = std::min(hi[y], W - 2);
            if (y + 1 < H && a <= b) std::memset(row + a, 1, size_t(b - a + 1));
        }
    });
    const WarpRows rows{in,
                        cov,
                        lo,
                        hi,
                        fast,
                        W,
                        H,
                        image->width,
                        x00,
                        y00,
                        dxx,
                        dyx,
                        dxy,
                        dyy,
                        double(X0) - 1 - kTapMargin,
                        double(X1) + 1 + kTapMargin,
                        double(Y0) - 1 - kTapMargin,
                        double(Y1) + 1 + kTapMargin,
                        &touched,
                        &footprint,
                        image};
    // On several threads the rows go from the bottom up. TBB keeps the first part of a split
    // range on the calling thread and offers the rest, so the calling thread composites the
    // first intermediate rows; seen along z (v = y) those are the bottom of the image, which
    // it then warps, reading lines it holds rather than lines in the other core (~190 ns
    // each on these VMs). A/B minima, 2 threads 165-211 ns apart, linear, warp ms: views
    // along z ML 128^3 0.251 -> 0.241, sphere 256^3 0.152 -> 0.133; along x (intermediate
    // rows across the image's rows) ML 0.223 -> 0.209, the sphere and the sample unchanged;
    // the diagonal views, also sliced along x, gain most (ML 0.381 -> 0.319, sphere 0.238 ->
    // 0.194), for a reason not pinned down. An order chosen per view from the sign of its
    // row step was slower (the output rows then changed threads between views). With the
    // threads 45-83 ns apart both orders take the same time; one thread keeps the top-down
    // order (bottom up, its warp took 1-2 % longer).
    const int height = image->height;
    const bool up =
        tbb::this_task_arena::max_concurrency() > 1 &&
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism) > 1;
    tbb::parallel_for(tbb::blocked_range<int>(0, height, 8), [&](const tbb::blocked_range<int>& r) {
        if (up)
            warp_rows(rows, height - r.end(), height - r.begin());
        else
            warp_rows(rows, r.begin(), r.end());
    });
}

}  // namespace vvis
