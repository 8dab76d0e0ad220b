cmake_minimum_required(VERSION 3.18)
project(vvis VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra -Werror)
# No fused multiply-adds the source does not ask for: GCC contracts a * b + c by default in
# C++ wherever the target has FMA (the x86-64-v3 clones of core/cpu_dispatch.h, aarch64),
# which would make images depend on the CPU that ran them.
add_compile_options(-ffp-contract=off)

option(VVIS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VVIS_BUILD_BENCH "Build the benchmarks in bench/" ON)
# OFF: the hot kernels only for the x86-64 baseline (src/core/cpu_dispatch.h), e.g. to check
# that both versions render the same images.
option(VVIS_CPU_CLONES "Compile the hot CPU kernels for x86-64-v3 too, chosen at load time" ON)
if(NOT VVIS_CPU_CLONES)
  add_compile_definitions(VVIS_NO_CPU_CLONES)
endif()

# Every dependency is a Debian package (scripts/install-deps).
find_package(PkgConfig REQUIRED)
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)
find_package(TIFF REQUIRED)
find_package(CLI11 CONFIG QUIET)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(Threads REQUIRED)

# ---- vvis_core: volume, readers/writers, gradients, histograms, images, generators ----
file(GLOB VVIS_CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp src/core/io/*.cpp)
add_library(vvis_core STATIC ${VVIS_CORE_SOURCES})
target_include_directories(vvis_core PUBLIC src)
target_link_libraries(vvis_core PUBLIC TBB::tbb Threads::Threads
                      PRIVATE ZLIB::ZLIB TIFF::TIFF PkgConfig::STB)
# DICOM import (src/core/io/dicom.cpp): GDCM from Debian's libgdcm-dev (GDCMConfig.cmake;
# without libgdcm-tools it notes, harmlessly, that the gdcm* programs are missing).
find_package(GDCM REQUIRED)
target_link_libraries(vvis_core PRIVATE gdcmMSFF gdcmDSED gdcmDICT gdcmCommon)

# The classification (src/classify), CPU renderers (src/cpu) and GL (src/gl) libraries
# join here as their sources arrive; see the README in each folder.
file(GLOB VVIS_CLASSIFY_SOURCES CONFIGURE_DEPENDS src/classify/*.cpp)
if(VVIS_CLASSIFY_SOURCES)
  find_package(pugixml REQUIRED)
  add_library(vvis_classify STATIC ${VVIS_CLASSIFY_SOURCES})
  target_link_libraries(vvis_classify PUBLIC vvis_core PRIVATE pugixml::pugixml)
  set(VVIS_HAVE_CLASSIFY ON)
endif()

file(GLOB VVIS_CPU_SOURCES CONFIGURE_DEPENDS src/cpu/*.cpp)
if(VVIS_CPU_SOURCES)
  add_library(vvis_cpu STATIC ${VVIS_CPU_SOURCES})
  target_link_libraries(vvis_cpu PUBLIC vvis_classify)
  set(VVIS_HAVE_CPU ON)
endif()

# ---- vvis_gl: contexts (EGL headless, OSMesa, GLFW), texture renderers, CPU image upload ----
# GLAD is generated at build time from Debian's python3-glad (DESIGN section 5); OSMesa is
# dlopen'ed at run time, so a machine without it still has EGL and every CPU renderer.
file(GLOB VVIS_GL_SOURCES CONFIGURE_DEPENDS src/gl/*.cpp)
find_program(GLAD_EXECUTABLE glad)
find_package(OpenGL COMPONENTS EGL)
pkg_check_modules(GLFW3 IMPORTED_TARGET glfw3)
if(VVIS_GL_SOURCES AND VVIS_HAVE_CPU AND GLAD_EXECUTABLE AND TARGET OpenGL::EGL
   AND TARGET PkgConfig::GLFW3)
  set(VVIS_GLAD_DIR ${CMAKE_BINARY_DIR}/glad)
  add_custom_command(
    OUTPUT ${VVIS_GLAD_DIR}/src/gl.c ${VVIS_GLAD_DIR}/include/glad/gl.h
    COMMAND ${GLAD_EXECUTABLE} --quiet --reproducible --api gl:compatibility=3.3
            --out-path ${VVIS_GLAD_DIR} c
    COMMENT "Generating the GL loader with glad (gl:compatibility=3.3)")
  add_library(vvis_glad STATIC ${VVIS_GLAD_DIR}/src/gl.c)
  target_include_directories(vvis_glad PUBLIC ${VVIS_GLAD_DIR}/include)
  target_compile_options(vvis_glad PRIVATE -w)
  # Shaders are compiled into the binary: each shaders/NAME.frag becomes a string constant.
  file(GLOB VVIS_SHADER_FILES CONFIGURE_DEPENDS shaders/*.frag shaders/*.vert)
  set(VVIS_SHADER_HEADER ${CMAKE_BINARY_DIR}/generated/gl/shader_sources.h)
  add_custom_command(
    OUTPUT ${VVIS_SHADER_HEADER}
    COMMAND ${CMAKE_COMMAND} -DOUT=${VVIS_SHADER_HEADER} "-DFILES=${VVIS_SHADER_FILES}"
            -P ${CMAKE_SOURCE_DIR}/shaders/embed.cmake
    DEPENDS ${VVIS_SHADER_FILES} ${CMAKE_SOURCE_DIR}/shaders/embed.cmake
    COMMENT "Embedding shaders/")
  add_library(vvis_gl STATIC ${VVIS_GL_SOURCES} ${VVIS_SHADER_HEADER})
  target_include_directories(vvis_gl PRIVATE ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(vvis_gl PUBLIC vvis_cpu vvis_glad
                        PRIVATE OpenGL::EGL PkgConfig::GLFW3 ${CMAKE_DL_LIBS} TIFF::TIFF)
  set(VVIS_HAVE_GL ON)
else()
  message(STATUS "vvis_gl not built (needs glad, EGL and GLFW: scripts/install-deps)")
endif()

# ---- the vvis command line ----
file(GLOB VVIS_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cpp)
file(GLOB VVIS_VIEWER_SOURCES CONFIGURE_DEPENDS src/app/viewer*.cpp src/app/render_worker.cpp)
list(REMOVE_ITEM VVIS_APP_SOURCES ${VVIS_VIEWER_SOURCES})
add_executable(vvis ${VVIS_APP_SOURCES})
# `vvis bench --quick|--full` finds the bundled sample and ../shared/data beside the source
# (both can be given on the command line instead).
get_filename_component(VVIS_APP_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)
set_property(SOURCE src/app/bench_suite.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             VVIS_SOURCE_DIR="${CMAKE_SOURCE_DIR}" VVIS_SHARED_DATA="${VVIS_APP_SHARED_DATA}")
target_link_libraries(vvis PRIVATE vvis_core)
if(TARGET CLI11::CLI11)
  target_link_libraries(vvis PRIVATE CLI11::CLI11)
endif()
if(VVIS_HAVE_CLASSIFY)
  target_link_libraries(vvis PRIVATE vvis_classify)
endif()
if(VVIS_HAVE_CPU)
  target_link_libraries(vvis PRIVATE vvis_cpu)
endif()
if(VVIS_HAVE_GL)
  target_link_libraries(vvis PRIVATE vvis_gl)
  target_compile_definitions(vvis PRIVATE VVIS_HAVE_GL=1)
  # The viewer (src/app/viewer*.cpp): Dear ImGui from Debian's libimgui-dev, whose OpenGL2
  # back end calls libGL directly (fine in the GLFW window's GLX context).
  pkg_check_modules(IMGUI IMPORTED_TARGET imgui)
  find_package(OpenGL COMPONENTS OpenGL)
  if(TARGET PkgConfig::IMGUI AND TARGET OpenGL::GL)
    target_sources(vvis PRIVATE ${VVIS_VIEWER_SOURCES})
    target_link_libraries(vvis PRIVATE PkgConfig::IMGUI PkgConfig::GLFW3 OpenGL::GL)
    target_compile_definitions(vvis PRIVATE VVIS_HAVE_VIEWER=1)
  endif()
endif()

if(VVIS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB VVIS_TEST_SOURCES CONFIGURE_DEPENDS tests/*.cpp)
  add_executable(vvis_tests ${VVIS_TEST_SOURCES})
  # The preferences file (~/.vis.conf) depends on core only; the atomic-save test kills its
  # saves. The viewer's render worker is tested without a window. The bench suite's row logic (pure functions, no CLI) is tested on hand-made rows.
  target_sources(vvis_tests PRIVATE src/app/preferences.cpp src/app/bench_suite_rows.cpp)
  if(VVIS_HAVE_CPU)
    # the viewer's parts that need no GL: the render worker, the TF editor's curve editing
    target_sources(vvis_tests PRIVATE src/app/render_worker.cpp src/app/tf_edit.cpp)
  endif()
  target_link_libraries(vvis_tests PRIVATE vvis_core GTest::gtest GTest::gtest_main
                        ZLIB::ZLIB TIFF::TIFF)
  if(VVIS_HAVE_CLASSIFY)
    target_link_libraries(vvis_tests PRIVATE vvis_classify)
  endif()
  if(VVIS_HAVE_CPU)
    target_link_libraries(vvis_tests PRIVATE vvis_cpu)
  endif()
  get_filename_component(VVIS_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)
  # GL tests (tests/gl/*.cpp) run headless through EGL surfaceless and OSMesa on llvmpipe;
  # the GLFW tests need a display (scripts/test runs them under xvfb-run) and skip without.
  file(GLOB VVIS_GL_TEST_SOURCES CONFIGURE_DEPENDS tests/gl/*.cpp)
  if(VVIS_HAVE_GL AND VVIS_GL_TEST_SOURCES)
    add_executable(vvis_gl_tests ${VVIS_GL_TEST_SOURCES})
    target_include_directories(vvis_gl_tests PRIVATE tests)
    target_sources(vvis_gl_tests PRIVATE src/app/preferences.cpp)
    target_link_libraries(vvis_gl_tests PRIVATE vvis_gl GTest::gtest GTest::gtest_main)
    target_compile_definitions(vvis_gl_tests PRIVATE VVIS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                               VVIS_SHARED_DATA="${VVIS_SHARED_DATA}"
                               VVIS_BINARY="$<TARGET_FILE:vvis>")
    add_dependencies(vvis_gl_tests vvis)
    gtest_discover_tests(vvis_gl_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl)
  endif()
  target_compile_definitions(vvis_tests PRIVATE
    VVIS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    VVIS_SHARED_DATA="${VVIS_SHARED_DATA}"
    VVIS_BINARY="$<TARGET_FILE:vvis>")
  add_dependencies(vvis_tests vvis)
  gtest_discover_tests(vvis_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60)

  # The stability suite (ctest -L stress): seeded, bounded to a few minutes.
  file(GLOB VVIS_STRESS_SOURCES CONFIGURE_DEPENDS tests/stress/*.cpp)
  if(VVIS_STRESS_SOURCES AND VVIS_HAVE_CPU)
    add_executable(vvis_stress_tests ${VVIS_STRESS_SOURCES})
    target_include_directories(vvis_stress_tests PRIVATE tests)
    target_link_libraries(vvis_stress_tests PRIVATE vvis_cpu GTest::gtest GTest::gtest_main)
    gtest_discover_tests(vvis_stress_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS stress)
  endif()
endif()

if(VVIS_BUILD_BENCH)
  file(GLOB VVIS_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
  foreach(src ${VVIS_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE vvis_core)
    if(VVIS_HAVE_CLASSIFY)
      target_link_libraries(${name} PRIVATE vvis_classify)
    endif()
    if(VVIS_HAVE_CPU)
      target_link_libraries(${name} PRIVATE vvis_cpu)
    endif()
    target_compile_definitions(${name} PRIVATE VVIS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endforeach()
  # Optional peer of bench_shearwarp: VolPack, Lacroute's shear-warp library (Debian
  # libvolpack1-dev). Without it bench_shearwarp measures vvis alone and says so.
  find_path(VOLPACK_INCLUDE_DIR volpack.h)
  find_library(VOLPACK_LIBRARY volpack)
  if(TARGET bench_shearwarp AND VOLPACK_INCLUDE_DIR AND VOLPACK_LIBRARY)
    message(STATUS "VolPack found (${VOLPACK_LIBRARY}): bench_shearwarp compares against it")
    target_sources(bench_shearwarp PRIVATE bench/peers/volpack_peer.cpp)
    target_include_directories(bench_shearwarp PRIVATE bench)
    target_include_directories(bench_shearwarp SYSTEM PRIVATE ${VOLPACK_INCLUDE_DIR})
    target_link_libraries(bench_shearwarp PRIVATE ${VOLPACK_LIBRARY} m)
    target_compile_definitions(bench_shearwarp PRIVATE VVIS_HAVE_VOLPACK=1)
  elseif(TARGET bench_shearwarp)
    message(STATUS "VolPack not found: bench_shearwarp runs without its VolPack peer")
  endif()
endif()
