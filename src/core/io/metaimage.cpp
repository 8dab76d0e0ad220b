// MetaImage reader and writer (ITK/VTK MetaIO, https://itk.org/Wiki/ITK/MetaIO/Documentation):
// text lines "Key = Value" ending with ElementDataFile, which names the data file (relative
// to the header's folder) or is LOCAL when the data follows the header (.mha).
//
// Read: NDims = 3, DimSize, ElementType MET_UCHAR / MET_USHORT / MET_SHORT / MET_FLOAT,
// ElementSpacing (ElementSize as a fallback), BinaryDataByteOrderMSB / ElementByteOrderMSB,
// CompressedData (a zlib stream) with an optional CompressedDataSize, HeaderSize (bytes to
// skip in a detached data file; -1 = the data is at its end). Refused by name: other element
// types, several channels, ASCII data, LIST and file-pattern data files.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis::io {

namespace {

constexpr uint64_t kMaxHeaderBytes = uint64_t(16) << 20;
constexpr uint64_t kMaxDeflateRatio = 1032;  // deflate never compresses better than ~1032:1

struct Entry {
    std::string key;  // as written
    std::string value;
};

struct MetaHeader {
    std::map<std::string, Entry> entries;  // by lower-case key
    uint64_t data_offset = 0;              // first byte after the ElementDataFile line
};

// Reads "Key = Value" lines up to and including ElementDataFile.
MetaHeader read_header(const std::string& path) {
    const uint64_t size = file_size(path);
    uint64_t want = 1 << 16;
    while (true) {
        const std::vector<uint8_t> buf = read_file_prefix(path, std::min(want, size));
        const bool at_eof = buf.size() == size;
        const std::string text(buf.begin(), buf.end());
        MetaHeader h;
        size_t pos = 0;
        while (pos < text.size()) {
            size_t end = text.find('\n', pos);
            if (end == std::string::npos) {
                if (!at_eof) break;
                end = text.size();
            }
            const std::string line = trim(text.substr(pos, end - pos));
            pos = end + 1;
            if (line.empty()) continue;
            const size_t eq = line.find('=');
            if (eq == std::string::npos)
                throw InputError(path, "header",
                                 "expected 'Key = Value', got '" + line.substr(0, 80) + "'");
            const std::string key = trim(line.substr(0, eq));
            const std::string lower = to_lower(key);
            if (h.entries.count(lower))
                throw InputError(path, key, "the field appears more than once");
            h.entries[lower] = Entry{key, trim(line.substr(eq + 1))};
            if (lower == "elementdatafile") {
                h.data_offset = std::min<uint64_t>(pos, size);
                return h;
            }
        }
        if (at_eof)
            throw InputError(path, "ElementDataFile",
                             "required field is missing (it must end the header)");
        if (want >= kMaxHeaderBytes)
            throw InputError(path, "ElementDataFile",
                             "not found within the first " + std::to_string(kMaxHeaderBytes) +
                                 " bytes of the header");
        want *= 4;
    }
}

const Entry* find_entry(const MetaHeader& h, const std::string& key) {
    const auto it = h.entries.find(to_lower(key));
    return it == h.entries.end() ? nullptr : &it->second;
}

const Entry& require_entry(const MetaHeader& h, const std::string& path, const std::string& key) {
    const Entry* e = find_entry(h, key);
    if (!e) throw InputError(path, key, "required field is missing");
    return *e;
}

bool parse_bool(const std::string& path, const Entry& e) {
    const std::string v = to_lower(e.value);
    if (v == "true" || v == "1") return true;
    if (v == "false" || v == "0") return false;
    throw InputError(path, e.key, "needs True or False, got '" + e.value + "'");
}

struct ElementTypeName {
    VoxelType type;
    const char* name;
};
constexpr ElementTypeName kElementTypes[] = {{VoxelType::UInt8, "MET_UCHAR"},
                                             {VoxelType::UInt16, "MET_USHORT"},
                                             {VoxelType::Int16, "MET_SHORT"},
                                             {VoxelType::Float32, "MET_FLOAT"}};

const char* element_type_name(VoxelType type) {
    for (const ElementTypeName& e : kElementTypes)
        if (e.type == type) return e.name;
    return "MET_FLOAT";
}

std::string shortest_number(double v) {
    char buf[40];
    for (int precision = 6; precision <= 17; ++precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

std::string dims_text(const Dims& d, VoxelType type) {
    return std::to_string(d.x) + " x " + std::to_string(d.y) + " x " + std::to_string(d.z) + " " +
           voxel_type_name(type);
}

}  // namespace

Volume read_metaimage(const std::string& path) {
    const MetaHeader h = read_header(path);

    const Entry& ndims = require_entry(h, path, "NDims");
    int64_t n;
    if (!parse_int64(ndims.value, &n))
        throw InputError(path, ndims.key, "needs an integer, got '" + ndims.value + "'");
    if (n != 3)
        throw InputError(path, ndims.key, "only 3D volumes are supported, got " + ndims.value);
    const Entry& dim_size = require_entry(h, path, "DimSize");
    const std::vector<int64_t> sizes = parse_ints(dim_size.value, 3, path, dim_size.key);

    const Entry& element_type = require_entry(h, path, "ElementType");
    VoxelType type = VoxelType::UInt8;
    bool known_type = false;
    for (const ElementTypeName& e : kElementTypes) {
        if (to_lower(element_type.value) == to_lower(e.name)) {
            type = e.type;
            known_type = true;
        }
    }
    if (!known_type)
        throw InputError(path, element_type.key,
                         "unsupported type '" + element_type.value +
                             "'; supported: MET_UCHAR, MET_USHORT, MET_SHORT, MET_FLOAT");
    if (const Entry* e = find_entry(h, "ElementNumberOfChannels")) {
        if (e->value != "1")
            throw InputError(path, e->key, "only 1 channel is supported, got " + e->value);
    }
    if (const Entry* e = find_entry(h, "BinaryData")) {
        if (!parse_bool(path, *e))
            throw InputError(path, e->key, "ASCII data (False) is not supported");
    }
    const Dims dims{sizes[0], sizes[1], sizes[2]};
    const int64_t count = checked_voxel_count(dims, type, path, dim_size.key);
    const uint64_t bytes = uint64_t(count) * voxel_bytes(type);

    Spacing spacing;
    const Entry* spacing_entry = find_entry(h, "ElementSpacing");
    if (!spacing_entry) spacing_entry = find_entry(h, "ElementSize");
    if (spacing_entry) {
        const std::vector<double> s =
            parse_doubles(spacing_entry->value, 3, path, spacing_entry->key);
        spacing = Spacing{s[0], s[1], s[2]};
        check_spacing(spacing, path, spacing_entry->key);
    }

    Endian endian = Endian::Little;
    const Entry* msb = find_entry(h, "BinaryDataByteOrderMSB");
    if (!msb) msb = find_entry(h, "ElementByteOrderMSB");
    if (msb && parse_bool(path, *msb)) endian = Endian::Big;

    bool compressed = false;
    if (const Entry* e = find_entry(h, "CompressedData")) compressed = parse_bool(path, *e);

    int64_t header_size = 0;
    const Entry* header_size_entry = find_entry(h, "HeaderSize");
    if (header_size_entry) {
        if (!parse_int64(header_size_entry->value, &header_size) || header_size < -1)
            throw InputError(path, header_size_entry->key,
                             "needs an integer >= -1, got '" + header_size_entry->value + "'");
        if (header_size == -1 && compressed)
            throw InputError(path, header_size_entry->key,
                             "-1 (data at the end) is not allowed with compressed data");
    }

    const Entry& data_file = require_entry(h, path, "ElementDataFile");
    std::string data_path = path;
    uint64_t start = 0;
    if (to_lower(data_file.value) == "local") {
        start = h.data_offset;
        // HeaderSize describes a detached data file; for LOCAL data only -1 has a meaning.
        if (header_size > 0) header_size = 0;
    } else {
        const std::vector<std::string> tokens = split_ws(data_file.value);
        if (tokens.empty()) throw InputError(path, data_file.key, "needs a file name or LOCAL");
        if (to_lower(tokens[0]) == "list")
            throw InputError(path, data_file.key,
                             "LIST (one data file per slice) is not supported");
        if (data_file.value.find('%') != std::string::npos)
            throw InputError(path, data_file.key,
                             "file patterns ('" + data_file.value + "') are not supported");
        data_path = join_path(dirname(path), data_file.value);
        try {
            (void)file_size(data_path);
        } catch (const InputError& e) {
            throw InputError(path, data_file.key,
                             "cannot read data file '" + data_path + "' (" + e.what() + ")");
        }
    }
    const uint64_t data_size = file_size(data_path);
    const std::string data_name = basename(data_path);

    Volume vol;
    if (!compressed) {
        const uint64_t offset = header_size == -1 ? (data_size >= bytes ? data_size - bytes : 0)
                                                  : start + uint64_t(header_size);
        if (offset > data_size || data_size - offset < bytes)
            throw InputError(path, dim_size.key,
                             dims_text(dims, type) + " needs " + std::to_string(bytes) +
                                 " bytes after offset " + std::to_string(offset) + ", but '" +
                                 data_name + "' has " + std::to_string(data_size) + " bytes");
        vol = Volume(dims, type, spacing);
        read_voxels(data_path, offset, endian, vol, "ElementDataFile");
    } else {
        const uint64_t offset = start + uint64_t(header_size);
        if (offset > data_size)
            throw InputError(
                path, "HeaderSize",
                "offset " + std::to_string(offset) + " is beyond the end of '" + data_name + "'");
        uint64_t compressed_size = data_size - offset;
        if (const Entry* e = find_entry(h, "CompressedDataSize")) {
            int64_t v;
            if (!parse_int64(e->value, &v) || v <= 0)
                throw InputError(path, e->key, "needs a positive integer, got '" + e->value + "'");
            if (uint64_t(v) > compressed_size)
                throw InputError(path, e->key,
                                 e->value + " bytes of compressed data, but '" + data_name +
                                     "' holds only " + std::to_string(compressed_size) +
                                     " after offset " + std::to_string(offset));
            compressed_size = uint64_t(v);
        }
        if (bytes / kMaxDeflateRatio > compressed_size + 64)
            throw InputError(path, dim_size.key,
                             dims_text(dims, type) + " needs " + std::to_string(bytes) +
                                 " bytes, more than " + std::to_string(compressed_size) +
                                 " bytes of compressed data can hold");
        const std::vector<uint8_t> file = read_file(data_path);
        const std::vector<uint8_t> raw = gunzip(file.data() + offset, size_t(compressed_size),
                                                size_t(bytes), path, "CompressedData");
        vol = Volume(dims, type, spacing);
        fill_voxels(raw.data(), raw.size(), endian, vol, path, "CompressedData");
    }
    vol.update_value_range();
    vol.format = "metaimage";
    vol.source = path;
    return vol;
}

void write_metaimage(const Volume& vol, const std::string& path) {
    VVIS_CHECK(!vol.empty());
    const bool local = iends_with(path, ".mha");
    const Dims& d = vol.dims();
    const Spacing& s = vol.spacing();

    std::string data_path;
    std::string header =
        "ObjectType = Image\nNDims = 3\nBinaryData = True\n"
        "BinaryDataByteOrderMSB = False\nCompressedData = False\n"
        "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 0 0 0\n";
    header += "ElementSpacing = " + shortest_number(s.x) + " " + shortest_number(s.y) + " " +
              shortest_number(s.z) + "\n";
    header += "DimSize = " + std::to_string(d.x) + " " + std::to_string(d.y) + " " +
              std::to_string(d.z) + "\n";
    header += std::string("ElementType = ") + element_type_name(vol.type()) + "\n";
    if (local) {
        header += "ElementDataFile = LOCAL\n";
    } else {
        const size_t dot = path.find_last_of('.');
        const size_t slash = path.find_last_of('/');
        const bool has_ext =
            dot != std::string::npos && (slash == std::string::npos || dot > slash);
        data_path = (has_ext ? path.substr(0, dot) : path) + ".raw";
        if (data_path == path)
            throw InputError(path, "output", "a .mhd header cannot be named like its .raw data");
        header += "ElementDataFile = " + basename(data_path) + "\n";
    }

    std::vector<uint8_t> swapped;
    const uint8_t* data = vol.bytes();
    if (host_endian() == Endian::Big && voxel_bytes(vol.type()) > 1) {
        swapped.assign(vol.bytes(), vol.bytes() + vol.byte_count());
        swap_bytes(swapped.data(), size_t(vol.voxel_count()), voxel_bytes(vol.type()));
        data = swapped.data();
    }
    if (local) {
        write_file_atomic(path, [&](std::FILE* f) {
            write_bytes(f, header.data(), header.size(), path);
            write_bytes(f, data, vol.byte_count(), path);
        });
    } else {
        write_file_atomic(data_path,
                          [&](std::FILE* f) { write_bytes(f, data, vol.byte_count(), data_path); });
        write_file_atomic(
            path, [&](std::FILE* f) { write_bytes(f, header.data(), header.size(), path); });
    }
}

}  // namespace vvis::io
