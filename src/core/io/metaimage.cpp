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
#include <map>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis::io {

namespace {

constexpr uint64_t kMaxHeaderBytes = uint64_t(16) << 20;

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
    MetaHeader h;
    const HeaderScan scan = scan_header_lines(
        path, kMaxHeaderBytes, [&] { h = MetaHeader(); },
        [&](const std::string& text, uint64_t next) {
            const std::string line = trim(text);
            if (line.empty()) return false;
            const size_t eq = line.find('=');
            if (eq == std::string::npos)
                throw InputError(path, "header",
                                 "expected 'Key = Value', got '" + line.substr(0, 80) + "'");
            const std::string key = trim(line.substr(0, eq));
            const std::string lower = to_lower(key);
            if (h.entries.count(lower))
                throw InputError(path, key, "the field appears more than once");
            h.entries[lower] = Entry{key, trim(line.substr(eq + 1))};
            if (lower != "elementdatafile") return false;
            h.data_offset = next;
            return true;
        });
    if (scan == HeaderScan::EndOfFile)
        throw InputError(path, "ElementDataFile",
                         "required field is missing (it must end the header)");
    if (scan == HeaderScan::TooLong)
        throw InputError(path, "ElementDataFile",
                         "not found within the first " + std::to_string(kMaxHeaderBytes) +
                             " bytes of the header");
    return h;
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

constexpr TypeName kElementTypes[] = {{VoxelType::UInt8, "MET_UCHAR"},
                                      {VoxelType::UInt16, "MET_USHORT"},
                                      {VoxelType::Int16, "MET_SHORT"},
                                      {VoxelType::Float32, "MET_FLOAT"}};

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
    if (!find_type_name(kElementTypes, element_type.value, &type))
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

    std::vector<VolumeNote> notes;
    for (const char* key : {"TransformMatrix", "Rotation", "Orientation"}) {
        const Entry* e = find_entry(h, key);
        if (!e) continue;
        const std::vector<std::string> t = split_ws(e->value);
        bool is_identity = t.size() == 9;
        for (size_t i = 0; is_identity && i < 9; ++i) {
            double v = 0;
            is_identity = parse_double(t[i], &v) && v == (i % 4 == 0 ? 1.0 : 0.0);
        }
        if (!is_identity)
            notes.push_back({"orientation",
                             e->key + " = " + e->value +
                                 ": vvis keeps the voxel grid and spacing, not the orientation",
                             true});
        break;  // synonyms: the first given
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
        if (is_file_pattern(tokens))
            throw InputError(path, data_file.key,
                             "file patterns ('" + data_file.value + "') are not supported");
        data_path = resolve_data_file(path, data_file.value, data_file.key);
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
        check_memory(bytes, path, dim_size.key);
        vol = Volume(dims, type, spacing);
        read_voxels(data_path, offset, endian, vol, "ElementDataFile");
        note_trailing_bytes(&notes, data_path, data_size, offset + bytes);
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
        if (!can_inflate_to(compressed_size, bytes))
            throw InputError(path, dim_size.key,
                             dims_text(dims, type) + " needs " + std::to_string(bytes) +
                                 " bytes, more than " + std::to_string(compressed_size) +
                                 " bytes of compressed data can hold");
        check_memory(data_size + 2 * bytes, path, dim_size.key);
        const std::vector<uint8_t> file = read_file(data_path);
        const std::vector<uint8_t> raw = gunzip(file.data() + offset, size_t(compressed_size),
                                                size_t(bytes), path, "CompressedData");
        vol = Volume(dims, type, spacing);
        fill_voxels(raw.data(), raw.size(), endian, vol, path, "CompressedData");
    }
    vol.update_value_range();
    vol.format = "metaimage";
    vol.notes = std::move(notes);
    vol.source = path;
    vol.files = {path};
    if (data_path != path) vol.files.push_back(data_path);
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
    header += "ElementSpacing = " + format_exact(s.x) + " " + format_exact(s.y) + " " +
              format_exact(s.z) + "\n";
    header += "DimSize = " + std::to_string(d.x) + " " + std::to_string(d.y) + " " +
              std::to_string(d.z) + "\n";
    header += std::string("ElementType = ") + type_name(kElementTypes, vol.type()) + "\n";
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
        check_not_an_input(data_path, "ElementDataFile", vol.files);
        check_data_file_free(path, data_path, "ElementDataFile", {"elementdatafile"});
        header += "ElementDataFile = " + basename(data_path) + "\n";
    }

    std::vector<uint8_t> scratch;
    const uint8_t* data = little_endian_voxels(vol, scratch);
    if (local) {
        write_file_atomic(path, [&](std::FILE* f) {
            write_bytes(f, header.data(), header.size(), path);
            write_bytes(f, data, vol.byte_count(), path);
        });
    } else {
        write_files_atomic(
            {{data_path, [&](std::FILE* f) { write_bytes(f, data, vol.byte_count(), data_path); }},
             {path, [&](std::FILE* f) { write_bytes(f, header.data(), header.size(), path); }}});
    }
}

}  // namespace vvis::io
