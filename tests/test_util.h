// Helpers shared by the test files: a fresh temporary folder per test, file reading and
// writing, test volumes and their comparison, InputError checks, and running the vvis binary.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/volume.h"

namespace vvis::test {

// A temporary folder removed at the end of the test.
class TempDir {
  public:
    TempDir() {
        char tmpl[] = "/tmp/vvis-test-XXXXXX";
        const char* p = ::mkdtemp(tmpl);
        if (!p) throw std::runtime_error("mkdtemp failed");
        path_ = p;
    }
    ~TempDir() {
        const std::string cmd = "rm -rf '" + path_ + "'";
        if (std::system(cmd.c_str()) != 0)
            std::fprintf(stderr, "cannot remove %s\n", path_.c_str());
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::string& path() const { return path_; }
    std::string file(const std::string& name) const { return path_ + "/" + name; }

  private:
    std::string path_;
};

inline void write_text(const std::string& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary);
    f << text;
}

inline void write_binary(const std::string& path, const void* data, size_t size) {
    std::ofstream f(path, std::ios::binary);
    f.write(static_cast<const char*>(data), std::streamsize(size));
}

inline std::vector<uint8_t> read_binary(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), {});
}

// The file's bytes as a string ("" when it cannot be read).
inline std::string read_text(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

inline std::string shared_data(const std::string& name) {
    return std::string(VVIS_SHARED_DATA) + "/" + name;
}

inline std::string source_path(const std::string& name) {
    return std::string(VVIS_SOURCE_DIR) + "/" + name;
}

// Every voxel type, for tests that run once per type.
inline constexpr VoxelType kAllVoxelTypes[] = {VoxelType::UInt8, VoxelType::UInt16,
                                               VoxelType::Int16, VoxelType::Float32};

// A volume whose voxels differ from each other, with negative values for the signed types;
// the default spacing is anisotropic so that a writer mixing up the axes is caught.
inline Volume pattern_volume(VoxelType type, Dims dims = {5, 4, 3},
                             Spacing spacing = {0.5, 1.25, 3}) {
    Volume v(dims, type, spacing);
    const size_t n = size_t(v.voxel_count());
    visit_voxels(v, [n](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        for (size_t i = 0; i < n; ++i) {
            if constexpr (std::is_same_v<T, float>) {
                p[i] = (float(i) - float(n) / 2) * 0.173f;
            } else if constexpr (std::is_same_v<T, int16_t>) {
                p[i] = int16_t(int(i) * 547 - 17000);
            } else if constexpr (std::is_same_v<T, uint16_t>) {
                p[i] = uint16_t((i * 1237 + 5) % 65536);
            } else {
                p[i] = uint8_t((i * 37 + 11) % 256);
            }
        }
    });
    v.update_value_range();
    return v;
}

// pattern_volume with the values a byte-order or conversion bug breaks first in its first
// voxels (at least 5): the largest and lowest integer; for float NaN, -0, the smallest
// denormal, the largest value and -infinity.
inline Volume edge_value_volume(VoxelType type, Dims dims = {5, 4, 3},
                                Spacing spacing = {0.5, 1.25, 3}) {
    Volume v = pattern_volume(type, dims, spacing);
    visit_voxels(v, [](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, float>) {
            p[0] = std::numeric_limits<float>::quiet_NaN();
            p[1] = -0.0f;
            p[2] = std::numeric_limits<float>::denorm_min();
            p[3] = std::numeric_limits<float>::max();
            p[4] = -std::numeric_limits<float>::infinity();
        } else {
            p[0] = std::numeric_limits<T>::max();
            p[1] = std::numeric_limits<T>::lowest();
        }
    });
    v.update_value_range();
    return v;
}

// Two nested spheres in a 64^3 uint8 volume: background 0, outer shell 100 (radius 26
// voxels), core 200 (radius 13), edges smoothed by tanh over 1 voxel. Its material
// boundaries lie at the values 50 and 150.
inline Volume nested_spheres_volume() {
    Volume v({64, 64, 64}, VoxelType::UInt8);
    uint8_t* p = v.voxels<uint8_t>();
    for (int k = 0; k < 64; ++k)
        for (int j = 0; j < 64; ++j)
            for (int i = 0; i < 64; ++i) {
                const double r = std::sqrt((i - 31.5) * (i - 31.5) + (j - 31.5) * (j - 31.5) +
                                           (k - 31.5) * (k - 31.5));
                const double outer = 0.5 * (1 - std::tanh(r - 26));
                const double inner = 0.5 * (1 - std::tanh(r - 13));
                p[v.index(i, j, k)] = uint8_t(std::lround(100 * outer + 100 * inner));
            }
    v.update_value_range();
    return v;
}

// The same dimensions, type, voxel bytes and value range; spacing is not compared (for
// formats that do not store it exactly, or at all).
inline void expect_same_voxels(const Volume& a, const Volume& b) {
    EXPECT_EQ(a.dims(), b.dims());
    EXPECT_EQ(a.type(), b.type());
    ASSERT_EQ(a.byte_count(), b.byte_count());
    EXPECT_EQ(std::memcmp(a.bytes(), b.bytes(), a.byte_count()), 0);
    EXPECT_EQ(a.value_min(), b.value_min());
    EXPECT_EQ(a.value_max(), b.value_max());
}

// expect_same_voxels, and the same spacing bit for bit and the same significant bits.
inline void expect_same_volume(const Volume& a, const Volume& b) {
    expect_same_voxels(a, b);
    EXPECT_EQ(a.spacing().x, b.spacing().x);
    EXPECT_EQ(a.spacing().y, b.spacing().y);
    EXPECT_EQ(a.spacing().z, b.spacing().z);
    EXPECT_EQ(a.bits_stored(), b.bits_stored());
}

// Runs f, which must throw an InputError for `field` whose message names the file and the
// field (file may be a whole path or the part of it the message must contain).
template <class F>
void expect_input_error(F&& f, const std::string& file, const std::string& field) {
    try {
        f();
        FAIL() << "expected InputError naming " << file << " and " << field;
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(file), std::string::npos) << what;
        EXPECT_NE(what.find(field), std::string::npos) << what;
        EXPECT_EQ(e.field(), field) << what;
    }
}

struct RunResult {
    int status = -1;
    std::string output;  // stdout and stderr together
};

// Runs the vvis binary with the given argument string (already shell-quoted).
inline RunResult run_vvis(const std::string& args) {
    const std::string cmd = std::string("'") + VVIS_BINARY + "' " + args + " 2>&1";
    RunResult r;
    std::FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
    const int st = ::pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

}  // namespace vvis::test
