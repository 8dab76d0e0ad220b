#include "core/io/io_util.h"

#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "core/error.h"

namespace vvis::io {

Endian host_endian() {
    const uint16_t probe = 1;
    uint8_t first;
    std::memcpy(&first, &probe, 1);
    return first ? Endian::Little : Endian::Big;
}

bool parse_endian(const std::string& lower, Endian* out) {
    if (lower == "little") {
        *out = Endian::Little;
    } else if (lower == "big") {
        *out = Endian::Big;
    } else {
        return false;
    }
    return true;
}

void check_memory(uint64_t bytes, const std::string& file, const std::string& field) {
    const uint64_t available = available_memory_bytes();
    if (bytes > available)
        throw InputError(file, field,
                         "needs " + std::to_string(bytes >> 20) + " MiB of memory, only " +
                             std::to_string(available >> 20) + " MiB are available");
}

uint64_t file_size(const std::string& path) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0)
        throw InputError(path, "path", std::string("cannot open: ") + std::strerror(errno));
    if (S_ISDIR(st.st_mode)) throw InputError(path, "path", "is a directory, expected a file");
    if (!S_ISREG(st.st_mode)) throw InputError(path, "path", "is not a regular file");
    return uint64_t(st.st_size);
}

namespace {
struct FileCloser {
    void operator()(std::FILE* f) const {
        if (f) std::fclose(f);
    }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

FilePtr open_for_reading(const std::string& path) {
    FilePtr f(std::fopen(path.c_str(), "rb"));
    if (!f) throw InputError(path, "path", std::string("cannot open: ") + std::strerror(errno));
    return f;
}
}  // namespace

std::vector<uint8_t> read_file_prefix(const std::string& path, uint64_t max_bytes) {
    const uint64_t size = std::min(file_size(path), max_bytes);
    FilePtr f = open_for_reading(path);
    std::vector<uint8_t> data(size);
    if (size && std::fread(data.data(), 1, size, f.get()) != size)
        throw InputError(path, "path", "read error");
    return data;
}

std::vector<uint8_t> read_file(const std::string& path, uint64_t max_bytes) {
    const uint64_t size = file_size(path);
    if (size > max_bytes)
        throw InputError(path, "size",
                         "the file has " + std::to_string(size) + " bytes, more than the " +
                             std::to_string(max_bytes) + " this kind of file may have");
    return read_file_prefix(path, size);
}

void swap_bytes(uint8_t* data, size_t count, size_t width) {
    if (width == 2) {
        for (size_t i = 0; i < count; ++i) std::swap(data[2 * i], data[2 * i + 1]);
    } else if (width == 4) {
        for (size_t i = 0; i < count; ++i) {
            std::swap(data[4 * i], data[4 * i + 3]);
            std::swap(data[4 * i + 1], data[4 * i + 2]);
        }
    } else if (width == 8) {
        for (size_t i = 0; i < count; ++i) std::reverse(data + 8 * i, data + 8 * i + 8);
    }
}

const uint8_t* little_endian_voxels(const Volume& vol, std::vector<uint8_t>& scratch) {
    if (host_endian() == Endian::Little || voxel_bytes(vol.type()) == 1) return vol.bytes();
    scratch.assign(vol.bytes(), vol.bytes() + vol.byte_count());
    swap_bytes(scratch.data(), size_t(vol.voxel_count()), voxel_bytes(vol.type()));
    return scratch.data();
}

std::string dims_text(const Dims& d, VoxelType type) {
    return std::to_string(d.x) + " x " + std::to_string(d.y) + " x " + std::to_string(d.z) + " " +
           voxel_type_name(type);
}

static void to_host_order(Endian endian, Volume& vol) {
    const size_t width = voxel_bytes(vol.type());
    if (width > 1 && endian != host_endian())
        swap_bytes(vol.bytes(), size_t(vol.voxel_count()), width);
}

void read_voxels(const std::string& path, uint64_t offset, Endian endian, Volume& vol,
                 const std::string& field) {
    const uint64_t size = file_size(path);
    const uint64_t need = vol.byte_count();
    if (offset > size || size - offset < need)
        throw InputError(path, field,
                         "needs " + std::to_string(need) + " bytes of voxels after offset " +
                             std::to_string(offset) + ", but the file has " + std::to_string(size) +
                             " bytes");
    FilePtr f = open_for_reading(path);
    if (std::fseek(f.get(), long(offset), SEEK_SET) != 0 ||
        std::fread(vol.bytes(), 1, need, f.get()) != need)
        throw InputError(path, field, "read error");
    to_host_order(endian, vol);
}

void fill_voxels(const uint8_t* data, size_t size, Endian endian, Volume& vol,
                 const std::string& file, const std::string& field) {
    if (size != vol.byte_count())
        throw InputError(file, field,
                         "expected " + std::to_string(vol.byte_count()) + " bytes of voxels, got " +
                             std::to_string(size));
    std::memcpy(vol.bytes(), data, size);
    to_host_order(endian, vol);
}

bool is_gzip(const uint8_t* data, size_t size) {
    return size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
}

static std::vector<uint8_t> inflate_stream(const uint8_t* data, size_t size, size_t limit,
                                           bool exact, const std::string& file,
                                           const std::string& field) {
    z_stream zs{};
    // 15 + 32: accept gzip and zlib headers automatically.
    if (inflateInit2(&zs, 15 + 32) != Z_OK) throw InternalError("inflateInit2 failed");
    // The buffer grows with what the stream actually yields (doubling, up to limit), also
    // when the header promises an exact size: a small file that lies about its size then
    // allocates in proportion to its real content, not to the promise.
    std::vector<uint8_t> out;
    out.resize(std::min<size_t>(limit, std::max<size_t>(size * 4, 1 << 16)));
    zs.next_in = const_cast<Bytef*>(data);
    size_t consumed_total = 0;
    size_t produced = 0;
    int ret = Z_OK;
    uint8_t overflow_probe[1];
    while (true) {
        const size_t in_chunk = std::min<size_t>(size - consumed_total, 1u << 30);
        zs.avail_in = uInt(in_chunk);
        const bool have_room = produced < out.size();
        uint8_t* dst = have_room ? out.data() + produced : overflow_probe;
        const size_t room = have_room ? std::min<size_t>(out.size() - produced, 1u << 30) : 1;
        zs.next_out = dst;
        zs.avail_out = uInt(room);
        ret = inflate(&zs, Z_NO_FLUSH);
        const size_t made = room - zs.avail_out;
        consumed_total += in_chunk - zs.avail_in;
        if (!have_room && made > 0) {
            inflateEnd(&zs);
            throw InputError(file, field,
                             "gzip data decompresses to more than the " + std::to_string(limit) +
                                 " bytes expected");
        }
        produced += made;
        if (ret == Z_STREAM_END) {
            // Concatenated gzip members are legal; continue if input remains.
            if (consumed_total < size && is_gzip(data + consumed_total, size - consumed_total)) {
                inflateReset(&zs);
                continue;
            }
            break;
        }
        if (ret != Z_OK && ret != Z_BUF_ERROR) {
            const std::string msg = zs.msg ? zs.msg : "error " + std::to_string(ret);
            inflateEnd(&zs);
            throw InputError(file, field, "corrupt gzip data (" + msg + ")");
        }
        if (ret == Z_BUF_ERROR && zs.avail_in == 0 && consumed_total >= size) {
            inflateEnd(&zs);
            throw InputError(file, field,
                             "gzip data ends early after " + std::to_string(produced) + " bytes" +
                                 (exact ? " of " + std::to_string(limit) : ""));
        }
        if (have_room && produced == out.size() && out.size() < limit)
            out.resize(std::min<size_t>(limit, out.size() * 2));
    }
    inflateEnd(&zs);
    if (exact && produced != limit)
        throw InputError(file, field,
                         "gzip data holds " + std::to_string(produced) + " bytes, expected " +
                             std::to_string(limit));
    out.resize(produced);
    return out;
}

std::vector<uint8_t> gunzip(const uint8_t* data, size_t size, size_t expected,
                            const std::string& file, const std::string& field) {
    return inflate_stream(data, size, expected, true, file, field);
}

std::vector<uint8_t> gunzip_unbounded(const uint8_t* data, size_t size, size_t max_bytes,
                                      const std::string& file) {
    return inflate_stream(data, size, max_bytes, false, file, "gzip");
}

std::vector<uint8_t> gzip(const uint8_t* data, size_t size, int level) {
    z_stream zs{};
    // 15 + 16: write a gzip header.
    if (deflateInit2(&zs, level, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
        throw InternalError("deflateInit2 failed");
    std::vector<uint8_t> out(deflateBound(&zs, uLong(size)) + 64);
    zs.next_in = const_cast<Bytef*>(data);
    zs.next_out = out.data();
    size_t remaining = size;
    int ret;
    do {
        const size_t chunk = std::min<size_t>(remaining, 1u << 30);
        zs.avail_in = uInt(chunk);
        remaining -= chunk;
        zs.avail_out = uInt(std::min<size_t>(out.size() - zs.total_out, 1u << 30));
        ret = deflate(&zs, remaining ? Z_NO_FLUSH : Z_FINISH);
    } while (ret == Z_OK || (ret == Z_BUF_ERROR && remaining));
    deflateEnd(&zs);
    if (ret != Z_STREAM_END) throw InternalError("gzip compression failed");
    out.resize(zs.total_out);
    return out;
}

std::string trim(const std::string& s) {
    size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
    return s.substr(b, e - b);
}

std::string to_lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::vector<std::string> split_ws(const std::string& s) {
    std::vector<std::string> out;
    size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
        size_t j = i;
        while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
        if (j > i) out.push_back(s.substr(i, j - i));
        i = j;
    }
    return out;
}

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool iends_with(const std::string& s, const std::string& suffix) {
    return ends_with(to_lower(s), to_lower(suffix));
}

bool iequals(const std::string& a, const std::string& b) {
    return to_lower(a) == to_lower(b);
}

std::string dirname(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

std::string basename(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string join_path(const std::string& dir, const std::string& file) {
    if (file.empty() || file[0] == '/' || dir.empty()) return file;
    return dir.back() == '/' ? dir + file : dir + "/" + file;
}

bool parse_int64(const std::string& s, int64_t* out) {
    if (s.empty()) return false;
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (errno == ERANGE || end == s.c_str() || *end != '\0') return false;
    *out = v;
    return true;
}

bool parse_double(const std::string& s, double* out) {
    if (s.empty()) return false;
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (errno == ERANGE || end == s.c_str() || *end != '\0' || !std::isfinite(v)) return false;
    *out = v;
    return true;
}

std::string format_exact(double v) {
    char buf[40];
    for (int precision = 6; precision <= 17; ++precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

std::string format_exact(float v) {
    char buf[40];
    for (int precision = 6; precision <= 9; ++precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, double(v));
        if (std::strtof(buf, nullptr) == v) break;
    }
    return buf;
}

std::vector<int64_t> parse_ints(const std::string& text, size_t n, const std::string& file,
                                const std::string& field) {
    const std::vector<std::string> tokens = split_ws(text);
    std::vector<int64_t> out(tokens.size());
    bool ok = tokens.size() == n;
    for (size_t i = 0; ok && i < tokens.size(); ++i) ok = parse_int64(tokens[i], &out[i]);
    if (!ok)
        throw InputError(file, field,
                         "needs " + std::to_string(n) + " integers, got '" + trim(text) + "'");
    return out;
}

std::vector<double> parse_doubles(const std::string& text, size_t n, const std::string& file,
                                  const std::string& field) {
    const std::vector<std::string> tokens = split_ws(text);
    std::vector<double> out(tokens.size());
    bool ok = tokens.size() == n;
    for (size_t i = 0; ok && i < tokens.size(); ++i) ok = parse_double(tokens[i], &out[i]);
    if (!ok)
        throw InputError(
            file, field,
            "needs " + std::to_string(n) + " finite numbers, got '" + trim(text) + "'");
    return out;
}

HeaderScan scan_header_lines(const std::string& path, uint64_t max_bytes,
                             const std::function<void()>& restart,
                             const std::function<bool(const std::string&, uint64_t)>& on_line) {
    const uint64_t size = file_size(path);
    uint64_t want = 1 << 16;
    while (true) {
        const std::vector<uint8_t> buf = read_file_prefix(path, std::min(want, size));
        const bool at_eof = buf.size() == size;
        const std::string text(buf.begin(), buf.end());
        restart();
        size_t pos = 0;
        while (pos < text.size()) {
            size_t end = text.find('\n', pos);
            if (end == std::string::npos) {
                if (!at_eof) break;  // partial line: read more
                end = text.size();
            }
            const std::string line = text.substr(pos, end - pos);
            pos = end + 1;
            if (on_line(line, std::min<uint64_t>(pos, size))) return HeaderScan::Ended;
        }
        if (at_eof) return HeaderScan::EndOfFile;
        if (want >= max_bytes) return HeaderScan::TooLong;
        want *= 4;
    }
}

}  // namespace vvis::io
