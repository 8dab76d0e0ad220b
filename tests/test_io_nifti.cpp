// NIfTI-1 reader and writer: the shared sample files (gzip, big endian), bit-exact round
// trips through .nii and .nii.gz, header rules (byte order, 4D with one volume, pixdim,
// scl_slope), and bad input refused with the file and the field named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"
#include "core/volume.h"
#include "test_util.h"

namespace vvis {
namespace {

using test::expect_input_error;
using test::expect_same_voxels;
using test::pattern_volume;
using test::TempDir;
using test::write_binary;

// A hand-made NIfTI-1 header (352 bytes) in either byte order.
struct HeaderSpec {
    bool big_endian = false;
    int32_t sizeof_hdr = 348;
    int16_t dim[8] = {3, 2, 2, 2, 1, 1, 1, 1};
    int16_t datatype = 4;
    float pixdim[4] = {1, 1, 1, 1};
    float vox_offset = 352;
    float slope = 0, intercept = 0;
    const char* magic = "n+1";
};

template <class T>
void put(std::vector<uint8_t>& buf, size_t off, T v, bool big) {
    std::memcpy(buf.data() + off, &v, sizeof(T));
    if (big) io::swap_bytes(buf.data() + off, 1, sizeof(T));  // the test host is little-endian
}

std::vector<uint8_t> make_header(const HeaderSpec& s) {
    std::vector<uint8_t> h(352, 0);
    put<int32_t>(h, 0, s.sizeof_hdr, s.big_endian);
    for (int i = 0; i < 8; ++i) put<int16_t>(h, 40 + 2 * size_t(i), s.dim[i], s.big_endian);
    put<int16_t>(h, 70, s.datatype, s.big_endian);
    for (int i = 0; i < 4; ++i) put<float>(h, 76 + 4 * size_t(i), s.pixdim[i], s.big_endian);
    put<float>(h, 108, s.vox_offset, s.big_endian);
    put<float>(h, 112, s.slope, s.big_endian);
    put<float>(h, 116, s.intercept, s.big_endian);
    std::memcpy(h.data() + 344, s.magic, std::strlen(s.magic) + 1);
    return h;
}

std::string write_nii(const TempDir& dir, const std::string& name, const HeaderSpec& s,
                      const std::vector<uint8_t>& data) {
    std::vector<uint8_t> bytes = make_header(s);
    bytes.insert(bytes.end(), data.begin(), data.end());
    const std::string path = dir.file(name);
    write_binary(path, bytes.data(), bytes.size());
    return path;
}

TEST(NiftiRead, SharedItkT1HeadGzip) {
    const std::string path = test::shared_data("itk_t1_head.nii.gz");
    const Volume v = io::read_nifti(path);
    EXPECT_EQ(v.dims(), (Dims{128, 128, 62}));
    EXPECT_EQ(v.type(), VoxelType::Int16);
    EXPECT_EQ(v.spacing(), (Spacing{2, 2, 3}));
    EXPECT_GE(v.value_min(), 0);  // int16 holding 0..255
    EXPECT_LE(v.value_max(), 255);
    EXPECT_GT(v.value_max(), 100);
    EXPECT_EQ(v.rescale_slope(), 1);
    EXPECT_EQ(v.rescale_intercept(), 0);
    EXPECT_EQ(v.format, "nifti");
    EXPECT_EQ(v.source, path);
}

TEST(NiftiRead, SharedNibabelBigEndian) {
    const std::string path = test::shared_data("nibabel_anatomical_be.nii");
    const Volume v = io::read_nifti(path);
    EXPECT_EQ(v.dims(), (Dims{33, 41, 25}));
    EXPECT_EQ(v.type(), VoxelType::Int16);
    EXPECT_EQ(v.spacing(), (Spacing{2, 2, 2}));
    // Decode the big-endian shorts after vox_offset 352 independently.
    const std::vector<uint8_t> bytes = test::read_binary(path);
    ASSERT_EQ(bytes.size(), 352u + v.byte_count());
    int lo = 32767, hi = -32768;
    const int16_t* p = v.voxels<int16_t>();
    for (int64_t i = 0; i < v.voxel_count(); ++i) {
        const int16_t be = int16_t(uint16_t(bytes[352 + 2 * i]) << 8 | bytes[353 + 2 * i]);
        ASSERT_EQ(p[i], be) << i;
        lo = std::min<int>(lo, be);
        hi = std::max<int>(hi, be);
    }
    EXPECT_EQ(v.value_min(), lo);
    EXPECT_EQ(v.value_max(), hi);
    EXPECT_GT(hi, 255);  // a real byte swap, not single-byte data
}

TEST(NiftiWrite, RoundTripEveryTypePlainAndGzip) {
    TempDir dir;
    for (VoxelType type : test::kAllVoxelTypes) {
        // Spacing exactly representable in float32, which is what NIfTI stores.
        const Volume original = pattern_volume(type, {7, 5, 3}, {0.5, 1.25, 3});
        for (const char* name : {"v.nii", "v.nii.gz"}) {
            SCOPED_TRACE(std::string(voxel_type_name(type)) + " " + name);
            const std::string path = dir.file(std::string(voxel_type_name(type)) + name);
            io::write_nifti(original, path);
            const std::vector<uint8_t> written = test::read_binary(path);
            EXPECT_EQ(io::is_gzip(written.data(), written.size()), std::string(name) == "v.nii.gz");
            const Volume back = io::read_nifti(path);
            expect_same_voxels(original, back);
            EXPECT_EQ(back.spacing(), original.spacing());
            EXPECT_EQ(back.rescale_slope(), 1);
            EXPECT_EQ(back.rescale_intercept(), 0);
        }
    }
}

TEST(NiftiWrite, WritesLittleEndianSingleFileHeader) {
    TempDir dir;
    const Volume v = pattern_volume(VoxelType::Float32);
    const std::string path = dir.file("h.nii");
    io::write_nifti(v, path);
    const std::vector<uint8_t> b = test::read_binary(path);
    ASSERT_EQ(b.size(), 352 + v.byte_count());
    int32_t sizeof_hdr;
    float vox_offset;
    int16_t datatype, bitpix;
    std::memcpy(&sizeof_hdr, b.data(), 4);
    std::memcpy(&datatype, b.data() + 70, 2);
    std::memcpy(&bitpix, b.data() + 72, 2);
    std::memcpy(&vox_offset, b.data() + 108, 4);
    EXPECT_EQ(sizeof_hdr, 348);
    EXPECT_EQ(datatype, 16);
    EXPECT_EQ(bitpix, 32);
    EXPECT_EQ(vox_offset, 352.0f);
    EXPECT_EQ(std::memcmp(b.data() + 344, "n+1\0", 4), 0);
    EXPECT_EQ(std::memcmp(b.data() + 352, v.bytes(), v.byte_count()), 0);
}

TEST(NiftiWrite, RescaleRoundTrips) {
    TempDir dir;
    Volume v = pattern_volume(VoxelType::Int16);
    v.set_rescale(0.5, -1024);
    for (const char* name : {"r.nii", "r.nii.gz"}) {
        io::write_nifti(v, dir.file(name));
        const Volume back = io::read_nifti(dir.file(name));
        EXPECT_EQ(back.rescale_slope(), 0.5) << name;
        EXPECT_EQ(back.rescale_intercept(), -1024) << name;
        expect_same_voxels(v, back);
    }
}

TEST(NiftiWrite, BitsStoredIsNotKept) {
    // NIfTI-1 has no field for the significant bits of uint16 data: they come back as 16.
    TempDir dir;
    Volume v = pattern_volume(VoxelType::UInt16);
    v.set_bits_stored(12);
    io::write_nifti(v, dir.file("b.nii"));
    const Volume back = io::read_nifti(dir.file("b.nii"));
    EXPECT_EQ(back.bits_stored(), 16);
    EXPECT_EQ(std::memcmp(back.bytes(), v.bytes(), v.byte_count()), 0);
}

TEST(NiftiRead, BigEndianFloatAnd4DWithOneVolume) {
    TempDir dir;
    HeaderSpec s;
    s.big_endian = true;
    s.dim[0] = 4;  // 4D with a single time point is a 3D volume
    s.dim[1] = 2;
    s.dim[2] = 1;
    s.dim[3] = 1;
    s.datatype = 16;
    s.pixdim[1] = -0.75f;  // negative: the size is 0.75
    s.pixdim[2] = 0;       // not recorded: 1
    s.pixdim[3] = 2.5f;
    s.slope = 2;
    s.intercept = 10;
    const float values[2] = {-1.5f, 1e-20f};
    std::vector<uint8_t> data(8);
    std::memcpy(data.data(), values, 8);
    io::swap_bytes(data.data(), 2, 4);
    const Volume v = io::read_nifti(write_nii(dir, "be.nii", s, data));
    EXPECT_EQ(v.voxels<float>()[0], -1.5f);
    EXPECT_EQ(v.voxels<float>()[1], 1e-20f);
    EXPECT_EQ(v.spacing(), (Spacing{0.75, 1, 2.5}));
    EXPECT_EQ(v.rescale_slope(), 2);
    EXPECT_EQ(v.rescale_intercept(), 10);
}

TEST(NiftiRead, SlopeZeroMeansNoScaling) {
    TempDir dir;
    HeaderSpec s;
    s.slope = 0;
    s.intercept = 100;  // ignored together with the slope
    const Volume v = io::read_nifti(write_nii(dir, "s.nii", s, std::vector<uint8_t>(16, 1)));
    EXPECT_EQ(v.rescale_slope(), 1);
    EXPECT_EQ(v.rescale_intercept(), 0);
}

TEST(NiftiRead, VoxOffsetBeyondHeaderAndTrailingBytes) {
    TempDir dir;
    HeaderSpec s;
    s.datatype = 2;
    s.vox_offset = 368;  // 16 bytes of extension, then 8 voxels, then unrelated bytes
    std::vector<uint8_t> data(16, 0xee);
    for (uint8_t i = 0; i < 8; ++i) data.push_back(uint8_t(10 + i));
    data.push_back(0xff);
    const Volume v = io::read_nifti(write_nii(dir, "o.nii", s, data));
    EXPECT_EQ(v.voxels<uint8_t>()[0], 10);
    EXPECT_EQ(v.voxels<uint8_t>()[7], 17);
    EXPECT_EQ(v.value_max(), 17);
}

// ---- bad input ----

TEST(NiftiBadInput, TruncatedData) {
    TempDir dir;
    const std::string path = write_nii(dir, "t.nii", HeaderSpec{}, std::vector<uint8_t>(15, 0));
    expect_input_error([&] { io::read_nifti(path); }, path, "dim");
}

TEST(NiftiBadInput, TruncatedGzip) {
    TempDir dir;
    const std::string good = dir.file("good.nii.gz");
    io::write_nifti(pattern_volume(VoxelType::Float32, {16, 16, 16}), good);
    std::vector<uint8_t> bytes = test::read_binary(good);
    bytes.resize(bytes.size() * 2 / 3);
    const std::string path = dir.file("cut.nii.gz");
    write_binary(path, bytes.data(), bytes.size());
    expect_input_error([&] { io::read_nifti(path); }, path, "gzip");
}

TEST(NiftiBadInput, CorruptGzip) {
    TempDir dir;
    const std::string path = dir.file("bad.nii.gz");
    io::write_nifti(pattern_volume(VoxelType::UInt16, {32, 16, 8}), path);
    std::vector<uint8_t> bytes = test::read_binary(path);
    for (size_t i = bytes.size() / 2; i < bytes.size() / 2 + 16; ++i) bytes[i] ^= 0x5a;
    write_binary(path, bytes.data(), bytes.size());
    expect_input_error([&] { io::read_nifti(path); }, path, "gzip");
}

TEST(NiftiBadInput, OverflowingDimsRefusedAtOnce) {
    TempDir dir;
    HeaderSpec s;
    s.dim[1] = s.dim[2] = s.dim[3] = 32767;  // 3.5e13 voxels, beyond the limit
    const std::string path = write_nii(dir, "huge.nii", s, {});
    expect_input_error([&] { io::read_nifti(path); }, path, "dim");
}

TEST(NiftiBadInput, DimsBeyondFileRefusedBeforeAllocating) {
    // 4000^3 uint8 is below the voxel limit but would need 64 GB.
    TempDir dir;
    HeaderSpec s;
    s.datatype = 2;
    s.dim[1] = s.dim[2] = s.dim[3] = 4000;
    const std::string path = write_nii(dir, "big.nii", s, std::vector<uint8_t>(10, 0));
    expect_input_error([&] { io::read_nifti(path); }, path, "dim");
    std::vector<uint8_t> whole = make_header(s);
    whole.resize(whole.size() + 10);
    const std::vector<uint8_t> gz = io::gzip(whole.data(), whole.size());
    const std::string gz_path = dir.file("big.nii.gz");
    write_binary(gz_path, gz.data(), gz.size());
    expect_input_error([&] { io::read_nifti(gz_path); }, gz_path, "dim");
}

TEST(NiftiBadInput, WrongSizeofHdr) {
    TempDir dir;
    HeaderSpec s;
    s.sizeof_hdr = 349;
    const std::string path = write_nii(dir, "w.nii", s, std::vector<uint8_t>(16, 0));
    expect_input_error([&] { io::read_nifti(path); }, path, "sizeof_hdr");
    s.sizeof_hdr = 540;  // NIfTI-2
    const std::string path2 = write_nii(dir, "n2.nii", s, std::vector<uint8_t>(16, 0));
    expect_input_error([&] { io::read_nifti(path2); }, path2, "sizeof_hdr");
    const std::string tiny = dir.file("tiny.nii");
    write_binary(tiny, "abc", 3);
    expect_input_error([&] { io::read_nifti(tiny); }, tiny, "sizeof_hdr");
}

TEST(NiftiBadInput, UnsupportedDatatype) {
    TempDir dir;
    HeaderSpec s;
    s.datatype = 64;  // float64
    const std::string path = write_nii(dir, "d.nii", s, std::vector<uint8_t>(64, 0));
    expect_input_error([&] { io::read_nifti(path); }, path, "datatype");
}

TEST(NiftiBadInput, DimensionNotThree) {
    TempDir dir;
    HeaderSpec s;
    s.dim[0] = 2;
    const std::string path = write_nii(dir, "2d.nii", s, std::vector<uint8_t>(16, 0));
    expect_input_error([&] { io::read_nifti(path); }, path, "dim");
    HeaderSpec t;
    t.dim[0] = 4;
    t.dim[4] = 5;  // five time points
    const std::string path4 = write_nii(dir, "4d.nii", t, std::vector<uint8_t>(80, 0));
    expect_input_error([&] { io::read_nifti(path4); }, path4, "dim");
}

TEST(NiftiBadInput, NanPixdimAndBadVoxOffsetAndMagic) {
    TempDir dir;
    HeaderSpec s;
    s.pixdim[2] = std::nanf("");
    const std::string nan_path = write_nii(dir, "nan.nii", s, std::vector<uint8_t>(16, 0));
    expect_input_error([&] { io::read_nifti(nan_path); }, nan_path, "pixdim");
    HeaderSpec o;
    o.vox_offset = 100;
    const std::string off_path = write_nii(dir, "off.nii", o, std::vector<uint8_t>(16, 0));
    expect_input_error([&] { io::read_nifti(off_path); }, off_path, "vox_offset");
    HeaderSpec m;
    m.magic = "ni1";
    const std::string pair_path = write_nii(dir, "pair.nii", m, std::vector<uint8_t>(16, 0));
    expect_input_error([&] { io::read_nifti(pair_path); }, pair_path, "magic");
}

}  // namespace
}  // namespace vvis
