// The view convention (DESIGN.md section 3) as rays: one camera for every renderer.
#pragma once

#include <cmath>

#include "cpu/renderer.h"

namespace vvis {

struct Vec3 {
    double x = 0, y = 0, z = 0;
    Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
    Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
    Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
    double dot(const Vec3& o) const { return x * o.x + y * o.y + z * o.z; }
    Vec3 cross(const Vec3& o) const {
        return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x};
    }
    double length() const { return std::sqrt(dot(*this)); }
    Vec3 normalized() const {
        const double l = length();
        return l > 0 ? *this * (1.0 / l) : *this;
    }
};

struct Camera {
    Vec3 centre;   // orbit centre (centre of the box of voxel centres)
    Vec3 forward;  // viewing direction
    Vec3 right, up;
    double pixel_size = 1;  // world units per pixel in the plane through the centre
    bool perspective = false;
    double eye_distance = 0;  // perspective: eye to centre
    int width = 1, height = 1;

    // The ray through the centre of pixel (px, py); dir is unit length.
    void ray(double px, double py, Vec3* origin, Vec3* dir) const {
        const double u = (px + 0.5 - 0.5 * width) * pixel_size;
        const double v = (0.5 * height - (py + 0.5)) * pixel_size;
        const Vec3 on_plane = centre + right * u + up * v;
        if (!perspective) {
            *origin = on_plane;
            *dir = forward;
        } else {
            *origin = centre - forward * eye_distance;
            *dir = (on_plane - *origin).normalized();
        }
    }
    // Headlight: light from the camera; the half vector equals it for a directional light
    // seen along the view direction.
    Vec3 light() const { return forward * -1.0; }
};

// max_extent: the largest of n * spacing over the axes (zoom 1 shows 1.5 x that).
Camera make_camera(const View& view, const double box_max[3], double max_extent);

// Intersects origin + t*dir with the box [0, box_max]; false when it misses. t0 may be < 0
// for an orthographic ray starting inside; callers clamp it for perspective eyes.
bool clip_to_box(const Vec3& origin, const Vec3& dir, const double box_max[3], double* t0,
                 double* t1);

}  // namespace vvis

namespace vvis {
// The camera of a view of a scene: make_camera with the volume's largest extent.
Camera scene_camera(const Scene& scene, const View& view);
}  // namespace vvis
