// Transfer functions that benches and the benchmark suite share: as XML text (tf_xml.h) or
// built directly.
#pragma once

#include <algorithm>
#include <string>

#include "classify/transfer_function.h"

namespace vvis {

// A box item of the presets: density (clamped to [0, 1]) x gradient ranges, white specular
// 0.2 with glossiness 20.
inline TfItem preset_box(const std::string& description, double d0, double d1, double g0, double g1,
                         Rgb emissive, Rgb diffuse, double absorptivity) {
    BoxItem b;
    b.density = {std::clamp(d0, 0.0, 1.0), std::clamp(d1, 0.0, 1.0)};
    b.gradient = {g0, g1};
    b.emissive = emissive;
    b.diffuse = diffuse;
    b.specular = {0.2f, 0.2f, 0.2f};
    b.glossiness = 20;
    b.absorptivity = absorptivity;
    TfItem i;
    i.description = description;
    i.shape = b;
    return i;
}

// A vvis-style ordered set of boxes over density x gradient around the boundary density d:
// the boundary itself where the gradient is long (lit, dense), the material above it where
// the gradient is short (faint, emissive), and a thin glowing shell below it: for 8-bit data
// 256 x 256 material-table cells of three materials, a TF whose table is large and whose
// materials are few.
inline TransferFunction boundary_boxes_tf(double d) {
    TransferFunction tf;
    tf.items.push_back(preset_box("boundary: strong gradient", d - 0.06, d + 0.06, 0.25, 1,
                                  {0.05f, 0.05f, 0.05f}, {0.9f, 0.8f, 0.6f}, 1.5));
    tf.items.push_back(preset_box("inside: weak gradient", d + 0.06, 1, 0, 0.25,
                                  {0.02f, 0.04f, 0.1f}, {0.1f, 0.2f, 0.5f}, 0.05));
    tf.items.push_back(preset_box("shell below", d - 0.15, d - 0.06, 0, 1, {0.15f, 0.03f, 0.02f},
                                  {0, 0, 0}, 0.03));
    return tf;
}

// Opacity 0 below 112/255, 1 above 144/255 per voxel length, white, Phong ka 0.2 kd 0.7
// ks 0.3 n 20: the TF of the Marschner-Lobb speed and accuracy targets (issues 4, 5, 8).
inline const char* marschner_lobb_ramp_tf_xml() {
    return R"(<vvis-transfer-function version="1">
  <curve description="ML ramp: opacity 0 below 112, 1 above 144 of 255">
    <point density="0.4392156862745098" r="1" g="1" b="1" opacity="0"/>
    <point density="0.5647058823529412" r="1" g="1" b="1" opacity="1"/>
    <point density="1" r="1" g="1" b="1" opacity="1"/>
    <shading ambient="0.2" diffuse="0.7" specular="0.3" exponent="20"/>
  </curve>
</vvis-transfer-function>)";
}

}  // namespace vvis
