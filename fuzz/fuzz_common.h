// Shared by the fuzz targets: the readers take paths, so each input is written to files in
// a private folder (in /dev/shm where there is one: no disk traffic) and read back. An
// InputError is the expected answer to bad data; anything else that escapes a reader (an
// InternalError, std::bad_alloc, std::out_of_range ...) is a finding and aborts, as do the
// sanitizers' reports.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <typeinfo>
#include <utility>

#include "core/error.h"
#include "core/volume.h"

namespace vvis::fuzz {

// The folder for this process's files, made once and removed at exit.
inline const std::string& work_dir() {
    static const std::string dir = [] {
        std::string tmpl = (::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
        tmpl += "/vvis-fuzz-XXXXXX";
        if (!::mkdtemp(tmpl.data())) std::abort();
        static std::string removal;
        removal = "rm -rf '" + tmpl + "'";
        std::atexit([] { (void)!std::system(removal.c_str()); });
        return tmpl;
    }();
    return dir;
}

inline std::string path(const char* name) {
    return work_dir() + "/" + name;
}

inline void write_file(const std::string& file, const uint8_t* data, size_t size) {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (!f) std::abort();
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
}

// The input split at its first NUL byte: a text header (which cannot hold a NUL anyway)
// and the bytes of its detached data file.
struct Split {
    const uint8_t* header;
    size_t header_size;
    const uint8_t* data;
    size_t data_size;
};
inline Split split_at_nul(const uint8_t* data, size_t size) {
    const void* nul = std::memchr(data, 0, size);
    if (!nul) return {data, size, data + size, 0};
    const size_t n = size_t(static_cast<const uint8_t*>(nul) - data);
    return {data, n, data + n + 1, size - n - 1};
}

// Checks what every volume a reader returns must satisfy.
inline void check_volume(const Volume& v) {
    const Dims& d = v.dims();
    if (d.x <= 0 || d.y <= 0 || d.z <= 0) std::abort();
    if (v.byte_count() != size_t(d.count()) * voxel_bytes(v.type())) std::abort();
    const Spacing& s = v.spacing();
    for (double a : {s.x, s.y, s.z})
        if (!(a > 0) || !(a < 1e300)) std::abort();
}

// Runs a reader: InputError is fine, anything else aborts with its message.
template <class F>
void expect_only_input_errors(F&& read) {
    try {
        read();
    } catch (const InputError& e) {
        const std::string what = e.what();
        if (what.empty()) std::abort();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "finding: a reader threw %s: %s\n", typeid(e).name(), e.what());
        std::abort();
    } catch (...) {
        std::fprintf(stderr, "finding: a reader threw a non-std exception\n");
        std::abort();
    }
}

}  // namespace vvis::fuzz
