// VolPack .den density files (examples/denfile.c in VolPack 1.0, Lacroute 1994):
//
//   offset  0  short map_version   1, or 0x0100 when written on a machine of the other
//                                  byte order: the magic that tells the byte order
//   offset  2  short orig_min[3], orig_max[3], orig_len[3]   the original data set
//              short extr_min[3], extr_max[3], extr_len[3]   the extracted part
//              short map_min[3],  map_max[3]                  this map
//   offset 50  short map_len[3]    the dimensions x y z (shorts 24..26 after the magic)
//   offset 56  short map_warps
//   offset 58  int   map_length    = map_len[0] * map_len[1] * map_len[2]
//   offset 62  map_length bytes of uint8 densities, x fastest
//
// No spacing is stored: a .den volume has spacing 1 1 1.
#include <cstdio>
#include <cstring>
#include <limits>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis::io {

namespace {

constexpr size_t kHeaderBytes = 62;
constexpr size_t kLenOffset = 50;
constexpr size_t kWarpsOffset = 56;
constexpr size_t kLengthOffset = 58;
constexpr uint16_t kMagic = 1;

uint16_t get16(const uint8_t* p, Endian e) {
    return e == Endian::Little ? uint16_t(p[0] | p[1] << 8) : uint16_t(p[0] << 8 | p[1]);
}

uint32_t get32(const uint8_t* p, Endian e) {
    return e == Endian::Little
               ? uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24
               : uint32_t(p[3]) | uint32_t(p[2]) << 8 | uint32_t(p[1]) << 16 | uint32_t(p[0]) << 24;
}

void put16(uint8_t* p, int64_t v) {
    p[0] = uint8_t(v & 0xff);
    p[1] = uint8_t((v >> 8) & 0xff);
}

void put32(uint8_t* p, int64_t v) {
    for (int i = 0; i < 4; ++i) p[i] = uint8_t((v >> (8 * i)) & 0xff);
}

}  // namespace

Volume read_den(const std::string& path) {
    const uint64_t size = file_size(path);
    if (size < kHeaderBytes)
        throw InputError(path, "header",
                         "a .den file starts with a 62-byte header, this file has " +
                             std::to_string(size) + " bytes");
    const std::vector<uint8_t> h = read_file_prefix(path, kHeaderBytes);

    Endian endian;
    if (get16(h.data(), Endian::Little) == kMagic) {
        endian = Endian::Little;
    } else if (get16(h.data(), Endian::Big) == kMagic) {
        endian = Endian::Big;
    } else {
        char got[16];
        std::snprintf(got, sizeof got, "0x%02x%02x", h[0], h[1]);
        throw InputError(
            path, "map_version",
            std::string("expected the VolPack magic 1 (bytes 01 00 or 00 01), got ") + got);
    }

    const uint8_t* len = h.data() + kLenOffset;
    const Dims dims{int16_t(get16(len, endian)), int16_t(get16(len + 2, endian)),
                    int16_t(get16(len + 4, endian))};
    const int64_t count = checked_voxel_count(dims, VoxelType::UInt8, path, "map_len");
    const int32_t map_length = int32_t(get32(h.data() + kLengthOffset, endian));
    if (int64_t(map_length) != count)
        throw InputError(path, "map_length",
                         "expected map_len product " + std::to_string(dims.x) + " x " +
                             std::to_string(dims.y) + " x " + std::to_string(dims.z) + " = " +
                             std::to_string(count) + ", got " + std::to_string(map_length));
    // VolPack reads map_length bytes and ignores anything after them.
    if (size - kHeaderBytes < uint64_t(count))
        throw InputError(path, "map_length",
                         "needs " + std::to_string(count) + " bytes of densities after the " +
                             "header, the file has " + std::to_string(size - kHeaderBytes));

    check_memory(uint64_t(count), path, "map_len");
    Volume vol(dims, VoxelType::UInt8);
    read_voxels(path, kHeaderBytes, endian, vol, "map_length");
    vol.update_value_range();
    vol.format = "den";
    vol.source = path;
    vol.files = {path};
    return vol;
}

void write_den(const Volume& vol, const std::string& path) {
    VVIS_CHECK(!vol.empty());
    if (vol.type() != VoxelType::UInt8)
        throw InputError(path, "type",
                         std::string(".den holds uint8 densities only, the volume is ") +
                             voxel_type_name(vol.type()));
    const Dims& d = vol.dims();
    const int64_t n[3] = {d.x, d.y, d.z};
    for (int64_t v : n) {
        if (v > std::numeric_limits<int16_t>::max())
            throw InputError(path, "map_len",
                             ".den dimensions are shorts (at most 32767), the volume is " +
                                 std::to_string(d.x) + " x " + std::to_string(d.y) + " x " +
                                 std::to_string(d.z));
    }
    if (d.count() > std::numeric_limits<int32_t>::max())
        throw InputError(path, "map_length",
                         ".den voxel counts are 32-bit ints, the volume has " +
                             std::to_string(d.count()) + " voxels");

    // Written little-endian, as VolPack's own brainsmall.den; the magic tells readers.
    uint8_t h[kHeaderBytes] = {};
    put16(h, kMagic);
    for (int a = 0; a < 3; ++a) {
        // orig, extr and map blocks each hold min, max, len.
        for (int block = 0; block < 3; ++block) {
            uint8_t* base = h + 2 + block * 18;
            put16(base + 2 * a, 0);
            put16(base + 6 + 2 * a, n[a] - 1);
            put16(base + 12 + 2 * a, n[a]);
        }
    }
    put16(h + kWarpsOffset, 0);
    put32(h + kLengthOffset, d.count());

    write_file_atomic(path, [&](std::FILE* f) {
        write_bytes(f, h, sizeof h, path);
        write_bytes(f, vol.bytes(), vol.byte_count(), path);
    });
}

}  // namespace vvis::io
