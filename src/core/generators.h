// Synthetic volumes for tests and benchmarks, each with its continuous function where it
// has one, so that renderers can be compared against the exact field.
//
// Stored values: float32 holds the value itself; integer types hold round(value), clamped
// to the type's range. Generators that describe a value in [0, 1] (Marschner-Lobb, the
// smooth ball) scale it by the type's maximum (255, 65535) for integer types. Every volume
// has spacing 1 unless given, and update_value_range() has been called.
// Large volumes are filled in parallel over z-slices; the values never depend on the thread
// count (noise uses one seeded stream per slice).
#pragma once

#include <cstdint>

#include "core/volume.h"

namespace vvis {

// Marschner & Lobb, "An evaluation of reconstruction filters for volume rendering" (1994),
// eq. 2: rho = (1 - sin(pi z / 2) + alpha (1 + cos(2 pi f_M cos(pi r / 2)))) / (2 (1 + alpha)),
// r = sqrt(x^2 + y^2), f_M = 6, alpha = 0.25, on [-1, 1]^3; rho is in [0, 1].
double marschner_lobb(double x, double y, double z);

// n^3 samples of marschner_lobb at -1 + 2 i / (n - 1) on each axis (n >= 2): uint8 stores
// round(rho * 255), uint16 round(rho * 65535), float32 rho; int16 round(rho * 32767).
Volume make_marschner_lobb(int64_t n, VoxelType type = VoxelType::UInt8);

// Smooth indicator of a ball: clamp(0.5 + (radius - r) / width, 0, 1), r the distance from
// the centre; the signed distance radius - r is smoothed over `width`. width <= 0 gives the
// hard ball: 1 for r <= radius, else 0.
double smooth_ball(double r, double radius, double width);

// A ball centred at the volume centre ((n-1)/2 in voxel coordinates on each axis), radius in
// voxels, r measured in voxels: value = outside + smooth_ball(r, radius, width) *
// (inside - outside). width 0 is the hard ball.
Volume make_sphere(const Dims& dims, VoxelType type, double radius, double inside, double outside,
                   double width = 0);

// Two concentric balls: inner (radius_inner, value_inner) inside outer (radius_outer,
// value_outer) on background; smooth over width as make_sphere.
Volume make_nested_spheres(const Dims& dims, VoxelType type, double radius_outer,
                           double radius_inner, double value_outer, double value_inner,
                           double background, double width = 0);

// The test sphere of the benches and of `reference --analytic sphere`: a ball of radius
// 0.35 (n - 1) voxels around the centre of an n^3 grid, value 1 inside and 0 outside, its
// surface smoothed over 2 voxels (smooth_ball). test_sphere gives the continuous value in
// [0, 1] at voxel coordinates (x, y, z); make_test_sphere stores it scaled like
// make_marschner_lobb.
double test_sphere(int64_t n, double x, double y, double z);
Volume make_test_sphere(int64_t n, VoxelType type = VoxelType::UInt8);

// Every voxel holds value.
Volume make_constant(const Dims& dims, VoxelType type, double value, const Spacing& spacing = {});

// Uniform noise in [low, high], reproducible: voxel values come from std::mt19937_64 seeded
// per slice from seed (53-bit uniforms, so the same on every platform).
Volume make_noise(const Dims& dims, VoxelType type, uint64_t seed, double low = 0,
                  double high = 255);

// value = offset + a_x * x_world + a_y * y_world + a_z * z_world with world = index *
// spacing: an exact linear field for gradient tests.
Volume make_ramp(const Dims& dims, VoxelType type, const Spacing& spacing, double a_x, double a_y,
                 double a_z, double offset = 0);

}  // namespace vvis
