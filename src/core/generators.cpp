#include "core/generators.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <random>
#include <type_traits>

#include "core/error.h"

namespace vvis {

namespace {

constexpr double kPi = 3.14159265358979323846;

template <class T>
T to_stored(double value) {
    if constexpr (std::is_floating_point_v<T>) {
        return T(value);
    } else {
        if (!(value == value)) return T(0);
        const double lo = double(std::numeric_limits<T>::lowest());
        const double hi = double(std::numeric_limits<T>::max());
        return T(std::lround(value < lo ? lo : (value > hi ? hi : value)));
    }
}

// Value of 1.0 for generators of [0, 1] fields in each type.
double unit_scale(VoxelType type) {
    switch (type) {
        case VoxelType::UInt8:
            return 255.0;
        case VoxelType::UInt16:
            return 65535.0;
        case VoxelType::Int16:
            return 32767.0;
        case VoxelType::Float32:
            break;
    }
    return 1.0;
}

// Fills a new volume with value_at(i, j, k) (a double), in parallel over z.
template <class F>
Volume fill(const Dims& dims, VoxelType type, const Spacing& spacing, F&& value_at) {
    VVIS_CHECK(dims.x > 0 && dims.y > 0 && dims.z > 0);
    Volume vol(dims, type, spacing);
    visit_voxels(vol, [&](auto* voxels) {
        using T = std::remove_pointer_t<decltype(voxels)>;
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, dims.z, 1),
                          [&](const tbb::blocked_range<int64_t>& r) {
                              for (int64_t k = r.begin(); k < r.end(); ++k)
                                  for (int64_t j = 0; j < dims.y; ++j) {
                                      T* row = voxels + vol.index(0, j, k);
                                      for (int64_t i = 0; i < dims.x; ++i)
                                          row[i] = to_stored<T>(value_at(i, j, k));
                                  }
                          });
    });
    vol.update_value_range();
    return vol;
}

double centre_distance(const Dims& d, int64_t i, int64_t j, int64_t k) {
    const double x = double(i) - 0.5 * double(d.x - 1);
    const double y = double(j) - 0.5 * double(d.y - 1);
    const double z = double(k) - 0.5 * double(d.z - 1);
    return std::sqrt(x * x + y * y + z * z);
}

// SplitMix64 (Steele, Lea, Flood 2014) to derive independent per-slice seeds.
uint64_t splitmix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

}  // namespace

double marschner_lobb(double x, double y, double z) {
    constexpr double f_m = 6.0, alpha = 0.25;
    const double r = std::sqrt(x * x + y * y);
    const double rho_r = std::cos(2.0 * kPi * f_m * std::cos(kPi * r / 2.0));
    return (1.0 - std::sin(kPi * z / 2.0) + alpha * (1.0 + rho_r)) / (2.0 * (1.0 + alpha));
}

Volume make_marschner_lobb(int64_t n, VoxelType type) {
    VVIS_CHECK(n >= 2);
    const double scale = unit_scale(type);
    const double step = 2.0 / double(n - 1);
    return fill({n, n, n}, type, {}, [&](int64_t i, int64_t j, int64_t k) {
        return scale * marschner_lobb(-1.0 + step * double(i), -1.0 + step * double(j),
                                      -1.0 + step * double(k));
    });
}

double smooth_ball(double r, double radius, double width) {
    if (!(width > 0)) return r <= radius ? 1.0 : 0.0;
    const double t = 0.5 + (radius - r) / width;
    return t < 0 ? 0.0 : (t > 1 ? 1.0 : t);
}

Volume make_sphere(const Dims& dims, VoxelType type, double radius, double inside, double outside,
                   double width) {
    return fill(dims, type, {}, [&](int64_t i, int64_t j, int64_t k) {
        const double t = smooth_ball(centre_distance(dims, i, j, k), radius, width);
        return outside + t * (inside - outside);
    });
}

double test_sphere(int64_t n, double x, double y, double z) {
    const double c = 0.5 * double(n - 1);
    const double r = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
    return smooth_ball(r, 0.35 * double(n - 1), 2.0);
}

Volume make_test_sphere(int64_t n, VoxelType type) {
    VVIS_CHECK(n >= 2);
    const double scale = unit_scale(type);
    return fill({n, n, n}, type, {}, [&](int64_t i, int64_t j, int64_t k) {
        return scale * test_sphere(n, double(i), double(j), double(k));
    });
}

Volume make_nested_spheres(const Dims& dims, VoxelType type, double radius_outer,
                           double radius_inner, double value_outer, double value_inner,
                           double background, double width) {
    return fill(dims, type, {}, [&](int64_t i, int64_t j, int64_t k) {
        const double r = centre_distance(dims, i, j, k);
        const double outer = smooth_ball(r, radius_outer, width);
        const double inner = smooth_ball(r, radius_inner, width);
        const double shell = background + outer * (value_outer - background);
        return shell + inner * (value_inner - shell);
    });
}

Volume make_constant(const Dims& dims, VoxelType type, double value, const Spacing& spacing) {
    return fill(dims, type, spacing, [&](int64_t, int64_t, int64_t) { return value; });
}

Volume make_noise(const Dims& dims, VoxelType type, uint64_t seed, double low, double high) {
    VVIS_CHECK(dims.x > 0 && dims.y > 0 && dims.z > 0);
    Volume vol(dims, type);
    visit_voxels(vol, [&](auto* voxels) {
        using T = std::remove_pointer_t<decltype(voxels)>;
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, dims.z, 1),
                          [&](const tbb::blocked_range<int64_t>& r) {
                              for (int64_t k = r.begin(); k < r.end(); ++k) {
                                  std::mt19937_64 rng(splitmix64(seed ^ splitmix64(uint64_t(k))));
                                  T* slice = voxels + vol.index(0, 0, k);
                                  for (int64_t v = 0; v < dims.x * dims.y; ++v) {
                                      // 53 random bits -> [0, 1]; std distributions differ
                                      // between standard libraries.
                                      const double u = double(rng() >> 11) * 0x1p-53;
                                      slice[v] = to_stored<T>(low + u * (high - low));
                                  }
                              }
                          });
    });
    vol.update_value_range();
    return vol;
}

Volume make_ramp(const Dims& dims, VoxelType type, const Spacing& spacing, double a_x, double a_y,
                 double a_z, double offset) {
    return fill(dims, type, spacing, [&](int64_t i, int64_t j, int64_t k) {
        return offset + a_x * (double(i) * spacing.x) + a_y * (double(j) * spacing.y) +
               a_z * (double(k) * spacing.z);
    });
}

}  // namespace vvis
