# libFuzzer targets for every reader, the transfer-function XML and the preferences file:
# a project of its own, built with clang into its own folder (the main build never sees
# fuzz/):
#
#   cmake -S fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang
#   cmake --build build-fuzz
#
# It compiles the reader sources (src/core/io, src/core/volume.cpp, memory.cpp,
# progress.cpp), the TF XML (src/classify/tf_xml.cpp, transfer_function.cpp) and the
# preferences (src/app/preferences.cpp) with -fsanitize=fuzzer-no-link, address and
# undefined; each fuzz_<name> links them with libFuzzer. make_seeds writes the seed corpora
# (fuzz/run-smoke.sh, fuzz/README.md).
cmake_minimum_required(VERSION 3.18)
project(vvis_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: -DCMAKE_CXX_COMPILER=clang++")
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

get_filename_component(VVIS_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
set(VVIS_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer)
add_compile_options(-Wall -Wextra -Werror ${VVIS_SANITIZERS})
add_link_options(${VVIS_SANITIZERS})

find_package(ZLIB REQUIRED)
find_package(TIFF REQUIRED)
find_package(pugixml REQUIRED)

# The readers as they are in src/core/io, whatever formats that folder holds now.
file(GLOB VVIS_IO_SOURCES CONFIGURE_DEPENDS ${VVIS_ROOT}/src/core/io/*.cpp)
add_library(vvis_fuzz_io STATIC
  ${VVIS_IO_SOURCES}
  ${VVIS_ROOT}/src/core/volume.cpp
  ${VVIS_ROOT}/src/core/memory.cpp
  ${VVIS_ROOT}/src/core/progress.cpp
  ${VVIS_ROOT}/src/classify/tf_xml.cpp
  ${VVIS_ROOT}/src/classify/transfer_function.cpp
  ${VVIS_ROOT}/src/app/preferences.cpp)
target_include_directories(vvis_fuzz_io PUBLIC ${VVIS_ROOT}/src)
target_compile_options(vvis_fuzz_io PRIVATE -fsanitize=fuzzer-no-link)
target_link_libraries(vvis_fuzz_io PUBLIC ZLIB::ZLIB TIFF::TIFF pugixml::pugixml)

set(VVIS_FUZZ_TARGETS dat fld nrrd nifti metaimage den raw tiff tf_xml preferences)
if(EXISTS ${VVIS_ROOT}/src/core/io/dicom.cpp)
  find_package(GDCM REQUIRED)
  target_link_libraries(vvis_fuzz_io PUBLIC gdcmMSFF gdcmDSED gdcmDICT gdcmCommon)
  list(APPEND VVIS_FUZZ_TARGETS dicom)
endif()
if(EXISTS ${VVIS_ROOT}/src/core/io/pvm.cpp)
  list(APPEND VVIS_FUZZ_TARGETS pvm)
endif()

foreach(name ${VVIS_FUZZ_TARGETS})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE vvis_fuzz_io)
endforeach()

add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE vvis_fuzz_io)
if(EXISTS ${VVIS_ROOT}/src/core/io/pvm.cpp)
  target_compile_definitions(make_seeds PRIVATE VVIS_FUZZ_HAVE_PVM=1)
endif()

# The list run-smoke.sh fuzzes.
file(WRITE ${CMAKE_BINARY_DIR}/targets.txt "${VVIS_FUZZ_TARGETS}")
