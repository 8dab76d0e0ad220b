// The CPU side of the texture renderers (no GL here): where the slices of an axis-aligned
// stack lie, which stack a view uses, and the classified texels of a slice.
//
// A stack along axis a has S slices (a power of two, vvis preferences 5.1) spaced evenly
// over the box of voxel centres [0, L_a], L_a = (n_a - 1) s_a, so slice m lies at
// m L_a / (S - 1); each slice is a T_u x T_v texture (powers of two) whose texel centres
// span the box in the two other axes. The volume is resampled to them trilinearly.
//
// Texels are classified per DESIGN section 3: at the texel's density and gradient length
// classify's material table gives tau and the source q (shaded for the view's headlight);
// a slice stands for the slab of length delta_ray = slab / |cos theta| that a ray crosses
// between two slices, so the texel holds alpha = 1 - exp(-tau delta_ray) and the
// premultiplied colour q (1 - exp(-tau delta_ray)) / tau. The two end slices (on the box
// faces) stand for half a slab each, so S slices cover exactly the S - 1 slabs of the box.
#pragma once

#include <cstdint>
#include <vector>

#include "cpu/camera.h"
#include "cpu/renderer.h"

namespace vvis::gl {

struct StackGeometry {
    int axis = 2;                  // the stack's normal: 0 = x, 1 = y, 2 = z
    int u = 0, v = 1;              // the in-plane axes, u < v
    int slices = 2;                // S
    int size_u = 2, size_v = 2;    // T_u, T_v
    double extent[3] = {1, 1, 1};  // box of voxel centres, world units

    double slab() const { return extent[axis] / double(slices - 1); }
    double position(int m) const { return slab() * m; }  // world coordinate along axis
    // Texture coordinate of a world coordinate along in-plane axis `a` (u or v).
    double texcoord(int a, double world) const;
    size_t texels() const { return size_t(size_u) * size_t(size_v); }
};

int next_power_of_two(int n);
bool is_power_of_two(int n);

// The geometry of the stack along `axis`: texture_size / slices 0 = the next power of two
// at or above the volume's largest dimension (texture) / its dimension along axis (slices).
StackGeometry stack_geometry(const Scene& scene, int axis, int texture_size, int slices);

// |cos| of the angle between the central viewing ray and each axis, and the stacks a view
// uses best first: stacks[0] faces the view best. Ties go to the lower axis.
struct StackChoice {
    double cosine[3] = {0, 0, 0};
    int order[3] = {2, 0, 1};
};
StackChoice choose_stacks(const Camera& camera);

// Premultiplied RGBA float texels of slice m (T_u x T_v, u fastest) for rays crossing the
// slab at `delta_ray` world units, lit by `light` (headlight: half vector = light).
struct SliceShading {
    double delta_ray = 1;
    Vec3 light{0, 0, 1};
};
void classify_slice(const Scene& scene, const StackGeometry& g, int m, const SliceShading& s,
                    float* rgba);

// Gradient-aware slab (vvis manual 6.1.1): the exact segment integral of the 2D TF from the
// texel on slice `front` to the texel at the same position on slice `back` (a neighbour;
// the perpendicular assumption of vvis), over delta_ray.
void integrate_slab(const Scene& scene, const StackGeometry& g, int front, int back,
                    const SliceShading& s, float* rgba);

// Density and the lighting terms |n.l|, |n.h| of slice m, for the pre-integrated shader:
// 1 channel (density) when `lit` is false, else 3 (density, |n.l|, |n.h|).
void sample_slice(const Scene& scene, const StackGeometry& g, int m, const Vec3& light, bool lit,
                  float* out);

}  // namespace vvis::gl
