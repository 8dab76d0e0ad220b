// AVS field files (.fld), the "internal" flavour read by the TU/e volvis skeleton:
//
//   # AVS field file            first line
//   ndim=3                      key=value lines; '#' starts a comment
//   dim1=32  dim2=32  dim3=12   x fastest
//   nspace=3  veclen=1
//   data=byte                   byte | short | float (little-endian, as the volvis skeleton
//                               reads them) | xdr_short | xdr_float (big-endian, XDR)
//   field=uniform
//   min_ext=0 0 0  max_ext=31 31 44   optional: spacing = (max - min) / (dim - 1), and 1
//                               for an axis of one sample; without them spacing is 1 1 1
//   # vvis spacing: 1 1 4       written by vvis: the exact spacing (see kSpacingComment)
//   # vvis uint16: 12           written by vvis for uint16 data (stored as short, which AVS
//                               has instead): read back as uint16 with these bits stored,
//                               so the densities stay as they were (kUInt16Comment)
//   ^L^L                        two form feeds, then the binary voxels
//
// Only uniform scalar fields with inline data are supported. label, unit, min_val and
// max_val lines are ignored; variable/coord lines naming external files are refused,
// because the data would then not be the bytes after the form feeds.
#include <cmath>
#include <cstdio>
#include <map>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis::io {

namespace {

constexpr uint64_t kMaxHeaderBytes = 1 << 20;

// (max_ext - min_ext) / (dim - 1) cannot give every spacing back bit-exactly (and gives
// nothing for an axis of one sample), so the writer also records the spacing in a comment
// that other readers skip. The reader takes it only where it agrees with the extents.
const std::string kSpacingComment = "vvis spacing:";
const std::string kUInt16Comment = "vvis uint16:";

struct FldHeader {
    std::map<std::string, std::string> values;  // lower-case key -> value
    uint64_t data_offset = 0;
    std::string exact_spacing;  // from a "# vvis spacing:" comment, if any
    std::string uint16_bits;    // from a "# vvis uint16:" comment, if any

    const std::string* find(const std::string& key) const {
        const auto it = values.find(key);
        return it == values.end() ? nullptr : &it->second;
    }
};

FldHeader parse_header(const std::string& path) {
    const std::vector<uint8_t> prefix = read_file_prefix(path, kMaxHeaderBytes);
    const std::string text(prefix.begin(), prefix.end());
    const size_t avs = text.find_first_not_of(" \t", 1);
    if (text.empty() || text[0] != '#' || avs == std::string::npos ||
        text.compare(avs, 3, "AVS") != 0)
        throw InputError(path, "header", "expected an AVS field file starting with '# AVS'");
    const size_t form_feeds = text.find("\f\f");
    if (form_feeds == std::string::npos)
        throw InputError(path, "header",
                         "no two form feeds (0x0C 0x0C) ending the header in the first " +
                             std::to_string(kMaxHeaderBytes) + " bytes");

    FldHeader header;
    header.data_offset = form_feeds + 2;
    size_t pos = 0;
    while (pos < form_feeds) {
        size_t end = text.find('\n', pos);
        if (end == std::string::npos || end > form_feeds) end = form_feeds;
        std::string line = text.substr(pos, end - pos);
        pos = end + 1;
        const size_t hash = line.find('#');
        if (hash != std::string::npos) {
            const std::string comment = trim(line.substr(hash + 1));
            if (comment.compare(0, kSpacingComment.size(), kSpacingComment) == 0)
                header.exact_spacing = comment.substr(kSpacingComment.size());
            if (comment.compare(0, kUInt16Comment.size(), kUInt16Comment) == 0)
                header.uint16_bits = trim(comment.substr(kUInt16Comment.size()));
            line.erase(hash);
        }
        line = trim(line);
        if (line.empty()) continue;
        const std::string first = to_lower(split_ws(line)[0]);
        if (first.compare(0, 8, "variable") == 0 || first.compare(0, 5, "coord") == 0) {
            const std::string name = first.compare(0, 5, "coord") == 0 ? "coord" : "variable";
            if (to_lower(line).find("file") != std::string::npos)
                throw InputError(path, name,
                                 "data in external files is not supported, expected the "
                                 "voxels inline after two form feeds; got '" +
                                     line + "'");
            continue;
        }
        const size_t eq = line.find('=');
        if (eq == std::string::npos)
            throw InputError(path, "header", "expected 'key=value', got '" + line + "'");
        const std::string key = to_lower(trim(line.substr(0, eq)));
        if (header.values.count(key)) throw InputError(path, key, "appears twice");
        header.values[key] = trim(line.substr(eq + 1));
    }
    return header;
}

int64_t required_int(const FldHeader& header, const std::string& key, const std::string& path) {
    const std::string* v = header.find(key);
    if (!v) throw InputError(path, key, "missing");
    return parse_ints(*v, 1, path, key)[0];
}

struct DataSpec {
    VoxelType type;
    Endian endian;
};

DataSpec parse_data(const std::string& value, const std::string& path) {
    const std::string d = to_lower(value);
    if (d == "byte") return {VoxelType::UInt8, Endian::Little};
    if (d == "short") return {VoxelType::Int16, Endian::Little};
    if (d == "float") return {VoxelType::Float32, Endian::Little};
    if (d == "xdr_short") return {VoxelType::Int16, Endian::Big};
    if (d == "xdr_float") return {VoxelType::Float32, Endian::Big};
    throw InputError(path, "data",
                     "expected byte, short, float, xdr_short or xdr_float, got '" + value + "'");
}

// The data= names written (little-endian); uint16 is written as short where it fits.
constexpr TypeName kWrittenTypes[] = {{VoxelType::UInt8, "byte"},
                                      {VoxelType::UInt16, "short"},
                                      {VoxelType::Int16, "short"},
                                      {VoxelType::Float32, "float"}};

// An extent e with e / (n - 1) == spacing where one exists (not for every spacing and n),
// else the nearest: other readers compute the spacing from min_ext = 0 and max_ext = e.
double exact_extent(double spacing, int64_t n) {
    if (n <= 1) return 0;  // one sample: no spacing to store
    const double steps = double(n - 1);
    double e = spacing * steps;
    for (int i = 0; i < 8 && e / steps != spacing; ++i)
        e = std::nextafter(e, e / steps < spacing ? INFINITY : -INFINITY);
    return e;
}

// Replaces the spacing computed from the extents by the exact one from the comment where
// the two agree to rounding, and where the extents say nothing (one sample on that axis).
void apply_exact_spacing(const std::string& comment, const int64_t n[3], double s[3]) {
    const std::vector<std::string> tokens = split_ws(comment);
    double exact[3];
    if (tokens.size() != 3) return;
    for (int a = 0; a < 3; ++a) {
        if (!parse_double(tokens[size_t(a)], &exact[a]) || !(exact[a] > 0 && exact[a] <= 1e12))
            return;
    }
    for (int a = 0; a < 3; ++a) {
        if (n[a] == 1 || std::fabs(exact[a] - s[a]) <= 1e-13 * s[a]) s[a] = exact[a];
    }
}

}  // namespace

Volume read_fld(const std::string& path) {
    const FldHeader header = parse_header(path);

    if (required_int(header, "ndim", path) != 3)
        throw InputError(path, "ndim", "expected 3, got " + *header.find("ndim"));
    if (header.find("nspace") && required_int(header, "nspace", path) != 3)
        throw InputError(path, "nspace", "expected 3, got " + *header.find("nspace"));
    if (header.find("veclen") && required_int(header, "veclen", path) != 1)
        throw InputError(
            path, "veclen",
            "only scalar fields (veclen=1) are supported, got " + *header.find("veclen"));
    if (const std::string* f = header.find("field")) {
        if (to_lower(*f) != "uniform")
            throw InputError(path, "field", "only uniform fields are supported, got '" + *f + "'");
    }
    const std::string* data = header.find("data");
    if (!data) throw InputError(path, "data", "missing");
    DataSpec spec = parse_data(*data, path);

    const Dims dims{required_int(header, "dim1", path), required_int(header, "dim2", path),
                    required_int(header, "dim3", path)};
    const int64_t count = checked_voxel_count(dims, spec.type, path, "dim1 dim2 dim3");

    Spacing spacing;
    const std::string* min_ext = header.find("min_ext");
    const std::string* max_ext = header.find("max_ext");
    if (bool(min_ext) != bool(max_ext))
        throw InputError(path, min_ext ? "max_ext" : "min_ext",
                         "missing: min_ext and max_ext come together");
    if (min_ext) {
        const std::vector<double> lo = parse_doubles(*min_ext, 3, path, "min_ext");
        const std::vector<double> hi = parse_doubles(*max_ext, 3, path, "max_ext");
        const int64_t n[3] = {dims.x, dims.y, dims.z};
        double s[3];
        for (int a = 0; a < 3; ++a) s[a] = n[a] > 1 ? (hi[a] - lo[a]) / double(n[a] - 1) : 1.0;
        spacing = {s[0], s[1], s[2]};
        check_spacing(spacing, path, "max_ext");
        apply_exact_spacing(header.exact_spacing, n, s);
        spacing = {s[0], s[1], s[2]};
        check_spacing(spacing, path, "# " + kSpacingComment);
    }

    const uint64_t need = uint64_t(count) * voxel_bytes(spec.type);
    const uint64_t size = file_size(path);
    // More bytes are allowed: AVS may append the coordinate extents after the voxels.
    if (size - header.data_offset < need)
        throw InputError(path, "data",
                         "needs " + std::to_string(need) + " bytes of " + *data +
                             " voxels after the form feeds, the file has " +
                             std::to_string(size - header.data_offset));

    check_memory(need, path, "dim1 dim2 dim3");
    // vvis's uint16 written as short: the same bytes, read as uint16 with its bits stored.
    int uint16_bits = 0;
    if (!header.uint16_bits.empty() && spec.type == VoxelType::Int16) {
        int64_t b = 0;
        if (!parse_int64(header.uint16_bits, &b) || b < 1 || b > 16)
            throw InputError(path, "# " + kUInt16Comment,
                             "needs the bits stored, 1..16, got '" + header.uint16_bits + "'");
        uint16_bits = int(b);
        spec.type = VoxelType::UInt16;
    }
    Volume vol(dims, spec.type, spacing);
    read_voxels(path, header.data_offset, spec.endian, vol, "data");
    if (uint16_bits) {
        const uint16_t* p = vol.voxels<uint16_t>();
        for (size_t i = 0, n = size_t(vol.voxel_count()); i < n; ++i)
            if (uint32_t(p[i]) >= (uint32_t(1) << uint16_bits))
                throw InputError(path, "# " + kUInt16Comment,
                                 "says " + std::to_string(uint16_bits) + " bits, but voxel " +
                                     std::to_string(i) + " is " + std::to_string(p[i]));
        vol.set_bits_stored(uint16_bits);
    }
    vol.update_value_range();
    vol.format = "fld";
    vol.source = path;
    vol.files = {path};
    return vol;
}

void write_fld(const Volume& vol, const std::string& path) {
    VVIS_CHECK(!vol.empty());
    if (vol.type() == VoxelType::UInt16) {
        // AVS has no unsigned 16-bit type; uint16 data is written as short when it fits.
        const uint16_t* p = vol.voxels<uint16_t>();
        for (size_t i = 0, n = size_t(vol.voxel_count()); i < n; ++i) {
            if (p[i] > 32767)
                throw InputError(path, "data",
                                 "AVS fields have no unsigned 16-bit type and voxel " +
                                     std::to_string(i) + " = " + std::to_string(p[i]) +
                                     " does not fit in short (max 32767)");
        }
    }

    const Dims& d = vol.dims();
    const Spacing& s = vol.spacing();
    std::string text = "# AVS field file\n";
    text += "ndim=3\n";
    text += "dim1=" + std::to_string(d.x) + "\n";
    text += "dim2=" + std::to_string(d.y) + "\n";
    text += "dim3=" + std::to_string(d.z) + "\n";
    text += "nspace=3\n";
    text += "veclen=1\n";
    text += std::string("data=") + type_name(kWrittenTypes, vol.type()) + "\n";
    text += "field=uniform\n";
    text += "min_ext=0 0 0\n";
    text += "max_ext=" + format_exact(exact_extent(s.x, d.x)) + " " +
            format_exact(exact_extent(s.y, d.y)) + " " + format_exact(exact_extent(s.z, d.z)) +
            "\n";
    text += "# " + kSpacingComment + " " + format_exact(s.x) + " " + format_exact(s.y) + " " +
            format_exact(s.z) + "\n";
    if (vol.type() == VoxelType::UInt16)  // the densities are v / (2^bits - 1)
        text += "# " + kUInt16Comment + " " + std::to_string(vol.bits_stored()) + "\n";
    text += "\f\f";

    write_file_atomic(path, [&](std::FILE* f) {
        write_bytes(f, text.data(), text.size(), path);
        std::vector<uint8_t> scratch;
        write_bytes(f, little_endian_voxels(vol, scratch), vol.byte_count(), path);
    });
}

}  // namespace vvis::io
