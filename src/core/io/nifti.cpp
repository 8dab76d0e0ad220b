// NIfTI-1 reader and writer, single file .nii and gzip-compressed .nii.gz (the nifti1.h
// header of the NIfTI Data Format Working Group, https://nifti.nimh.nih.gov/nifti-1).
//
// Header fields used (byte offsets in the 348-byte header): sizeof_hdr 0, dim[8] 40,
// datatype 70, bitpix 72, pixdim[8] 76, vox_offset 108, scl_slope 112, scl_inter 116,
// xyzt_units 123, qform_code 252, sform_code 254, quatern_b..qoffset_z 256..276, magic 344.
// The byte order is the one in which sizeof_hdr reads 348. Only 3D data (dim[0] 3, or up to
// 7 with every extra dimension 1) of datatype 2 (uint8), 4 (int16), 16 (float32) and
// 512 (uint16) is read; the .hdr/.img pair ("ni1") and NIfTI-2 are refused by name.
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis::io {

namespace {

constexpr size_t kHeaderBytes = 348;
constexpr size_t kWrittenVoxOffset = 352;  // header + 4 bytes of (empty) extension flags

constexpr int16_t kDtUInt8 = 2, kDtInt16 = 4, kDtFloat32 = 16, kDtUInt16 = 512;

// Decompresses at most n bytes from the start of a gzip stream (the header of a .nii.gz,
// whose total size is not known until the header is read).
std::vector<uint8_t> gunzip_prefix(const std::vector<uint8_t>& in, size_t n,
                                   const std::string& path) {
    z_stream zs{};
    if (inflateInit2(&zs, 15 + 32) != Z_OK) throw InternalError("inflateInit2 failed");
    std::vector<uint8_t> out(n);
    zs.next_in = const_cast<Bytef*>(in.data());
    zs.avail_in = uInt(std::min<size_t>(in.size(), 1u << 30));
    zs.next_out = out.data();
    zs.avail_out = uInt(n);
    int ret = Z_OK;
    while (zs.avail_out > 0 && ret == Z_OK) ret = inflate(&zs, Z_NO_FLUSH);
    const size_t produced = n - zs.avail_out;
    const std::string msg = zs.msg ? zs.msg : "error " + std::to_string(ret);
    inflateEnd(&zs);
    if (ret != Z_OK && ret != Z_STREAM_END && ret != Z_BUF_ERROR)
        throw InputError(path, "gzip", "corrupt gzip data (" + msg + ")");
    out.resize(produced);
    return out;
}

class HeaderView {
  public:
    HeaderView(const uint8_t* p, bool swap) : p_(p), swap_(swap) {}
    int32_t i32(size_t off) const { return get<int32_t>(off); }
    int16_t i16(size_t off) const { return get<int16_t>(off); }
    float f32(size_t off) const { return get<float>(off); }

  private:
    template <class T>
    T get(size_t off) const {
        uint8_t b[sizeof(T)];
        std::memcpy(b, p_ + off, sizeof(T));
        if (swap_) swap_bytes(b, 1, sizeof(T));
        T v;
        std::memcpy(&v, b, sizeof(T));
        return v;
    }
    const uint8_t* p_;
    bool swap_;
};

int32_t read_i32(const uint8_t* p, bool swap) {
    return HeaderView(p, swap).i32(0);
}

VoxelType parse_datatype(int16_t code, const std::string& path) {
    switch (code) {
        case kDtUInt8:
            return VoxelType::UInt8;
        case kDtInt16:
            return VoxelType::Int16;
        case kDtFloat32:
            return VoxelType::Float32;
        case kDtUInt16:
            return VoxelType::UInt16;
        default:
            break;
    }
    throw InputError(path, "datatype",
                     "unsupported code " + std::to_string(code) +
                         "; supported: 2 (uint8), 4 (int16), 16 (float32), 512 (uint16)");
}

int16_t datatype_code(VoxelType type) {
    switch (type) {
        case VoxelType::UInt8:
            return kDtUInt8;
        case VoxelType::UInt16:
            return kDtUInt16;
        case VoxelType::Int16:
            return kDtInt16;
        case VoxelType::Float32:
            break;
    }
    return kDtFloat32;
}

template <class T>
void put(std::vector<uint8_t>& buf, size_t off, T v) {
    std::memcpy(buf.data() + off, &v, sizeof(T));
    if (host_endian() == Endian::Big) swap_bytes(buf.data() + off, 1, sizeof(T));
}

}  // namespace

Volume read_nifti(const std::string& path) {
    const uint64_t size = file_size(path);
    const std::vector<uint8_t> prefix = read_file_prefix(path, kWrittenVoxOffset);
    const bool compressed = is_gzip(prefix.data(), prefix.size());
    std::vector<uint8_t> file;  // the whole compressed file, for .nii.gz
    std::vector<uint8_t> header = prefix;
    if (compressed) {
        file = read_file(path);
        header = gunzip_prefix(file, kWrittenVoxOffset, path);
    }
    if (header.size() < kHeaderBytes)
        throw InputError(path, "sizeof_hdr",
                         "the file holds only " + std::to_string(header.size()) +
                             " header bytes, a NIfTI-1 header has 348");

    bool swap;
    if (read_i32(header.data(), false) == 348) {
        swap = false;
    } else if (read_i32(header.data(), true) == 348) {
        swap = true;
    } else {
        const int32_t le = read_i32(header.data(), host_endian() == Endian::Big);
        const int32_t be = read_i32(header.data(), host_endian() == Endian::Little);
        if (le == 540 || be == 540)
            throw InputError(path, "sizeof_hdr", "540 is NIfTI-2, only NIfTI-1 (348) is supported");
        throw InputError(path, "sizeof_hdr",
                         "expected 348 in either byte order, got " + std::to_string(le));
    }
    const Endian endian =
        swap ? (host_endian() == Endian::Little ? Endian::Big : Endian::Little) : host_endian();
    const HeaderView h(header.data(), swap);

    const char* magic = reinterpret_cast<const char*>(header.data() + 344);
    if (std::memcmp(magic, "ni1\0", 4) == 0)
        throw InputError(path, "magic",
                         "'ni1' is a .hdr/.img pair; only single-file NIfTI ('n+1') is supported");
    if (std::memcmp(magic, "n+1\0", 4) != 0)
        throw InputError(path, "magic", "expected 'n+1' (single-file NIfTI-1)");

    int16_t dim[8];
    for (int i = 0; i < 8; ++i) dim[i] = h.i16(40 + 2 * size_t(i));
    if (dim[0] < 3 || dim[0] > 7)
        throw InputError(path, "dim",
                         "dim[0] must be 3 (a 3D volume), got " + std::to_string(dim[0]));
    for (int i = 4; i <= dim[0]; ++i) {
        if (dim[i] != 1)
            throw InputError(path, "dim",
                             "only 3D volumes are supported, but dim[" + std::to_string(i) +
                                 "] is " + std::to_string(dim[i]));
    }
    const VoxelType type = parse_datatype(h.i16(70), path);
    // bitpix (72) is redundant with datatype and is not trusted.
    const Dims dims{dim[1], dim[2], dim[3]};
    const int64_t count = checked_voxel_count(dims, type, path, "dim");
    const uint64_t bytes = uint64_t(count) * voxel_bytes(type);

    // Spacing: |pixdim[1..3]| (the sign belongs to the orientation, not the size). NaN or
    // infinity is an error; 0 means "not recorded" (Analyze-era writers) and is read as 1.
    double axis[3];
    std::vector<VolumeNote> notes;
    for (int a = 0; a < 3; ++a) {
        const float p = h.f32(76 + 4 * size_t(a + 1));
        if (!std::isfinite(p))
            throw InputError(path, "pixdim",
                             "pixdim[" + std::to_string(a + 1) + "] must be a finite number");
        axis[a] = p == 0 ? 1.0 : std::fabs(double(p));
        if (p == 0)
            notes.push_back({"spacing",
                             "pixdim[" + std::to_string(a + 1) + "] is 0 (not recorded): 1 assumed",
                             true});
    }
    const Spacing spacing{axis[0], axis[1], axis[2]};
    check_spacing(spacing, path, "pixdim");

    const float vox_offset_f = h.f32(108);
    if (!std::isfinite(vox_offset_f) || vox_offset_f < float(kHeaderBytes) ||
        vox_offset_f > 1e15f || std::floor(vox_offset_f) != vox_offset_f)
        throw InputError(path, "vox_offset",
                         "needs a whole number >= 348, got " + std::to_string(vox_offset_f));
    const uint64_t vox_offset = uint64_t(vox_offset_f);

    Volume vol;
    if (!compressed) {
        if (vox_offset > size || size - vox_offset < bytes)
            throw InputError(path, "dim",
                             dims_text(dims, type) + " needs " + std::to_string(bytes) +
                                 " bytes after vox_offset " + std::to_string(vox_offset) +
                                 ", but the file has " + std::to_string(size) + " bytes");
        check_memory(bytes, path, "dim");
        vol = Volume(dims, type, spacing);
        read_voxels(path, vox_offset, endian, vol, "dim");
    } else {
        const uint64_t expected = vox_offset + bytes;
        if (!can_inflate_to(file.size(), expected))
            throw InputError(path, "dim",
                             dims_text(dims, type) + " needs " + std::to_string(bytes) +
                                 " bytes, more than " + std::to_string(file.size()) +
                                 " bytes of gzip data can hold");
        check_memory(file.size() + expected + bytes, path, "dim");
        const std::vector<uint8_t> raw =
            gunzip(file.data(), file.size(), size_t(expected), path, "gzip");
        vol = Volume(dims, type, spacing);
        fill_voxels(raw.data() + vox_offset, size_t(bytes), endian, vol, path, "dim");
    }

    // scl_slope 0 means "no scaling" (nifti1.h); a non-finite slope is treated the same.
    const float slope = h.f32(112);
    const float intercept = h.f32(116);
    if (std::isfinite(slope) && slope != 0)
        vol.set_rescale(slope, std::isfinite(intercept) ? double(intercept) : 0.0);

    vol.update_value_range();
    vol.format = "nifti";
    vol.notes = std::move(notes);
    vol.source = path;
    vol.files = {path};
    return vol;
}

void write_nifti(const Volume& vol, const std::string& path) {
    VVIS_CHECK(!vol.empty());
    const Dims& d = vol.dims();
    for (int64_t n : {d.x, d.y, d.z}) {
        if (n > 32767)
            throw InputError(
                path, "dim",
                "NIfTI-1 stores at most 32767 voxels per axis, got " + std::to_string(n));
    }
    std::vector<uint8_t> header(kWrittenVoxOffset, 0);  // the 4 extension bytes stay 0
    put<int32_t>(header, 0, int32_t(kHeaderBytes));
    const int16_t dim[8] = {3, int16_t(d.x), int16_t(d.y), int16_t(d.z), 1, 1, 1, 1};
    for (int i = 0; i < 8; ++i) put<int16_t>(header, 40 + 2 * size_t(i), dim[i]);
    put<int16_t>(header, 70, datatype_code(vol.type()));
    put<int16_t>(header, 72, int16_t(8 * voxel_bytes(vol.type())));
    // pixdim[0] is qfac (1: right-handed); spacing is stored as float32 by the format.
    const Spacing& s = vol.spacing();
    const float pixdim[8] = {1, float(s.x), float(s.y), float(s.z), 0, 0, 0, 0};
    for (int i = 0; i < 8; ++i) put<float>(header, 76 + 4 * size_t(i), pixdim[i]);
    put<float>(header, 108, float(kWrittenVoxOffset));
    put<float>(header, 112, float(vol.rescale_slope()));
    put<float>(header, 116, float(vol.rescale_intercept()));
    header[123] = 0;  // xyzt_units: unknown; vvis does not know the unit of its spacing
    std::memcpy(header.data() + 148, "vvis", 4);  // descrip
    // qform_code 1 with the identity quaternion and zero offset: voxel (i,j,k) lies at
    // (i*sx, j*sy, k*sz), the vvis convention.
    put<int16_t>(header, 252, 1);
    put<int16_t>(header, 254, 0);
    std::memcpy(header.data() + 344, "n+1\0", 4);

    std::vector<uint8_t> scratch;
    const uint8_t* data = little_endian_voxels(vol, scratch);
    if (iends_with(path, ".gz")) {
        std::vector<uint8_t> whole(header);
        whole.insert(whole.end(), data, data + vol.byte_count());
        const std::vector<uint8_t> compressed = gzip(whole.data(), whole.size());
        write_file_atomic(path, [&](std::FILE* f) {
            write_bytes(f, compressed.data(), compressed.size(), path);
        });
    } else {
        write_file_atomic(path, [&](std::FILE* f) {
            write_bytes(f, header.data(), header.size(), path);
            write_bytes(f, data, vol.byte_count(), path);
        });
    }
}

}  // namespace vvis::io
