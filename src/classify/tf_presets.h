// Transfer functions that benches and the benchmark suite share, as XML text (tf_xml.h).
#pragma once

namespace vvis {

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
