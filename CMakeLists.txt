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

option(VVIS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VVIS_BUILD_BENCH "Build the benchmarks in bench/" ON)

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

# ---- the vvis command line ----
file(GLOB VVIS_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cpp)
add_executable(vvis ${VVIS_APP_SOURCES})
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

if(VVIS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB VVIS_TEST_SOURCES CONFIGURE_DEPENDS tests/*.cpp)
  add_executable(vvis_tests ${VVIS_TEST_SOURCES})
  target_link_libraries(vvis_tests PRIVATE vvis_core GTest::gtest GTest::gtest_main
                        ZLIB::ZLIB TIFF::TIFF)
  if(VVIS_HAVE_CLASSIFY)
    target_link_libraries(vvis_tests PRIVATE vvis_classify)
  endif()
  if(VVIS_HAVE_CPU)
    target_link_libraries(vvis_tests PRIVATE vvis_cpu)
  endif()
  get_filename_component(VVIS_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)
  target_compile_definitions(vvis_tests PRIVATE
    VVIS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    VVIS_SHARED_DATA="${VVIS_SHARED_DATA}"
    VVIS_BINARY="$<TARGET_FILE:vvis>")
  add_dependencies(vvis_tests vvis)
  include(GoogleTest)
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
endif()
