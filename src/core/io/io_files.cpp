// core/io/io_util.h, the files part: data files named by headers (patterns, a header naming
// itself, bytes beyond the voxels, an existing data file a writer must not replace) and
// atomic writes (temporary file + rename, write-protected outputs, symbolic links), file
// identity and the overwrite checks. The text, number and byte-order helpers are in
// io_util.cpp.
#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <random>

#include "core/error.h"
#include "core/io/io_util.h"

namespace vvis::io {

void note_trailing_bytes(std::vector<VolumeNote>* notes, const std::string& data_path,
                         uint64_t data_size, uint64_t voxels_end) {
    if (data_size <= voxels_end) return;
    notes->push_back({"data size",
                      "'" + basename(data_path) + "' has " + std::to_string(data_size) +
                          " bytes; the voxels end at byte " + std::to_string(voxels_end) +
                          ", the last " + std::to_string(data_size - voxels_end) +
                          " are not read (check the header's dimensions and type)",
                      true});
}

bool is_file_pattern(const std::vector<std::string>& tokens) {
    if (tokens.size() < 4 || tokens.size() > 5 || tokens[0].find('%') == std::string::npos)
        return false;
    for (size_t i = 1; i < tokens.size(); ++i) {
        int64_t n = 0;
        if (!parse_int64(tokens[i], &n)) return false;
    }
    return true;
}

std::string resolve_data_file(const std::string& header_path, const std::string& name,
                              const std::string& field) {
    const std::string data_path = join_path(dirname(header_path), name);
    try {
        (void)file_size(data_path);
    } catch (const InputError& e) {
        throw InputError(header_path, field,
                         "cannot read data file '" + data_path + "' (" + e.what() + ")");
    }
    // A header naming itself would read its own text as voxels.
    if (file_key(data_path) == file_key(header_path))
        throw InputError(header_path, field,
                         "names the header itself ('" + name + "') as its data file");
    return data_path;
}

namespace {
// Whether the existing file at header_path has a line "KEY SEP VALUE" (KEY one of keys,
// case-insensitive; SEP ':', '=' or ":=") whose VALUE names data_path (relative to the
// header's folder). Only the first 1 MiB is read; a header that cannot be read names nothing.
bool header_names_data_file(const std::string& header_path, const std::string& data_path,
                            const std::vector<std::string>& keys) {
    const FileKey data = file_key(data_path);
    bool names = false;
    try {
        scan_header_lines(
            header_path, uint64_t(1) << 20, [&] { names = false; },
            [&](const std::string& line, uint64_t) {
                const std::string low = to_lower(trim(line));
                for (const std::string& key : keys) {
                    if (low.compare(0, key.size(), key) != 0) continue;
                    size_t at = low.find_first_not_of(" \t", key.size());
                    if (at == std::string::npos || (low[at] != ':' && low[at] != '=')) continue;
                    at = low.find_first_not_of(":=", at);
                    const std::string value = trim(trim(line).substr(std::min(at, low.size())));
                    names =
                        !value.empty() && file_key(join_path(dirname(header_path), value)) == data;
                    return true;  // the data-file field ends the search either way
                }
                return false;
            });
    } catch (const InputError&) {
        return false;
    }
    return names;
}
}  // namespace

void check_data_file_free(const std::string& header_path, const std::string& data_path,
                          const std::string& field, const std::vector<std::string>& keys) {
    if (!file_key(data_path).exists) return;
    if (file_key(header_path).exists && header_names_data_file(header_path, data_path, keys))
        return;  // replacing an earlier output of the same name, header and data together
    throw InputError(data_path, field,
                     "already exists and is not the data file of '" + basename(header_path) +
                         "': writing " + basename(header_path) +
                         " would replace it; remove it or choose another output name");
}

void write_bytes(std::FILE* f, const void* data, size_t size, const std::string& path) {
    if (size && std::fwrite(data, 1, size, f) != size)
        throw InputError(path, "write", std::string("cannot write: ") + std::strerror(errno));
}

// Removes the temporaries "NAME.tmp-PID-N" of earlier saves of path whose process no longer
// exists (killed mid-save: SIGKILL, power loss, OOM killer). A live process's temporary,
// including another save of the same file running now, is left alone.
static void remove_stale_temporaries(const std::string& path) {
    const std::string dir = dirname(path);
    const std::string prefix = basename(path) + ".tmp-";
    DIR* d = ::opendir(dir.empty() ? "." : dir.c_str());
    if (!d) return;
    while (const dirent* e = ::readdir(d)) {
        const std::string name = e->d_name;
        if (name.compare(0, prefix.size(), prefix) != 0) continue;
        const size_t dash = name.find('-', prefix.size());
        int64_t pid = 0;
        if (dash == std::string::npos ||
            !parse_int64(name.substr(prefix.size(), dash - prefix.size()), &pid) || pid <= 0 ||
            pid > INT32_MAX)
            continue;
        if (::kill(pid_t(pid), 0) != 0 && errno == ESRCH) ::unlink((dir + name).c_str());
    }
    ::closedir(d);
}

namespace {
std::string temporary_name(const std::string& path) {
    std::random_device rd;
    return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(rd() & 0xffffff);
}

// Writes tmp through `write`, then flushes and syncs it; on any failure removes it.
void write_temporary(const std::string& path, const std::string& tmp,
                     const std::function<void(std::FILE*)>& write) {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(path, "output", std::string("cannot create: ") + std::strerror(errno));
    try {
        write(f);
        if (std::fflush(f) != 0 || ::fsync(::fileno(f)) != 0)
            throw InputError(path, "output", std::string("cannot write: ") + std::strerror(errno));
    } catch (...) {
        std::fclose(f);
        std::remove(tmp.c_str());
        throw;
    }
    if (std::fclose(f) != 0) {
        std::remove(tmp.c_str());
        throw InputError(path, "output", std::string("cannot write: ") + std::strerror(errno));
    }
}
}  // namespace

namespace {
// The file a save of path writes: path itself, or where its chain of symbolic links ends
// (a linked ~/.vis.conf or TF is updated where it lives, not replaced by a plain file).
std::string link_target(const std::string& path) {
    namespace fs = std::filesystem;
    std::string p = path;
    for (int hops = 0; hops < 40; ++hops) {
        std::error_code ec;
        if (!fs::is_symlink(fs::symlink_status(p, ec)) || ec) return p;
        const fs::path target = fs::read_symlink(p, ec);
        if (ec) return p;
        p = target.is_absolute() ? target.string() : join_path(dirname(p), target.string());
    }
    throw InputError(path, "output", "too many levels of symbolic links");
}
}  // namespace

void write_files_atomic(const std::vector<AtomicFile>& given) {
    std::vector<AtomicFile> files = given;
    for (AtomicFile& file : files) file.path = link_target(file.path);
    // A write-protected file is one its owner keeps (as cp and a shell's > refuse it); the
    // rename below would otherwise replace it regardless of its mode.
    for (const AtomicFile& file : files)
        if (::access(file.path.c_str(), F_OK) == 0 && ::access(file.path.c_str(), W_OK) != 0)
            throw InputError(file.path, "output",
                             "exists and is write-protected; make it writable or choose "
                             "another name");
    std::vector<std::string> tmps;
    try {
        for (const AtomicFile& file : files) {
            tmps.push_back(temporary_name(file.path));
            write_temporary(file.path, tmps.back(), file.write);
        }
    } catch (...) {
        for (const std::string& t : tmps) std::remove(t.c_str());
        throw;
    }
    for (size_t i = 0; i < files.size(); ++i) {
        if (std::rename(tmps[i].c_str(), files[i].path.c_str()) != 0) {
            const int err = errno;
            for (size_t k = i; k < tmps.size(); ++k) std::remove(tmps[k].c_str());
            throw InputError(files[i].path, "output",
                             std::string("cannot rename into place: ") + std::strerror(err));
        }
    }
    for (const AtomicFile& file : files) remove_stale_temporaries(file.path);
}

void write_file_atomic(const std::string& path, const std::function<void(std::FILE*)>& write) {
    write_files_atomic({AtomicFile{path, write}});
}

FileKey file_key(const std::string& path) {
    FileKey k;
    struct stat st;
    if (::stat(path.c_str(), &st) == 0) {
        k.exists = true;
        k.device = uint64_t(st.st_dev);
        k.inode = uint64_t(st.st_ino);
        return k;
    }
    // Absolute first: weakly_canonical keeps a relative path relative where no part of it
    // exists yet ("out.png" and "./out.png" would differ).
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path absolute = fs::absolute(path, ec);
    const fs::path canonical = ec ? fs::path(path) : fs::weakly_canonical(absolute, ec);
    k.path = (ec ? absolute : canonical).lexically_normal().string();
    return k;
}

InputError overwrite_error(const std::string& output, const std::string& field,
                           const std::string& input) {
    return InputError(output, field,
                      "is also an input (" + input + "); choose another name so the input stays");
}

void check_not_an_input(const std::string& output, const std::string& field,
                        const std::vector<std::string>& inputs) {
    const FileKey k = file_key(output);
    for (const std::string& in : inputs)
        if (in == output || file_key(in) == k) throw overwrite_error(output, field, in);
}

}  // namespace vvis::io
