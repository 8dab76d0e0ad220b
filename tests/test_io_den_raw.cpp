// VolPack .den (header layout, both byte orders, round trip, bad headers) and headerless raw
// with a "WxHxD:type[:endian]" description (every type, both byte orders, exact sizes).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstring>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"
#include "test_util.h"

namespace vvis {
namespace {

using test::expect_input_error;
using test::expect_same_voxels;
using test::TempDir;
using test::write_binary;

uint16_t le16(const std::vector<uint8_t>& b, size_t at) {
    return uint16_t(b[at] | b[at + 1] << 8);
}

// ---- .den ----

TEST(DenIo, HeaderLayout) {
    TempDir dir;
    const Volume vol = test::edge_value_volume(VoxelType::UInt8, {5, 4, 3});
    io::write_den(vol, dir.file("v.den"));
    const std::vector<uint8_t> b = io::read_file(dir.file("v.den"));
    ASSERT_EQ(b.size(), 62u + 60u);
    EXPECT_EQ(le16(b, 0), 1);  // map_version, the magic
    // orig, extr and map blocks: min 0 0 0, max dims-1, len dims.
    for (size_t block = 0; block < 3; ++block) {
        const size_t base = 2 + block * 18;
        const uint16_t expected[9] = {0, 0, 0, 4, 3, 2, 5, 4, 3};
        for (size_t i = 0; i < 9; ++i) EXPECT_EQ(le16(b, base + 2 * i), expected[i]) << block;
    }
    EXPECT_EQ(le16(b, 50), 5);  // map_len: shorts 24..26 after the magic
    EXPECT_EQ(le16(b, 52), 4);
    EXPECT_EQ(le16(b, 54), 3);
    EXPECT_EQ(le16(b, 56), 0);  // map_warps
    EXPECT_EQ(uint32_t(b[58] | b[59] << 8 | b[60] << 16 | uint32_t(b[61]) << 24), 60u);
    EXPECT_EQ(std::memcmp(b.data() + 62, vol.bytes(), 60), 0);
}

TEST(DenIo, RoundTripsUint8BitExactly) {
    TempDir dir;
    Volume vol = test::edge_value_volume(VoxelType::UInt8, {7, 3, 2});
    vol.set_spacing({0.5, 2, 3});  // .den stores no spacing
    io::write_den(vol, dir.file("v.den"));
    const Volume back = io::read_den(dir.file("v.den"));
    expect_same_voxels(vol, back);
    EXPECT_EQ(back.spacing(), (Spacing{1, 1, 1}));
    EXPECT_EQ(back.format, "den");
    EXPECT_EQ(back.source, dir.file("v.den"));
    EXPECT_EQ(back.value_max(), 255);
}

TEST(DenIo, ReadsBigEndianHeaderByItsMagic) {
    TempDir dir;
    const Volume vol = test::edge_value_volume(VoxelType::UInt8, {3, 2, 2});
    io::write_den(vol, dir.file("le.den"));
    std::vector<uint8_t> b = io::read_file(dir.file("le.den"));
    io::swap_bytes(b.data(), 29, 2);      // 29 shorts
    io::swap_bytes(b.data() + 58, 1, 4);  // map_length
    write_binary(dir.file("be.den"), b.data(), b.size());
    EXPECT_EQ(b[0], 0);
    EXPECT_EQ(b[1], 1);
    expect_same_voxels(vol, io::read_den(dir.file("be.den")));
}

TEST(DenIo, VolPackBrainsmallWhenInstalled) {
    const std::string path = "/usr/share/doc/libvolpack1-dev/examples/brainsmall.den";
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) GTEST_SKIP() << "libvolpack1-dev examples not installed";
    const Volume den = io::read_den(path);
    EXPECT_EQ(den.dims(), (Dims{128, 128, 84}));
    EXPECT_EQ(den.value_max(), 202);
    expect_same_voxels(den, io::read_dat(test::shared_data("brainsmall.dat")));
}

class DenBadInput : public ::testing::Test {
  protected:
    void SetUp() override {
        io::write_den(test::edge_value_volume(VoxelType::UInt8, {4, 3, 2}), path());
        bytes = io::read_file(path());
    }
    void expect_error(const std::string& field) {
        write_binary(path(), bytes.data(), bytes.size());
        expect_input_error([&] { io::read_den(path()); }, "bad.den", field);
    }
    void put16(size_t at, uint16_t v) {
        bytes[at] = uint8_t(v & 0xff);
        bytes[at + 1] = uint8_t(v >> 8);
    }
    std::string path() const { return dir.file("bad.den"); }
    TempDir dir;
    std::vector<uint8_t> bytes;
};

TEST_F(DenBadInput, ShorterThanHeader) {
    bytes.resize(40);
    expect_error("header");
}

TEST_F(DenBadInput, WrongMagic) {
    put16(0, 0x4f4f);
    expect_error("map_version");
}

TEST_F(DenBadInput, MapLengthDisagreesWithDims) {
    bytes[58] = 25;
    expect_error("map_length");
}

TEST_F(DenBadInput, TruncatedData) {
    bytes.resize(62 + 23);
    expect_error("map_length");
}

TEST_F(DenBadInput, ZeroDim) {
    put16(52, 0);
    expect_error("map_len");
}

TEST_F(DenBadInput, NegativeDim) {
    put16(54, 0xffff);  // -1 as a short
    expect_error("map_len");
}

TEST_F(DenBadInput, HugeDimsRefusedBeforeAllocating) {
    put16(50, 32767);
    put16(52, 32767);
    put16(54, 32767);
    bytes[58] = 0xff;  // 32767^3 overflows the int map_length; refused either way
    bytes[59] = 0xff;
    bytes[60] = 0xff;
    bytes[61] = 0x7f;
    expect_error("map_len");  // 32767^3 > 2^36 voxels
}

TEST_F(DenBadInput, LyingLengthRefusedBeforeAllocating) {
    put16(50, 1024);
    put16(52, 1024);
    put16(54, 512);  // 2^29 voxels, consistent map_length, but only 24 bytes in the file
    bytes[58] = 0;
    bytes[59] = 0;
    bytes[60] = 0;
    bytes[61] = 0x20;
    expect_error("map_length");
}

TEST(DenIo, WriterRefusesOtherTypes) {
    TempDir dir;
    expect_input_error(
        [&] {
            io::write_den(Volume({2, 2, 2}, VoxelType::UInt16), dir.file("w.den"));
        },
        "w.den", "type");
}

TEST(DenIo, WriterRefusesDimsBeyondShort) {
    TempDir dir;
    expect_input_error(
        [&] {
            io::write_den(Volume({40000, 1, 1}, VoxelType::UInt8), dir.file("w.den"));
        },
        "w.den", "map_len");
}

// ---- raw ----

TEST(RawIo, RoundTripsEveryTypeBitExactly) {
    for (VoxelType type : test::kAllVoxelTypes) {
        SCOPED_TRACE(voxel_type_name(type));
        TempDir dir;
        const Volume vol = test::edge_value_volume(type, {5, 4, 3});
        io::write_raw(vol, dir.file("v.raw"));
        EXPECT_EQ(io::file_size(dir.file("v.raw")), vol.byte_count());
        const Volume back =
            io::read_raw(dir.file("v.raw"), std::string("5x4x3:") + voxel_type_name(type));
        expect_same_voxels(vol, back);
        const Volume little = io::read_raw(
            dir.file("v.raw"), std::string("5x4x3:") + voxel_type_name(type) + ":little");
        expect_same_voxels(vol, little);
        EXPECT_EQ(back.format, "raw");
        EXPECT_EQ(back.spacing(), (Spacing{1, 1, 1}));
    }
}

TEST(RawIo, ReadsBigEndian) {
    TempDir dir;
    const uint8_t bytes[8] = {0x12, 0x34, 0xff, 0xfe, 0x00, 0x01, 0x80, 0x00};
    write_binary(dir.file("b.raw"), bytes, sizeof bytes);
    const Volume u = io::read_raw(dir.file("b.raw"), "2x2x1:uint16:big");
    EXPECT_EQ(u.voxels<uint16_t>()[0], 0x1234);
    EXPECT_EQ(u.voxels<uint16_t>()[1], 0xfffe);
    const Volume s = io::read_raw(dir.file("b.raw"), "4x1x1:int16:big");
    EXPECT_EQ(s.voxels<int16_t>()[1], -2);
    EXPECT_EQ(s.voxels<int16_t>()[3], -32768);
    const Volume f = io::read_raw(dir.file("b.raw"), "1x2x1:float32:big");
    uint32_t bits;
    std::memcpy(&bits, f.voxels<float>(), 4);
    EXPECT_EQ(bits, 0x1234fffeu);
}

TEST(RawIo, VoxelOrderIsXFastest) {
    TempDir dir;
    const uint8_t bytes[12] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
    write_binary(dir.file("o.raw"), bytes, sizeof bytes);
    const Volume vol = io::read_raw(dir.file("o.raw"), "3x2x2:uint8");
    EXPECT_EQ(vol.stored_value(vol.index(2, 0, 0)), 2);
    EXPECT_EQ(vol.stored_value(vol.index(0, 1, 0)), 3);
    EXPECT_EQ(vol.stored_value(vol.index(1, 1, 1)), 10);
}

class RawBadInput : public ::testing::Test {
  protected:
    void SetUp() override {
        const std::vector<uint8_t> bytes(64, 7);
        write_binary(path(), bytes.data(), bytes.size());
    }
    void expect_error(const std::string& description) {
        SCOPED_TRACE(description);
        expect_input_error([&] { io::read_raw(path(), description); }, "bad.raw", "description");
    }
    std::string path() const { return dir.file("bad.raw"); }
    TempDir dir;
};

TEST_F(RawBadInput, FileLargerThanDescription) {
    expect_error("4x4x3:uint8");
}
TEST_F(RawBadInput, FileSmallerThanDescription) {
    expect_error("4x4x5:uint8");
}
TEST_F(RawBadInput, WrongTypeWidth) {
    expect_error("4x4x4:uint16");
}
TEST_F(RawBadInput, TwoDims) {
    expect_error("8x8:uint8");
}
TEST_F(RawBadInput, NoType) {
    expect_error("4x4x4");
}
TEST_F(RawBadInput, UnknownType) {
    expect_error("4x4x4:int32");
}
TEST_F(RawBadInput, UnknownEndian) {
    expect_error("4x4x4:uint8:middle");
}
TEST_F(RawBadInput, FourParts) {
    expect_error("4x4x4:uint8:little:extra");
}
TEST_F(RawBadInput, ZeroDim) {
    expect_error("0x4x4:uint8");
}
TEST_F(RawBadInput, NegativeDim) {
    expect_error("4x-4x4:uint8");
}
TEST_F(RawBadInput, NotANumber) {
    expect_error("4xfourx4:uint8");
}
TEST_F(RawBadInput, ProductOverflow) {
    expect_error("4000000000x4000000000x4000000000:uint8");
}

TEST_F(RawBadInput, MissingFile) {
    expect_input_error([&] { io::read_raw(dir.file("none.raw"), "4x4x4:uint8"); }, "none.raw",
                       "path");
}

TEST_F(RawBadInput, Directory) {
    expect_input_error([&] { io::read_raw(dir.path(), "4x4x4:uint8"); }, dir.path(), "path");
}

}  // namespace
}  // namespace vvis
