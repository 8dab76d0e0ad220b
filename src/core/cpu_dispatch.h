// VVIS_CPU_CLONES: compiles a hot kernel twice, for x86-64-v3 (AVX2, FMA, BMI2, SSE4.1's
// roundsd/roundps, F16C: Intel since 2013, AMD since 2015) and for the x86-64 baseline
// the project builds for, and picks one when the program is loaded (GCC's function
// multiversioning: an ifunc resolver asks the CPU). So a vvis built once runs on any
// x86-64 machine and uses the newer instructions where they exist, without -march=native.
//
// The project builds with -ffp-contract=off (CMakeLists.txt): without it GCC turns a * b + c
// into an FMA in the x86-64-v3 version (45 of them in the shear-warp composite), which
// rounds differently (images differed by up to 5e-4). With it, and without -ffast-math,
// both versions compute the same floating-point results: an image does not depend on which
// one ran (checked: 16-bit TIFFs of both, cmp).
//
// Only for GCC on x86-64 Linux; elsewhere (Clang, other CPUs) the macro is empty, as it is
// with -DVVIS_NO_CPU_CLONES (cmake -DVVIS_CPU_CLONES=OFF: the baseline code only, to check
// that both give one image).
// glibc is required (the clones are ifuncs: musl has none); <cstddef> brings __GLIBC__.
#pragma once

#include <cstddef>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    defined(__GLIBC__) && !defined(VVIS_NO_CPU_CLONES)
#define VVIS_CPU_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define VVIS_CPU_CLONES
#endif
