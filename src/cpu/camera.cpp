#include "cpu/camera.h"

#include <algorithm>
#include <limits>

namespace vvis {

Camera make_camera(const View& view, const double box_max[3], double max_extent) {
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    const double az = view.azimuth * kDeg, el = view.elevation * kDeg;
    Camera c;
    c.centre = {0.5 * box_max[0], 0.5 * box_max[1], 0.5 * box_max[2]};
    // Camera position direction from the centre: +Z at azimuth 0, elevation 0; azimuth
    // turns it about +Y, elevation raises it towards +Y.
    const Vec3 to_camera{std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el)};
    c.forward = to_camera * -1.0;
    c.right = {std::cos(az), 0, -std::sin(az)};
    c.up = c.right.cross(c.forward);
    c.width = view.width;
    c.height = view.height;
    c.pixel_size = 1.5 * max_extent / view.zoom / view.height;
    c.perspective = view.perspective;
    if (view.perspective)
        c.eye_distance =
            0.5 * view.height * c.pixel_size / std::tan(0.5 * view.field_of_view * kDeg);
    return c;
}

bool clip_to_box(const Vec3& origin, const Vec3& dir, const double box_max[3], double* t0,
                 double* t1) {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    const double o[3] = {origin.x, origin.y, origin.z};
    const double d[3] = {dir.x, dir.y, dir.z};
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
            if (o[a] < 0 || o[a] > box_max[a]) return false;
            continue;
        }
        double ta = (0 - o[a]) / d[a], tb = (box_max[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        lo = std::max(lo, ta);
        hi = std::min(hi, tb);
    }
    *t0 = lo;
    *t1 = hi;
    return lo <= hi;
}

}  // namespace vvis

namespace vvis {
Camera scene_camera(const Scene& scene, const View& view) {
    const Dims d = scene.volume->dims();
    const Spacing s = scene.volume->spacing();
    const double extent = std::max({double(d.x) * s.x, double(d.y) * s.y, double(d.z) * s.z});
    return make_camera(view, scene.box_max, extent);
}
}  // namespace vvis
