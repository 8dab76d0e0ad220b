// Erlangen / OpenQVis .dat volumes: a text header of "Key: value" lines next to a raw file.
//
//   ObjectFileName: brainsmall.raw      raw file, relative to the folder of the .dat
//   TaggedFileName: ---                 segmentation tags; not used
//   Resolution:     128 128 84          x y z, x fastest: voxel (x,y,z) at (z*Y + y)*X + x
//   SliceThickness: 1 1 1               spacing per axis (default 1 1 1)
//   Format:         UCHAR               UCHAR (default) | USHORT | USHORT_12 (12 bits stored)
//   ObjectType / ObjectModel / NbrTags  not used for scalar data
//   GridType:       EQUIDISTANT         the only grid supported
//
// Keys are case-insensitive; '#' starts a comment; unknown keys are ignored. Beyond the
// original format vvis also reads BitsStored (significant bits of USHORT data), ByteOrder
// (little by default, as written on the PCs these files come from) and, as extensions of
// its own that other readers may not know, Format SHORT (int16) and FLOAT (float32).
#include <cctype>
#include <cstdio>
#include <cstring>
#include <map>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis::io {

namespace {

constexpr uint64_t kMaxHeaderBytes = 1 << 20;

struct DatHeader {
    std::map<std::string, std::string> values;  // lower-case key -> value
    std::map<std::string, std::string> names;   // lower-case key -> key as written

    const std::string* find(const std::string& key) const {
        const auto it = values.find(key);
        return it == values.end() ? nullptr : &it->second;
    }
};

// A '#' at the start of a line or after white space starts a comment; a '#' inside a
// file name ("scan#2.raw") does not.
std::string strip_comment(const std::string& line) {
    for (size_t i = 0; i < line.size(); ++i) {
        if (line[i] == '#' && (i == 0 || std::isspace(static_cast<unsigned char>(line[i - 1]))))
            return line.substr(0, i);
    }
    return line;
}

DatHeader parse_header(const std::string& path) {
    const uint64_t size = file_size(path);
    if (size > kMaxHeaderBytes)
        throw InputError(path, "header",
                         "a .dat header is a short text file, this one has " +
                             std::to_string(size) + " bytes (is it the raw file?)");
    const std::vector<uint8_t> bytes = read_file(path, kMaxHeaderBytes);
    const std::string text(bytes.begin(), bytes.end());
    if (text.find('\0') != std::string::npos)
        throw InputError(path, "header", "expected text 'Key: value' lines, found binary data");

    DatHeader header;
    size_t pos = 0;
    int line_number = 0;
    while (pos <= text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string::npos) end = text.size();
        const std::string line = trim(strip_comment(text.substr(pos, end - pos)));
        pos = end + 1;
        ++line_number;
        if (line.empty()) continue;
        const size_t colon = line.find(':');
        if (colon == std::string::npos)
            throw InputError(path, "line " + std::to_string(line_number),
                             "expected 'Key: value', got '" + line + "'");
        const std::string name = trim(line.substr(0, colon));
        const std::string key = to_lower(name);
        if (header.values.count(key)) throw InputError(path, name, "appears twice");
        header.values[key] = trim(line.substr(colon + 1));
        header.names[key] = name;
    }
    return header;
}

struct FormatSpec {
    VoxelType type;
    int bits_stored;
};

// SHORT and FLOAT are vvis extensions.
constexpr TypeName kFormats[] = {{VoxelType::UInt8, "UCHAR"},
                                 {VoxelType::UInt16, "USHORT"},
                                 {VoxelType::Int16, "SHORT"},
                                 {VoxelType::Float32, "FLOAT"}};

FormatSpec parse_format(const std::string& value, const std::string& path) {
    if (iequals(value, "USHORT_12")) return {VoxelType::UInt16, 12};
    VoxelType type;
    if (find_type_name(kFormats, value, &type)) return {type, int(8 * voxel_bytes(type))};
    throw InputError(path, "Format",
                     "expected UCHAR, USHORT, USHORT_12, SHORT or FLOAT, got '" + value + "'");
}

Endian parse_byte_order(const std::string& value, const std::string& path) {
    const std::string b = to_lower(value);
    if (b == "little" || b == "little_endian") return Endian::Little;
    if (b == "big" || b == "big_endian") return Endian::Big;
    throw InputError(path, "ByteOrder", "expected little or big, got '" + value + "'");
}

// The raw file's name: <stem>.raw next to the header.
std::string raw_path_for(const std::string& path) {
    const std::string base = basename(path);
    const size_t dot = base.find_last_of('.');
    const std::string stem = dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
    return dirname(path) + stem + ".raw";
}

}  // namespace

Volume read_dat(const std::string& path) {
    const DatHeader header = parse_header(path);

    const std::string* object = header.find("objectfilename");
    if (!object || object->empty())
        throw InputError(path, "ObjectFileName", "missing: the header must name the raw file");
    const std::string* resolution = header.find("resolution");
    if (!resolution) throw InputError(path, "Resolution", "missing: expected 3 positive integers");

    FormatSpec format{VoxelType::UInt8, 8};
    if (const std::string* f = header.find("format")) format = parse_format(*f, path);

    const std::vector<int64_t> r = parse_ints(*resolution, 3, path, "Resolution");
    const Dims dims{r[0], r[1], r[2]};
    const int64_t count = checked_voxel_count(dims, format.type, path, "Resolution");

    Spacing spacing;
    if (const std::string* t = header.find("slicethickness")) {
        const std::vector<double> s = parse_doubles(*t, 3, path, "SliceThickness");
        spacing = {s[0], s[1], s[2]};
        check_spacing(spacing, path, "SliceThickness");
    }

    if (const std::string* b = header.find("bitsstored")) {
        int64_t bits = 0;
        const int64_t full = int64_t(8 * voxel_bytes(format.type));
        if (!parse_int64(*b, &bits) || bits < 1 || bits > full)
            throw InputError(
                path, "BitsStored",
                "expected an integer 1.." + std::to_string(full) + ", got '" + *b + "'");
        if (format.type != VoxelType::UInt16 && bits != full)
            throw InputError(path, "BitsStored",
                             "only USHORT data can store fewer bits than its type, got " + *b +
                                 " with Format " + voxel_type_name(format.type));
        format.bits_stored = int(bits);
    }

    Endian endian = Endian::Little;
    if (const std::string* b = header.find("byteorder")) endian = parse_byte_order(*b, path);

    if (const std::string* g = header.find("gridtype")) {
        if (to_lower(*g) != "equidistant")
            throw InputError(path, "GridType",
                             "only EQUIDISTANT grids are supported, got '" + *g + "'");
    }

    // Check the raw file before allocating anything: a header may lie about its size.
    const std::string raw = join_path(dirname(path), *object);
    uint64_t raw_size = 0;
    try {
        raw_size = file_size(raw);
    } catch (const InputError& e) {
        std::string why = e.what();
        const std::string prefix = raw + ": " + e.field() + ": ";
        if (why.compare(0, prefix.size(), prefix) == 0) why.erase(0, prefix.size());
        throw InputError(path, "ObjectFileName", "raw file " + raw + ": " + why);
    }
    if (file_key(raw) == file_key(path))
        throw InputError(path, "ObjectFileName",
                         "names the header itself ('" + *object + "') as its raw file");
    const uint64_t need = uint64_t(count) * voxel_bytes(format.type);
    if (raw_size < need)
        throw InputError(path, "ObjectFileName",
                         "raw file " + raw + " has " + std::to_string(raw_size) +
                             " bytes, Resolution " + std::to_string(dims.x) + " " +
                             std::to_string(dims.y) + " " + std::to_string(dims.z) + " of " +
                             voxel_type_name(format.type) + " needs " + std::to_string(need));

    check_memory(need, path, "Resolution");
    Volume vol(dims, format.type, spacing);
    read_voxels(raw, 0, endian, vol, "ObjectFileName");
    if (format.type == VoxelType::UInt16) vol.set_bits_stored(format.bits_stored);
    vol.update_value_range();
    vol.format = "dat";
    note_trailing_bytes(&vol.notes, raw, raw_size, need);
    vol.source = path;
    vol.files = {path, raw};
    return vol;
}

void write_dat(const Volume& vol, const std::string& path) {
    VVIS_CHECK(!vol.empty());
    const std::string raw = raw_path_for(path);
    if (raw == path)
        throw InputError(path, "path",
                         "the header would overwrite its own raw file; "
                         "name the header <name>.dat");
    check_not_an_input(raw, "ObjectFileName", vol.files);
    check_data_file_free(path, raw, "ObjectFileName", {"objectfilename"});

    const Spacing& s = vol.spacing();
    std::string text;
    text += "ObjectFileName: " + basename(raw) + "\n";
    text += "TaggedFileName: ---\n";
    text += "Resolution: " + std::to_string(vol.dims().x) + " " + std::to_string(vol.dims().y) +
            " " + std::to_string(vol.dims().z) + "\n";
    text += "SliceThickness: " + format_exact(s.x) + " " + format_exact(s.y) + " " +
            format_exact(s.z) + "\n";
    text += std::string("Format: ") + type_name(kFormats, vol.type()) + "\n";
    if (vol.type() == VoxelType::UInt16 && vol.bits_stored() < 16)
        text += "BitsStored: " + std::to_string(vol.bits_stored()) + "\n";
    if (vol.type() != VoxelType::UInt8) text += "ByteOrder: little\n";
    text += "NbrTags: 0\n";
    text += "ObjectType: TEXTURE_VOLUME_OBJECT\n";
    text += "ObjectModel: RGBA\n";
    text += "GridType: EQUIDISTANT\n";
    // Both files are complete before either is renamed; data first, then the header that
    // points at it.
    write_files_atomic(
        {{raw,
          [&](std::FILE* f) {
              std::vector<uint8_t> scratch;
              write_bytes(f, little_endian_voxels(vol, scratch), vol.byte_count(), raw);
          }},
         {path, [&](std::FILE* f) { write_bytes(f, text.data(), text.size(), path); }}});
}

}  // namespace vvis::io
