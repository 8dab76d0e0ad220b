# Turns each shader file into a C++ raw string constant in one header (run by CMake at
# build time): shaders/preint.frag -> vvis::gl::shader_source::preint_frag.
file(WRITE ${OUT}.tmp "// Generated from shaders/ by shaders/embed.cmake; do not edit.\n#pragma once\n")
file(APPEND ${OUT}.tmp "namespace vvis::gl::shader_source {\n")
foreach(f ${FILES})
  get_filename_component(name ${f} NAME)
  string(REPLACE "." "_" name ${name})
  file(READ ${f} text)
  file(APPEND ${OUT}.tmp "inline constexpr const char* ${name} = R\"vvis_glsl(${text})vvis_glsl\";\n")
endforeach()
file(APPEND ${OUT}.tmp "}  // namespace vvis::gl::shader_source\n")
file(RENAME ${OUT}.tmp ${OUT})
