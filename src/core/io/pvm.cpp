// PVM volumes, Stefan Roettger's format (the V^3 "vvv" volume viewer and his collection of
// classic volume datasets), raw or compressed with his DDS codec.
//
// Format facts from Roettger's published description: the V^3 readme, appendix "PVM volume
// format", and ddsbase.cpp of V^3 (readPVMvolume / writePVMvolume, readDDSfile /
// writeDDSfile), LGPL/GPL, https://sourceforge.net/projects/volren/. The code below is our
// own.
//
// PVM: text header lines, then the voxels (x fastest, then y, then z):
//   "PVM\n"  "W H D\n" "C\n"                     spacing 1 1 1
//   "PVM2\n" "W H D\n" "SX SY SZ\n" "C\n"        SX SY SZ: the voxel scale (spacing)
//   "PVM3\n" as PVM2, and after the voxels four NUL-terminated strings: description,
//            courtesy, parameter, comment (an absent one is a lone NUL).
//   C, "components", is the number of bytes per voxel: 1 for 8-bit, 2 for 16-bit data stored
//   most significant byte first (3 and 4 are RGB and RGBA; vvis reads scalar volumes only).
// A PVM file is stored as is, or as a DDS stream of exactly those bytes.
//
// DDS ("differential data stream"): the magic "DDS v3d\n" (version 1) or "DDS v3e\n"
// (version 2), then a bit stream, most significant bit first (Roettger writes 32-bit
// big-endian words, the last one cut to the bytes it uses; bits past the end read as 0):
//   2 bits skip-1, 16 bits strip-1;
//   runs: 7 bits count (0 ends the stream), 3 bits code (width w = code+1 for code >= 1,
//   w = 0 for code 0), then count values v of w bits each. v - 2^(w-1) (0 when w = 0) is the
//   residual r of the byte prediction, modulo 256:
//     x[i] = x[i-1] + r                                 for i <= strip (x[-1] = 0)
//     x[i] = x[i-1] + x[i-strip] - x[i-strip-1] + r     for i > strip
//   The decoded bytes are then interleaved: the encoder had split them into skip byte
//   planes (all first bytes of each skip-byte voxel, then all second bytes, ...), over the
//   whole stream (v3d) or in chunks of skip * 2^24 bytes (v3e, used above 2^24 bytes).
//   Writers use skip = bytes per voxel and strip = the volume's width (one row back).
#include "core/io/pvm.h"

#include <algorithm>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis::io {

namespace {

const char kDdsMagic1[] = "DDS v3d\n";
const char kDdsMagic2[] = "DDS v3e\n";
constexpr size_t kDdsMagicSize = 8;
constexpr uint64_t kDdsBlock = uint64_t(1) << 24;  // v3e interleave block
constexpr int kRunBits = 7;                        // bits of a run's count
constexpr unsigned kMaxRun = (1u << kRunBits) - 1;
constexpr int kRunHeaderBits = kRunBits + 3;

const char* const kStringNames[4] = {"description", "courtesy", "parameter", "comment"};
constexpr size_t kMaxHeaderLine = 256;
constexpr uint64_t kMaxTrailer = uint64_t(64) << 20;  // the four PVM3 strings

// MSB-first bit reader; bits past the end read as 0 and are counted, so the caller can tell
// a stream that ends inside a run from the zero padding of its last word.
class BitReader {
  public:
    BitReader(const uint8_t* data, size_t size) : data_(data), bits_(uint64_t(size) * 8) {}
    uint32_t read(int count) {
        uint32_t v = 0;
        while (count > 0) {
            const uint64_t byte_index = pos_ >> 3;
            const unsigned byte = pos_ < bits_ ? data_[byte_index] : 0;
            const int avail = 8 - int(pos_ & 7);
            const int take = std::min(avail, count);
            v = (v << take) | ((byte >> (avail - take)) & ((1u << take) - 1));
            pos_ += uint64_t(take);
            count -= take;
        }
        return v;
    }
    bool past_end() const { return pos_ > bits_; }

  private:
    const uint8_t* data_;
    uint64_t bits_;
    uint64_t pos_ = 0;
};

class BitWriter {
  public:
    void write(uint32_t value, int count) {
        for (int b = count - 1; b >= 0; --b) {
            acc_ = uint8_t((acc_ << 1) | ((value >> b) & 1));
            if (++filled_ == 8) {
                out_.push_back(acc_);
                acc_ = 0;
                filled_ = 0;
            }
        }
    }
    std::vector<uint8_t>& finish() {
        if (filled_ > 0) out_.push_back(uint8_t(acc_ << (8 - filled_)));
        filled_ = 0;
        return out_;
    }
    std::vector<uint8_t>& bytes() { return out_; }

  private:
    std::vector<uint8_t> out_;
    uint8_t acc_ = 0;
    int filled_ = 0;
};

void interleave_impl(uint8_t* data, size_t size, unsigned skip, uint64_t block, bool restore) {
    if (skip <= 1 || size == 0) return;
    const size_t chunk =
        block == 0 ? size : size_t(std::min<uint64_t>(uint64_t(skip) * block, size));
    std::vector<uint8_t> tmp(chunk);
    for (size_t start = 0; start < size; start += chunk) {
        const size_t n = std::min(chunk, size - start);
        uint8_t* d = data + start;
        size_t o = 0;
        for (unsigned s = 0; s < skip; ++s) {
            for (size_t j = s; j < n; j += skip) {
                if (restore)
                    tmp[j] = d[o++];
                else
                    tmp[o++] = d[j];
            }
        }
        std::memcpy(d, tmp.data(), n);
    }
}

// The prediction of byte i from the bytes before it (see the top of the file).
inline int predict(const uint8_t* x, size_t i, size_t strip) {
    if (i == 0) return 0;
    if (i <= strip) return x[i - 1];
    return int(x[i - 1]) + int(x[i - strip]) - int(x[i - strip - 1]);
}

// Residual width: 0 for 0, else the smallest w in 2..8 with -2^(w-1) <= r < 2^(w-1).
inline int residual_width(int r) {
    if (r == 0) return 0;
    int w = 2;
    while (r < -(1 << (w - 1)) || r >= (1 << (w - 1))) ++w;
    return w;
}

struct PvmHeader {
    int version = 1;
    Dims dims;
    Spacing spacing;
    int components = 1;
    size_t data_offset = 0;
};

// Parses the header lines at the start of p[0..n).
PvmHeader parse_header(const uint8_t* p, size_t n, const std::string& path) {
    PvmHeader h;
    size_t pos = 0;
    const auto next_line = [&](const char* field) {
        size_t end = pos;
        while (end < n && p[end] != '\n' && end - pos < kMaxHeaderLine) ++end;
        if (end >= n || p[end] != '\n')
            throw InputError(path, field,
                             "header line missing (the file ends, or the line is longer than " +
                                 std::to_string(kMaxHeaderLine) + " bytes)");
        std::string line(reinterpret_cast<const char*>(p) + pos, end - pos);
        pos = end + 1;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        return trim(line);
    };
    if (n < 4 || std::memcmp(p, "PVM", 3) != 0)
        throw InputError(path, "magic",
                         "expected a file starting with PVM, PVM2 or PVM3 (raw) or 'DDS v3d' / "
                         "'DDS v3e' (compressed)");
    const std::string magic = next_line("magic");
    if (magic == "PVM")
        h.version = 1;
    else if (magic == "PVM2")
        h.version = 2;
    else if (magic == "PVM3")
        h.version = 3;
    else
        throw InputError(path, "magic", "expected PVM, PVM2 or PVM3, got '" + magic + "'");
    const std::vector<int64_t> d = parse_ints(next_line("dimensions"), 3, path, "dimensions");
    h.dims = Dims{d[0], d[1], d[2]};
    if (h.version >= 2) {
        const std::vector<double> s = parse_doubles(next_line("scale"), 3, path, "scale");
        h.spacing = Spacing{s[0], s[1], s[2]};
        check_spacing(h.spacing, path, "scale");
    }
    const int64_t c = parse_ints(next_line("components"), 1, path, "components")[0];
    if (c == 3 || c == 4)
        throw InputError(path, "components",
                         std::to_string(c) +
                             " components are RGB(A) voxels; vvis reads scalar volumes of 1 "
                             "(8-bit) or 2 (16-bit) bytes per voxel");
    if (c != 1 && c != 2)
        throw InputError(path, "components",
                         "needs 1 (8-bit) or 2 (16-bit) bytes per voxel, got " + std::to_string(c));
    h.components = int(c);
    h.data_offset = pos;
    checked_voxel_count(h.dims, c == 1 ? VoxelType::UInt8 : VoxelType::UInt16, path, "dimensions");
    return h;
}

// The PVM3 strings after the voxels (or nothing, for PVM and PVM2) into vol.notes.
void parse_trailer(const uint8_t* t, size_t n, int version, const std::string& path, Volume& vol) {
    if (version < 3) {
        if (n != 0)
            throw InputError(
                path, "data",
                std::to_string(n) + " bytes follow the voxels; a PVM or PVM2 file ends with them");
        return;
    }
    size_t pos = 0;
    for (const char* name : kStringNames) {
        const void* nul = pos < n ? std::memchr(t + pos, 0, n - pos) : nullptr;
        if (!nul)
            throw InputError(path, name,
                             "missing: a PVM3 file ends with four NUL-terminated strings after "
                             "the voxels (description, courtesy, parameter, comment)");
        const size_t end = size_t(static_cast<const uint8_t*>(nul) - t);
        const std::string s(reinterpret_cast<const char*>(t) + pos, end - pos);
        if (!s.empty()) vol.notes.push_back({name, s, false});
        pos = end + 1;
    }
    if (pos != n)
        throw InputError(path, "comment",
                         std::to_string(n - pos) + " bytes follow the last string (comment)");
}

std::vector<uint8_t> read_range(const std::string& path, uint64_t offset, uint64_t size) {
    std::ifstream in(path, std::ios::binary);
    std::vector<uint8_t> out(size);
    in.seekg(std::streamoff(offset));
    in.read(reinterpret_cast<char*>(out.data()), std::streamsize(size));
    if (!in || uint64_t(in.gcount()) != size)
        throw InputError(path, "data", "cannot read " + std::to_string(size) + " bytes");
    return out;
}

// The uncompressed PVM3 file of vol: header, voxels (16-bit most significant byte first),
// the four strings.
struct PvmParts {
    std::string header;
    std::string trailer;
};

PvmParts pvm_parts(const Volume& vol, const std::string& path) {
    if (vol.type() != VoxelType::UInt8 && vol.type() != VoxelType::UInt16)
        throw InputError(path, "voxel type",
                         std::string("PVM stores uint8 or uint16 voxels (1 or 2 bytes), not ") +
                             voxel_type_name(vol.type()) + "; write .nrrd, .nii or .mhd instead");
    const Dims& d = vol.dims();
    const Spacing& s = vol.spacing();
    PvmParts parts;
    parts.header = "PVM3\n" + std::to_string(d.x) + " " + std::to_string(d.y) + " " +
                   std::to_string(d.z) + "\n" + format_exact(s.x) + " " + format_exact(s.y) + " " +
                   format_exact(s.z) + "\n" + std::to_string(voxel_bytes(vol.type())) + "\n";
    for (const char* name : kStringNames) {
        std::string text;
        for (const VolumeNote& n : vol.notes)
            if (!n.warning && n.key == name) text = n.text;
        text.erase(std::remove(text.begin(), text.end(), '\0'), text.end());
        parts.trailer += text;
        parts.trailer += '\0';
    }
    return parts;
}

// Copies voxels [first, first+count) into out in PVM byte order.
void big_endian_voxels(const Volume& vol, size_t first, size_t count, uint8_t* out) {
    if (vol.type() == VoxelType::UInt8) {
        std::memcpy(out, vol.bytes() + first, count);
        return;
    }
    const uint16_t* v = vol.voxels<uint16_t>() + first;
    for (size_t i = 0; i < count; ++i) {
        out[2 * i] = uint8_t(v[i] >> 8);
        out[2 * i + 1] = uint8_t(v[i] & 0xff);
    }
}

}  // namespace

bool is_dds(const uint8_t* data, size_t size) {
    return size >= kDdsMagicSize && (std::memcmp(data, kDdsMagic1, kDdsMagicSize) == 0 ||
                                     std::memcmp(data, kDdsMagic2, kDdsMagicSize) == 0);
}

void dds_deinterleave(uint8_t* data, size_t size, unsigned skip, uint64_t block) {
    interleave_impl(data, size, skip, block, false);
}

void dds_interleave(uint8_t* data, size_t size, unsigned skip, uint64_t block) {
    interleave_impl(data, size, skip, block, true);
}

std::vector<uint8_t> dds_decode(const uint8_t* data, size_t size, uint64_t max_bytes,
                                const std::string& file) {
    const char* field = "DDS stream";
    if (!is_dds(data, size))
        throw InputError(file, field, "expected the magic 'DDS v3d' or 'DDS v3e'");
    const bool v2 = data[6] == 'e';
    BitReader in(data + kDdsMagicSize, size - kDdsMagicSize);
    const unsigned skip = in.read(2) + 1;
    const size_t strip = size_t(in.read(16)) + 1;
    if (in.past_end()) throw InputError(file, field, "the stream ends inside its header");
    std::vector<uint8_t> out;
    // Reserve what the stream can hold at most (a 10-bit run header per 127 bytes), capped.
    const uint64_t most = uint64_t(size) * 8 / kRunHeaderBits * kMaxRun + kMaxRun;
    out.reserve(size_t(std::min<uint64_t>({most, max_bytes, uint64_t(64) << 20})));
    while (true) {
        const unsigned count = in.read(kRunBits);
        if (count == 0) break;
        const unsigned code = in.read(3);
        const int width = code == 0 ? 0 : int(code) + 1;
        const int bias = width == 0 ? 0 : 1 << (width - 1);
        if (in.past_end())
            throw InputError(file, field, "the stream ends inside a run header (truncated file?)");
        if (uint64_t(out.size()) + count > max_bytes)
            throw InputError(file, field,
                             "decodes to more than " + std::to_string(max_bytes) +
                                 " bytes, more than any PVM volume vvis reads");
        // Zero-width runs cost 10 bits per 127 bytes: a small file can decode to far more
        // than the machine holds, so the output is checked against free memory as it grows
        // (every 64 MiB), before the vector reallocates.
        if ((out.size() + count) >> 26 != out.size() >> 26)
            check_memory(2 * (uint64_t(out.size()) + count), file, field);
        for (unsigned k = 0; k < count; ++k) {
            const int r = int(in.read(width)) - bias;
            const size_t i = out.size();
            out.push_back(uint8_t((predict(out.data(), i, strip) + r) & 0xff));
        }
        if (in.past_end())
            throw InputError(file, field,
                             "the stream ends inside a run of " + std::to_string(count) +
                                 " values (truncated file?)");
    }
    if (out.empty()) throw InputError(file, field, "the stream holds no data");
    dds_interleave(out.data(), out.size(), skip, v2 ? kDdsBlock : 0);
    return out;
}

std::vector<uint8_t> dds_encode(const uint8_t* data, size_t size, unsigned skip, unsigned strip) {
    VVIS_CHECK(size > 0 && skip >= 1 && skip <= 4 && strip >= 1 && strip <= 65536);
    std::vector<uint8_t> x(data, data + size);
    dds_deinterleave(x.data(), x.size(), skip, kDdsBlock);
    // Residuals and their widths.
    std::vector<int16_t> r(size);
    std::vector<uint8_t> w(size);
    for (size_t i = 0; i < size; ++i) {
        int v = (int(x[i]) - predict(x.data(), i, strip)) & 0xff;
        if (v >= 128) v -= 256;
        r[i] = int16_t(v);
        w[i] = uint8_t(residual_width(v));
    }
    BitWriter out;
    const char* magic = size > kDdsBlock ? kDdsMagic2 : kDdsMagic1;
    for (size_t k = 0; k < kDdsMagicSize; ++k) out.bytes().push_back(uint8_t(magic[k]));
    out.write(skip - 1, 2);
    out.write(strip - 1, 16);
    // Greedy runs: a run of width W takes the next value while that costs fewer bits than a
    // new run header would (widening the run, or keeping narrower values in it), and while
    // it is shorter than 127.
    size_t i = 0;
    while (i < size) {
        int width = w[i];
        size_t j = i + 1;
        while (j < size && j - i < kMaxRun) {
            const int wj = w[j];
            if (wj > width) {
                if (int64_t(j - i) * (wj - width) > kRunHeaderBits) break;
                width = wj;
            } else if (wj < width) {
                // Would a run of the narrower values that follow pay for its header?
                const size_t look = std::min<size_t>(size - j, 16);
                int narrow = 0;
                for (size_t k = j; k < j + look; ++k) narrow = std::max<int>(narrow, w[k]);
                if (narrow < width && int64_t(look) * (width - narrow) > 2 * kRunHeaderBits) break;
            }
            ++j;
        }
        out.write(unsigned(j - i), kRunBits);
        out.write(width == 0 ? 0u : unsigned(width - 1), 3);
        const int bias = width == 0 ? 0 : 1 << (width - 1);
        if (width > 0)
            for (size_t k = i; k < j; ++k) out.write(unsigned(r[k] + bias), width);
        i = j;
    }
    out.write(0, kRunBits);  // the end; Roettger's reader also stops at the zero padding
    return std::move(out.finish());
}

Volume read_pvm(const std::string& path) {
    const uint64_t size = file_size(path);
    const std::vector<uint8_t> head = read_file_prefix(path, 4096);
    Volume vol;
    if (is_dds(head.data(), head.size())) {
        const std::vector<uint8_t> file = read_file(path);
        // The largest PVM vvis reads: kMaxVoxelCount 2-byte voxels, a header and strings.
        const uint64_t max_bytes = uint64_t(kMaxVoxelCount) * 2 + kMaxTrailer;
        const std::vector<uint8_t> pvm = dds_decode(file.data(), file.size(), max_bytes, path);
        const PvmHeader h = parse_header(pvm.data(), pvm.size(), path);
        const VoxelType type = h.components == 1 ? VoxelType::UInt8 : VoxelType::UInt16;
        const uint64_t bytes = uint64_t(h.dims.count()) * uint64_t(h.components);
        const uint64_t after = pvm.size() - h.data_offset;
        if (after < bytes)
            throw InputError(path, "data",
                             "the voxels (" + dims_text(h.dims, type) + ") need " +
                                 std::to_string(bytes) + " bytes, but the DDS stream holds only " +
                                 std::to_string(after) + " after the header");
        check_memory(bytes, path, "dimensions");
        vol = Volume(h.dims, type, h.spacing);
        fill_voxels(pvm.data() + h.data_offset, size_t(bytes), Endian::Big, vol, path, "data");
        parse_trailer(pvm.data() + h.data_offset + bytes, size_t(after - bytes), h.version, path,
                      vol);
        vol.notes.insert(vol.notes.begin(),
                         {"encoding",
                          std::string("PVM") + (h.version > 1 ? std::to_string(h.version) : "") +
                              ", DDS " + (file[6] == 'e' ? "v3e" : "v3d") + " compressed (" +
                              std::to_string(file.size()) + " bytes)",
                          false});
    } else {
        const PvmHeader h = parse_header(head.data(), head.size(), path);
        const VoxelType type = h.components == 1 ? VoxelType::UInt8 : VoxelType::UInt16;
        const uint64_t bytes = uint64_t(h.dims.count()) * uint64_t(h.components);
        if (size < h.data_offset || size - h.data_offset < bytes)
            throw InputError(path, "data",
                             "the voxels (" + dims_text(h.dims, type) + ") need " +
                                 std::to_string(bytes) +
                                 " bytes after the header, but the file holds only " +
                                 std::to_string(size - std::min<uint64_t>(size, h.data_offset)));
        const uint64_t trailer = size - h.data_offset - bytes;
        if (trailer > kMaxTrailer)
            throw InputError(
                path, h.version < 3 ? "data" : "description",
                std::to_string(trailer) + " bytes follow the voxels, more than a PVM file holds");
        check_memory(bytes, path, "dimensions");
        vol = Volume(h.dims, type, h.spacing);
        read_voxels(path, h.data_offset, Endian::Big, vol, "data");
        const std::vector<uint8_t> tail = read_range(path, h.data_offset + bytes, trailer);
        parse_trailer(tail.data(), tail.size(), h.version, path, vol);
        vol.notes.insert(vol.notes.begin(),
                         {"encoding",
                          std::string("PVM") + (h.version > 1 ? std::to_string(h.version) : "") +
                              ", uncompressed",
                          false});
    }
    vol.update_value_range();
    vol.format = "pvm";
    vol.source = path;
    vol.files = {path};
    return vol;
}

void write_pvm(const Volume& vol, const std::string& path, bool dds) {
    const PvmParts parts = pvm_parts(vol, path);
    const size_t voxel_size = voxel_bytes(vol.type());
    const size_t n = size_t(vol.voxel_count());
    if (dds) {
        std::vector<uint8_t> all(parts.header.begin(), parts.header.end());
        all.resize(parts.header.size() + n * voxel_size);
        big_endian_voxels(vol, 0, n, all.data() + parts.header.size());
        all.insert(all.end(), parts.trailer.begin(), parts.trailer.end());
        const unsigned strip = unsigned(std::clamp<int64_t>(vol.dims().x, 1, 65536));
        const std::vector<uint8_t> packed =
            dds_encode(all.data(), all.size(), unsigned(voxel_size), strip);
        write_file_atomic(
            path, [&](std::FILE* f) { write_bytes(f, packed.data(), packed.size(), path); });
        return;
    }
    write_file_atomic(path, [&](std::FILE* f) {
        write_bytes(f, parts.header.data(), parts.header.size(), path);
        constexpr size_t kChunk = size_t(1) << 20;
        std::vector<uint8_t> buf(kChunk * voxel_size);
        for (size_t first = 0; first < n; first += kChunk) {
            const size_t count = std::min(kChunk, n - first);
            big_endian_voxels(vol, first, count, buf.data());
            write_bytes(f, buf.data(), count * voxel_size, path);
        }
        write_bytes(f, parts.trailer.data(), parts.trailer.size(), path);
    });
}

}  // namespace vvis::io
