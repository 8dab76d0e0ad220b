// NRRD reader and writer (teem "Definition of NRRD File Format", magics NRRD0001..NRRD0005,
// https://teem.sourceforge.net/nrrd/format.html).
//
// Supported: 3D scalar volumes of type uchar / short / ushort / float, encodings raw and
// gzip, attached (.nrrd: header, blank line, data) and detached (`data file:` relative to
// the header's folder) headers, `byte skip` (-1 = data at the end, raw only), `line skip`,
// `spacings` and `space directions` (spacing = length of each axis vector).
// Not supported, refused by name: other types, encodings ascii/hex/bzip2, `data file: LIST`
// and multi-file patterns.
//
// NRRD has no field for the significant bits of uint16 data; vvis keeps them in the
// key/value pair `vvis_bits_stored:=N` (other key/value pairs are ignored).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis::io {

namespace {

constexpr uint64_t kMaxHeaderBytes = uint64_t(16) << 20;
const char* const kBitsStoredKey = "vvis_bits_stored";

struct Field {
    std::string name;  // as written, for messages
    std::string value;
};

struct NrrdHeader {
    std::map<std::string, Field> fields;  // by canonical name (lower case, no spaces)
    std::map<std::string, std::string> key_values;
    bool blank_line_found = false;  // an attached header ends with a blank line
    uint64_t data_offset = 0;       // first byte after the blank line
};

std::string canonical_field(const std::string& name) {
    std::string out;
    for (char c : to_lower(name))
        if (c != ' ') out += c;
    return out;
}

const Field* find_field(const NrrdHeader& h, const std::string& canon) {
    const auto it = h.fields.find(canon);
    return it == h.fields.end() ? nullptr : &it->second;
}

void parse_header_line(const std::string& path, const std::string& line, NrrdHeader& h) {
    if (line.empty() || line[0] == '#') return;
    const size_t colon_space = line.find(": ");
    const size_t colon_equal = line.find(":=");
    if (colon_equal != std::string::npos &&
        (colon_space == std::string::npos || colon_equal < colon_space)) {
        h.key_values[line.substr(0, colon_equal)] = line.substr(colon_equal + 2);
        return;
    }
    if (colon_space == std::string::npos)
        throw InputError(path, "header",
                         "expected '<field>: <value>' or '<key>:=<value>', got '" + line + "'");
    const std::string name = trim(line.substr(0, colon_space));
    const std::string canon = canonical_field(name);
    if (h.fields.count(canon)) throw InputError(path, name, "the field appears more than once");
    h.fields[canon] = Field{name, trim(line.substr(colon_space + 2))};
}

// Reads the header lines (after the magic) up to the first blank line or the end of the
// file.
NrrdHeader read_header(const std::string& path) {
    const std::vector<uint8_t> start = read_file_prefix(path, 4);
    if (start.size() < 4 || std::memcmp(start.data(), "NRRD", 4) != 0)
        throw InputError(path, "magic", "expected a file starting with 'NRRD000X'");
    NrrdHeader h;
    bool first = true;
    const HeaderScan scan = scan_header_lines(
        path, kMaxHeaderBytes,
        [&] {
            h = NrrdHeader();
            first = true;
        },
        [&](std::string line, uint64_t next) {
            if (!line.empty() && line.back() == '\r') line.pop_back();
            if (first) {
                first = false;
                const std::string magic = trim(line);
                if (magic.size() != 8 || magic.compare(0, 7, "NRRD000") != 0 || magic[7] < '1' ||
                    magic[7] > '5')
                    throw InputError(path, "magic",
                                     "expected NRRD0001 .. NRRD0005, got '" + magic + "'");
                return false;
            }
            if (line.empty()) {
                h.blank_line_found = true;
                h.data_offset = next;
                return true;
            }
            parse_header_line(path, line, h);
            // After "data file: LIST" the remaining lines name data files (refused later).
            const Field* data_file = find_field(h, "datafile");
            return data_file && split_ws(data_file->value) == std::vector<std::string>{"LIST"};
        });
    if (scan == HeaderScan::TooLong)
        throw InputError(path, "header",
                         "no blank line ends the header within the first " +
                             std::to_string(kMaxHeaderBytes) + " bytes");
    return h;
}

const Field& require_field(const NrrdHeader& h, const std::string& path, const std::string& canon,
                           const std::string& name) {
    const Field* f = find_field(h, canon);
    if (!f) throw InputError(path, name, "required field is missing");
    return *f;
}

VoxelType parse_type(const std::string& path, const Field& f) {
    const std::string t = to_lower(trim(f.value));
    // Collapse inner whitespace ("unsigned  char").
    std::string words;
    for (const std::string& w : split_ws(t)) words += (words.empty() ? "" : " ") + w;
    for (const char* s : {"uchar", "unsigned char", "uint8", "uint8_t"})
        if (words == s) return VoxelType::UInt8;
    for (const char* s :
         {"short", "short int", "signed short", "signed short int", "int16", "int16_t"})
        if (words == s) return VoxelType::Int16;
    for (const char* s : {"ushort", "unsigned short", "unsigned short int", "uint16", "uint16_t"})
        if (words == s) return VoxelType::UInt16;
    if (words == "float") return VoxelType::Float32;
    throw InputError(path, f.name,
                     "unsupported type '" + f.value +
                         "'; supported: uchar (uint8), short (int16), ushort (uint16), float");
}

enum class Encoding { Raw, Gzip };

Encoding parse_encoding(const std::string& path, const Field& f) {
    const std::string e = to_lower(f.value);
    if (e == "raw") return Encoding::Raw;
    if (e == "gzip" || e == "gz") return Encoding::Gzip;
    throw InputError(path, f.name, "unsupported encoding '" + f.value + "'; supported: raw, gzip");
}

// Parses `space directions`: three entries, each "none" or a vector "(x,y,z)" of any
// dimension. Returns the vector lengths, NaN for "none"; *oblique is set where the vectors
// are not the positive axes in order (a rotation, flip or permutation: an orientation vvis
// does not keep).
std::vector<double> parse_space_directions(const std::string& path, const Field& f, bool* oblique) {
    std::vector<double> lengths;
    const std::string& s = f.value;
    const std::string bad = "needs 3 vectors like (1,0,0) or 'none', got '" + s + "'";
    size_t i = 0;
    while (true) {
        while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
        if (i >= s.size()) break;
        if (s.compare(i, 4, "none") == 0) {
            lengths.push_back(std::nan(""));
            i += 4;
            continue;
        }
        if (s[i] != '(') throw InputError(path, f.name, bad);
        const size_t close = s.find(')', i);
        if (close == std::string::npos) throw InputError(path, f.name, bad);
        const std::string inner = s.substr(i + 1, close - i - 1);
        double sum = 0;
        size_t start = 0;
        int components = 0, nonzero = 0;
        while (true) {
            const size_t comma = inner.find(',', start);
            const std::string token = trim(inner.substr(
                start, comma == std::string::npos ? std::string::npos : comma - start));
            double v;
            if (!parse_double(token, &v)) throw InputError(path, f.name, bad);
            sum += v * v;
            ++components;
            if (v != 0 && (components != int(lengths.size()) + 1 || v < 0)) *oblique = true;
            nonzero += v != 0;
            if (comma == std::string::npos) break;
            start = comma + 1;
        }
        if (components < 1) throw InputError(path, f.name, bad);
        if (nonzero > 1) *oblique = true;
        lengths.push_back(std::sqrt(sum));
        i = close + 1;
    }
    if (lengths.size() != 3) throw InputError(path, f.name, bad);
    return lengths;
}

// The spacing, and in notes what of the header's geometry was not kept as given (warnings,
// printed by vvis info and convert).
Spacing parse_spacing(const std::string& path, const NrrdHeader& h,
                      std::vector<VolumeNote>* notes) {
    double axis[3] = {1, 1, 1};
    bool known[3] = {false, false, false};
    const Field* directions = find_field(h, "spacedirections");
    if (const Field* f = directions) {
        bool oblique = false;
        const std::vector<double> lengths = parse_space_directions(path, *f, &oblique);
        if (oblique)
            notes->push_back({"orientation",
                              "space directions " + f->value +
                                  " are not the axes in order: vvis keeps their lengths as the "
                                  "spacing, not the orientation",
                              true});
        for (int a = 0; a < 3; ++a) {
            if (std::isnan(lengths[a])) continue;
            if (!(lengths[a] > 0))
                throw InputError(path, f->name, "axis vectors must have a non-zero length");
            axis[a] = lengths[a];
            known[a] = true;
        }
    }
    if (const Field* f = find_field(h, "spacings")) {
        const std::vector<std::string> tokens = split_ws(f->value);
        if (tokens.size() != 3)
            throw InputError(path, f->name, "needs 3 numbers, got '" + f->value + "'");
        if (directions)
            notes->push_back({"spacing",
                              "both 'spacings' and 'space directions' are given (NRRD allows "
                              "one): the directions' lengths are used",
                              true});
        for (int a = 0; a < 3; ++a) {
            const std::string name = "axis " + std::to_string(a);
            if (known[a]) continue;
            if (to_lower(tokens[a]) == "nan") {  // NaN: unknown spacing
                notes->push_back({"spacing", name + ": spacing nan (unknown), 1 assumed", true});
                continue;
            }
            double v;
            if (!parse_double(tokens[a], &v) || !std::isfinite(v))
                throw InputError(path, f->name, "needs 3 finite numbers, got '" + f->value + "'");
            axis[a] = std::fabs(v);  // a negative spacing flips the axis; vvis keeps its size
            if (v < 0)
                notes->push_back({"spacing",
                                  name + ": spacing " + tokens[a] +
                                      " flips the axis; vvis keeps its size and draws it "
                                      "unflipped",
                                  true});
        }
    }
    const Spacing spacing{axis[0], axis[1], axis[2]};
    check_spacing(spacing, path,
                  find_field(h, "spacedirections") ? "space directions" : "spacings");
    return spacing;
}

int64_t parse_skip(const std::string& path, const NrrdHeader& h, const std::string& canon,
                   int64_t lowest) {
    const Field* f = find_field(h, canon);
    if (!f) return 0;
    int64_t v;
    if (!parse_int64(f->value, &v) || v < lowest)
        throw InputError(
            path, f->name,
            "needs an integer >= " + std::to_string(lowest) + ", got '" + f->value + "'");
    return v;
}

// Offset of the byte after `lines` newlines counted from `start` in file `data_path`.
uint64_t skip_lines(const std::string& header_path, const std::string& data_path, uint64_t start,
                    int64_t lines) {
    if (lines == 0) return start;
    std::ifstream in(data_path, std::ios::binary);
    in.seekg(std::streamoff(start));
    uint64_t pos = start;
    int64_t seen = 0;
    char buf[1 << 16];
    while (in) {
        in.read(buf, sizeof buf);
        const std::streamsize got = in.gcount();
        for (std::streamsize i = 0; i < got; ++i) {
            if (buf[i] == '\n' && ++seen == lines) return pos + uint64_t(i) + 1;
        }
        pos += uint64_t(got);
        if (got == 0) break;
    }
    throw InputError(header_path, "line skip",
                     "the data holds only " + std::to_string(seen) + " lines, cannot skip " +
                         std::to_string(lines));
}

constexpr TypeName kWrittenTypes[] = {{VoxelType::UInt8, "unsigned char"},
                                      {VoxelType::UInt16, "unsigned short"},
                                      {VoxelType::Int16, "short"},
                                      {VoxelType::Float32, "float"}};

}  // namespace

Volume read_nrrd(const std::string& path) {
    const NrrdHeader h = read_header(path);

    const Field& dimension = require_field(h, path, "dimension", "dimension");
    int64_t ndim;
    if (!parse_int64(dimension.value, &ndim))
        throw InputError(path, dimension.name, "needs an integer, got '" + dimension.value + "'");
    if (ndim != 3)
        throw InputError(path, dimension.name,
                         "only 3D volumes are supported, got dimension " + dimension.value);
    const VoxelType type = parse_type(path, require_field(h, path, "type", "type"));
    const Field& sizes_field = require_field(h, path, "sizes", "sizes");
    const std::vector<int64_t> sizes = parse_ints(sizes_field.value, 3, path, sizes_field.name);
    const Dims dims{sizes[0], sizes[1], sizes[2]};
    const int64_t count = checked_voxel_count(dims, type, path, sizes_field.name);
    const uint64_t bytes = uint64_t(count) * voxel_bytes(type);
    const Encoding encoding = parse_encoding(path, require_field(h, path, "encoding", "encoding"));

    Endian endian = host_endian();
    if (const Field* f = find_field(h, "endian")) {
        if (!parse_endian(to_lower(f->value), &endian))
            throw InputError(path, f->name, "needs 'little' or 'big', got '" + f->value + "'");
    } else if (voxel_bytes(type) > 1) {
        throw InputError(
            path, "endian",
            "required for " + std::string(voxel_type_name(type)) + " data, but missing");
    }
    std::vector<VolumeNote> notes;
    const Spacing spacing = parse_spacing(path, h, &notes);
    const int64_t line_skip = parse_skip(path, h, "lineskip", 0);
    const int64_t byte_skip = parse_skip(path, h, "byteskip", -1);

    int bits_stored = 0;
    if (const auto it = h.key_values.find(kBitsStoredKey); it != h.key_values.end()) {
        int64_t bits;
        if (!parse_int64(trim(it->second), &bits) || bits < 1 || bits > 16)
            throw InputError(path, kBitsStoredKey,
                             "needs an integer 1..16, got '" + it->second + "'");
        bits_stored = int(bits);
    }

    // Where the data lives.
    std::string data_path = path;
    uint64_t start = 0;
    std::string data_field = "data";
    if (const Field* f = find_field(h, "datafile")) {
        data_field = f->name;
        const std::vector<std::string> tokens = split_ws(f->value);
        if (tokens.empty()) throw InputError(path, f->name, "needs a file name");
        if (tokens[0] == "LIST")
            throw InputError(path, f->name,
                             "'LIST' (one data file per slice) is not supported; use a single "
                             "data file");
        if (is_file_pattern(tokens))
            throw InputError(path, f->name,
                             "multi-file patterns ('" + f->value +
                                 "') are not supported; use a single data file");
        data_path = resolve_data_file(path, f->value, f->name);
    } else {
        if (!h.blank_line_found)
            throw InputError(path, "data file",
                             "no 'data file' field, and no blank line with data after the "
                             "header");
        start = h.data_offset;
    }
    const uint64_t data_size = file_size(data_path);
    start = skip_lines(path, data_path, start, line_skip);

    Volume vol;
    if (encoding == Encoding::Raw) {
        uint64_t offset;
        if (byte_skip == -1) {
            if (data_size < bytes)
                throw InputError(path, sizes_field.name,
                                 dims_text(dims, type) + " needs " + std::to_string(bytes) +
                                     " bytes, but '" + basename(data_path) + "' has " +
                                     std::to_string(data_size));
            offset = data_size - bytes;
        } else {
            offset = start + uint64_t(byte_skip);
        }
        if (offset > data_size || data_size - offset < bytes)
            throw InputError(path, sizes_field.name,
                             dims_text(dims, type) + " needs " + std::to_string(bytes) +
                                 " bytes after offset " + std::to_string(offset) + ", but '" +
                                 basename(data_path) + "' has " + std::to_string(data_size) +
                                 " bytes");
        check_memory(bytes, path, sizes_field.name);
        vol = Volume(dims, type, spacing);
        read_voxels(data_path, offset, endian, vol, data_field);
        note_trailing_bytes(&notes, data_path, data_size, offset + bytes);
    } else {
        if (byte_skip == -1)
            throw InputError(path, "byte skip",
                             "-1 (data at the end) is only allowed with raw "
                             "encoding");
        if (start > data_size) start = data_size;
        const uint64_t compressed = data_size - start;
        const uint64_t expected = uint64_t(byte_skip) + bytes;
        if (!can_inflate_to(compressed, expected))
            throw InputError(path, sizes_field.name,
                             dims_text(dims, type) + " needs " + std::to_string(bytes) +
                                 " bytes, more than " + std::to_string(compressed) +
                                 " bytes of gzip data can hold");
        check_memory(data_size + expected + bytes, path, sizes_field.name);
        const std::vector<uint8_t> file = read_file(data_path);
        const std::vector<uint8_t> raw =
            gunzip(file.data() + start, size_t(compressed), size_t(expected), path, data_field);
        vol = Volume(dims, type, spacing);
        fill_voxels(raw.data() + byte_skip, size_t(bytes), endian, vol, path, data_field);
    }
    if (bits_stored && type == VoxelType::UInt16) vol.set_bits_stored(bits_stored);
    vol.update_value_range();
    vol.format = "nrrd";
    vol.notes = std::move(notes);
    vol.source = path;
    vol.files = {path};
    if (data_path != path) vol.files.push_back(data_path);
    return vol;
}

void write_nrrd(const Volume& vol, const std::string& path, bool gzip_encoding) {
    VVIS_CHECK(!vol.empty());
    const bool detached = iends_with(path, ".nhdr");
    const Dims& d = vol.dims();
    const Spacing& s = vol.spacing();
    std::string header = "NRRD0004\n# written by vvis\n";
    header += std::string("type: ") + type_name(kWrittenTypes, vol.type()) + "\n";
    header += "dimension: 3\n";
    header += "sizes: " + std::to_string(d.x) + " " + std::to_string(d.y) + " " +
              std::to_string(d.z) + "\n";
    header +=
        "spacings: " + format_exact(s.x) + " " + format_exact(s.y) + " " + format_exact(s.z) + "\n";
    header += "endian: little\n";
    header += std::string("encoding: ") + (gzip_encoding ? "gzip" : "raw") + "\n";
    if (vol.type() == VoxelType::UInt16 && vol.bits_stored() < 16)
        header += std::string(kBitsStoredKey) + ":=" + std::to_string(vol.bits_stored()) + "\n";

    std::vector<uint8_t> scratch;
    const uint8_t* voxels = little_endian_voxels(vol, scratch);
    std::vector<uint8_t> compressed;
    if (gzip_encoding) compressed = gzip(voxels, vol.byte_count());
    const uint8_t* data = gzip_encoding ? compressed.data() : voxels;
    const size_t data_bytes = gzip_encoding ? compressed.size() : vol.byte_count();

    if (detached) {
        const std::string stem = path.substr(0, path.size() - 5);
        const std::string data_path = stem + (gzip_encoding ? ".raw.gz" : ".raw");
        check_not_an_input(data_path, "data file", vol.files);
        check_data_file_free(path, data_path, "data file", {"data file", "datafile"});
        header += "data file: " + basename(data_path) + "\n";
        write_files_atomic(
            {{data_path, [&](std::FILE* f) { write_bytes(f, data, data_bytes, data_path); }},
             {path, [&](std::FILE* f) { write_bytes(f, header.data(), header.size(), path); }}});
    } else {
        header += "\n";
        write_file_atomic(path, [&](std::FILE* f) {
            write_bytes(f, header.data(), header.size(), path);
            write_bytes(f, data, data_bytes, path);
        });
    }
}

}  // namespace vvis::io
