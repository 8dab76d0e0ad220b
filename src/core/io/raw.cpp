// Headerless raw volumes. The layout comes from the user as "WxHxD:type[:endian]", e.g.
// "256x256x128:uint16:big"; type is uint8|uint16|int16|float32, endian little (default) or
// big. The file must hold exactly W*H*D voxels: a wrong description must fail, not give a
// wrong image. Spacing is not stored (1 1 1 unless the caller overrides it).
#include <cstdio>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis::io {

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> parts;
    size_t start = 0;
    while (true) {
        const size_t at = s.find(sep, start);
        parts.push_back(s.substr(start, at == std::string::npos ? std::string::npos : at - start));
        if (at == std::string::npos) return parts;
        start = at + 1;
    }
}

struct RawLayout {
    Dims dims;
    VoxelType type = VoxelType::UInt8;
    Endian endian = Endian::Little;
};

RawLayout parse_description(const std::string& description, const std::string& path) {
    const std::string expected =
        "expected WxHxD:type[:endian] with type uint8|uint16|int16|"
        "float32 and endian little|big, got '" +
        description + "'";
    const std::vector<std::string> parts = split(trim(description), ':');
    if (parts.size() < 2 || parts.size() > 3) throw InputError(path, "description", expected);

    const std::vector<std::string> sizes = split(to_lower(trim(parts[0])), 'x');
    int64_t n[3];
    if (sizes.size() != 3) throw InputError(path, "description", expected);
    for (int a = 0; a < 3; ++a) {
        if (!parse_int64(trim(sizes[size_t(a)]), &n[a]))
            throw InputError(path, "description", expected);
    }

    RawLayout layout;
    layout.dims = {n[0], n[1], n[2]};
    if (!parse_voxel_type(to_lower(trim(parts[1])), &layout.type))
        throw InputError(path, "description", expected);
    if (parts.size() == 3) {
        if (!parse_endian(to_lower(trim(parts[2])), &layout.endian))
            throw InputError(path, "description", expected);
    }
    return layout;
}

}  // namespace

Volume read_raw(const std::string& path, const std::string& description) {
    const RawLayout layout = parse_description(description, path);
    const int64_t count = checked_voxel_count(layout.dims, layout.type, path, "description");
    const uint64_t need = uint64_t(count) * voxel_bytes(layout.type);
    const uint64_t size = file_size(path);
    if (size != need)
        throw InputError(path, "description",
                         "'" + description + "' needs exactly " + std::to_string(need) +
                             " bytes, the file has " + std::to_string(size));

    check_memory(need, path, "description");
    Volume vol(layout.dims, layout.type);
    read_voxels(path, 0, layout.endian, vol, "description");
    vol.update_value_range();
    vol.format = "raw";
    vol.source = path;
    vol.files = {path};
    return vol;
}

void write_raw(const Volume& vol, const std::string& path) {
    VVIS_CHECK(!vol.empty());
    // Little-endian, whatever the host, so that the default description reads it back.
    write_file_atomic(path, [&](std::FILE* f) {
        std::vector<uint8_t> scratch;
        write_bytes(f, little_endian_voxels(vol, scratch), vol.byte_count(), path);
    });
}

}  // namespace vvis::io
