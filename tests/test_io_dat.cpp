// Erlangen / OpenQVis .dat + raw: the shared and bundled brainsmall volumes, every voxel type
// through write_dat/read_dat bit-exactly, header parsing and bad input.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"
#include "test_util.h"

namespace vvis {
namespace {

using test::expect_input_error;
using test::expect_same_volume;
using test::TempDir;
using test::write_binary;
using test::write_text;

std::string header(const std::string& resolution, const std::string& format,
                   const std::string& extra = "") {
    return "ObjectFileName: v.raw\nResolution: " + resolution + "\nFormat: " + format + "\n" +
           extra;
}

TEST(DatIo, ReadsSharedBrainsmall) {
    const std::string path = test::shared_data("brainsmall.dat");
    const Volume vol = io::read_dat(path);
    EXPECT_EQ(vol.dims(), (Dims{128, 128, 84}));
    EXPECT_EQ(vol.type(), VoxelType::UInt8);
    EXPECT_EQ(vol.spacing(), (Spacing{1, 1, 1}));
    EXPECT_EQ(vol.value_min(), 0);
    EXPECT_EQ(vol.value_max(), 202);
    EXPECT_EQ(vol.format, "dat");
    EXPECT_EQ(vol.source, path);
    // Voxel (x, y, z) is byte z*Y*X + y*X + x of the raw file.
    const std::vector<uint8_t> raw = test::read_binary(test::shared_data("brainsmall.raw"));
    ASSERT_EQ(raw.size(), vol.byte_count());
    for (int64_t z : {0, 41, 83})
        for (int64_t y : {0, 64, 127})
            for (int64_t x : {0, 50, 127})
                EXPECT_EQ(vol.stored_value(vol.index(x, y, z)),
                          raw[size_t(z * 128 * 128 + y * 128 + x)]);
    EXPECT_EQ(std::memcmp(vol.bytes(), raw.data(), raw.size()), 0);
}

TEST(DatIo, BundledBrainsmallMatchesShared) {
    const Volume bundled = io::read_dat(test::source_path("data/brainsmall.dat"));
    const Volume shared = io::read_dat(test::shared_data("brainsmall.dat"));
    expect_same_volume(bundled, shared);
    EXPECT_EQ(bundled.value_max(), 202);
}

TEST(DatIo, RoundTripsEveryTypeBitExactly) {
    const Spacing aniso{0.1, 0.7, 3.3};
    for (VoxelType type : test::kAllVoxelTypes) {
        SCOPED_TRACE(voxel_type_name(type));
        TempDir dir;
        Volume vol = test::edge_value_volume(type, {5, 4, 3}, aniso);
        const std::string path = dir.file("vol.dat");
        io::write_dat(vol, path);
        struct stat st;
        EXPECT_EQ(::stat(dir.file("vol.raw").c_str(), &st), 0);
        EXPECT_EQ(uint64_t(st.st_size), vol.byte_count());
        const Volume back = io::read_dat(path);
        expect_same_volume(vol, back);
        EXPECT_EQ(back.format, "dat");
    }
}

TEST(DatIo, RoundTripsBitsStored) {
    TempDir dir;
    Volume vol({3, 2, 2}, VoxelType::UInt16, {2, 2, 0.5});
    for (size_t i = 0; i < 12; ++i) vol.voxels<uint16_t>()[i] = uint16_t(i * 341);  // <= 3751
    vol.set_bits_stored(12);
    vol.update_value_range();
    io::write_dat(vol, dir.file("ct.dat"));
    const std::vector<uint8_t> text = test::read_binary(dir.file("ct.dat"));
    const std::string header_text(text.begin(), text.end());
    EXPECT_NE(header_text.find("Format: USHORT\n"), std::string::npos) << header_text;
    EXPECT_NE(header_text.find("BitsStored: 12\n"), std::string::npos) << header_text;
    const Volume back = io::read_dat(dir.file("ct.dat"));
    expect_same_volume(vol, back);
    EXPECT_EQ(back.bits_stored(), 12);
}

TEST(DatIo, HeaderKeysCaseInsensitiveWithCommentsAndUnknownKeys) {
    TempDir dir;
    const uint16_t voxels[4] = {1, 4095, 300, 0};
    write_binary(dir.file("v.raw"), voxels, sizeof voxels);
    write_text(dir.file("v.dat"),
               "# a comment line\n"
               "objectfilename: v.raw   # trailing comment\n"
               "RESOLUTION: 2 2 1\n"
               "format: ushort_12\n"
               "Someday: unknown keys are ignored\n"
               "\n"
               "gridtype: equidistant\n");
    const Volume vol = io::read_dat(dir.file("v.dat"));
    EXPECT_EQ(vol.dims(), (Dims{2, 2, 1}));
    EXPECT_EQ(vol.type(), VoxelType::UInt16);
    EXPECT_EQ(vol.bits_stored(), 12);
    EXPECT_EQ(vol.spacing(), (Spacing{1, 1, 1}));  // SliceThickness defaults to 1 1 1
    EXPECT_EQ(vol.stored_value(1), 4095);
    EXPECT_FLOAT_EQ(vol.density(1), 1.0f);  // 12 bits: 4095 is full density
}

TEST(DatIo, BigEndianAndBitsStoredKey) {
    TempDir dir;
    const uint8_t bytes[4] = {0x01, 0x02, 0x0f, 0xff};  // big-endian 0x0102, 0x0fff
    write_binary(dir.file("v.raw"), bytes, sizeof bytes);
    write_text(dir.file("v.dat"), header("2 1 1", "USHORT",
                                         "ByteOrder: BIG_ENDIAN\n"
                                         "BitsStored: 12\n"
                                         "SliceThickness: 0.5 0.25 2\n"));
    const Volume vol = io::read_dat(dir.file("v.dat"));
    EXPECT_EQ(vol.voxels<uint16_t>()[0], 0x0102);
    EXPECT_EQ(vol.voxels<uint16_t>()[1], 0x0fff);
    EXPECT_EQ(vol.bits_stored(), 12);
    EXPECT_EQ(vol.spacing(), (Spacing{0.5, 0.25, 2}));
}

TEST(DatIo, ObjectFileNameIsRelativeToTheHeaderFolder) {
    TempDir dir;
    ASSERT_EQ(::mkdir(dir.file("data").c_str(), 0755), 0);
    const uint8_t voxels[2] = {7, 9};
    write_binary(dir.file("data/v.raw"), voxels, 2);
    write_text(dir.file("v.dat"), "ObjectFileName: data/v.raw\nResolution: 2 1 1\n");
    const Volume vol = io::read_dat(dir.file("v.dat"));
    EXPECT_EQ(vol.stored_value(1), 9);
    EXPECT_EQ(vol.type(), VoxelType::UInt8);  // Format defaults to UCHAR
}

TEST(DatIo, LongerRawFileIsAccepted) {
    TempDir dir;
    const uint8_t voxels[5] = {1, 2, 3, 4, 5};
    write_binary(dir.file("v.raw"), voxels, 5);
    write_text(dir.file("v.dat"), header("2 2 1", "UCHAR"));
    const Volume vol = io::read_dat(dir.file("v.dat"));
    EXPECT_EQ(vol.byte_count(), 4u);
    EXPECT_EQ(vol.value_max(), 4);
}

class DatBadInput : public ::testing::Test {
  protected:
    void SetUp() override {
        const std::vector<uint8_t> voxels(64, 3);
        write_binary(dir.file("v.raw"), voxels.data(), voxels.size());
    }
    void expect_error(const std::string& text, const std::string& field) {
        write_text(path(), text);
        expect_input_error([&] { io::read_dat(path()); }, "v.dat", field);
    }
    std::string path() const { return dir.file("v.dat"); }
    TempDir dir;
};

TEST_F(DatBadInput, MissingRawFile) {
    write_text(path(), "ObjectFileName: nothere.raw\nResolution: 4 4 4\n");
    try {
        io::read_dat(path());
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.field(), "ObjectFileName");
        EXPECT_NE(std::string(e.what()).find("nothere.raw"), std::string::npos) << e.what();
    }
}

TEST_F(DatBadInput, TruncatedRaw) {
    expect_error(header("4 4 5", "UCHAR"), "ObjectFileName");  // 80 bytes, file has 64
}

TEST_F(DatBadInput, TruncatedRawOfWiderType) {
    expect_error(header("4 4 4", "USHORT"), "ObjectFileName");  // 128 bytes needed
}

TEST_F(DatBadInput, ResolutionWithTwoNumbers) {
    expect_error(header("256 256", "UCHAR"), "Resolution");
}

TEST_F(DatBadInput, ResolutionZero) {
    expect_error(header("4 0 4", "UCHAR"), "Resolution");
}

TEST_F(DatBadInput, ResolutionNegative) {
    expect_error(header("4 -4 4", "UCHAR"), "Resolution");
}

TEST_F(DatBadInput, ResolutionNotANumber) {
    expect_error(header("4 4 four", "UCHAR"), "Resolution");
}

TEST_F(DatBadInput, ResolutionProductOverflowRefusedBeforeAllocating) {
    expect_error(header("4000000000 4000000000 4000000000", "UCHAR"), "Resolution");
}

TEST_F(DatBadInput, ResolutionHugeButFileSmall) {
    // 2^35 voxels pass the voxel limit; the raw file size refuses them before allocating.
    expect_error(header("32768 32768 32", "UCHAR"), "ObjectFileName");
}

TEST_F(DatBadInput, UnknownFormat) {
    expect_error(header("4 4 4", "DOUBLE"), "Format");
}

TEST_F(DatBadInput, RawPathIsADirectory) {
    ASSERT_EQ(::mkdir(dir.file("sub").c_str(), 0755), 0);
    expect_error("ObjectFileName: sub\nResolution: 4 4 4\n", "ObjectFileName");
}

TEST_F(DatBadInput, MissingObjectFileName) {
    expect_error("Resolution: 4 4 4\n", "ObjectFileName");
}

TEST_F(DatBadInput, MissingResolution) {
    expect_error("ObjectFileName: v.raw\n", "Resolution");
}

TEST_F(DatBadInput, SliceThicknessZero) {
    expect_error(header("4 4 4", "UCHAR", "SliceThickness: 1 0 1\n"), "SliceThickness");
}

TEST_F(DatBadInput, SliceThicknessTwoNumbers) {
    expect_error(header("4 4 4", "UCHAR", "SliceThickness: 1 1\n"), "SliceThickness");
}

TEST_F(DatBadInput, SliceThicknessNan) {
    expect_error(header("4 4 4", "UCHAR", "SliceThickness: 1 nan 1\n"), "SliceThickness");
}

TEST_F(DatBadInput, GridTypeOtherThanEquidistant) {
    expect_error(header("4 4 4", "UCHAR", "GridType: RECTILINEAR\n"), "GridType");
}

TEST_F(DatBadInput, UnknownByteOrder) {
    expect_error(header("4 4 2", "USHORT", "ByteOrder: middle\n"), "ByteOrder");
}

TEST_F(DatBadInput, BitsStoredOutOfRange) {
    expect_error(header("4 4 2", "USHORT", "BitsStored: 17\n"), "BitsStored");
}

TEST_F(DatBadInput, BitsStoredOnFloat) {
    expect_error(header("4 2 2", "FLOAT", "BitsStored: 12\n"), "BitsStored");
}

TEST_F(DatBadInput, LineWithoutColon) {
    expect_error(header("4 4 4", "UCHAR", "garbage\n"), "line 4");
}

TEST_F(DatBadInput, DuplicateKey) {
    expect_error(header("4 4 4", "UCHAR", "Resolution: 2 2 2\n"), "Resolution");
}

TEST_F(DatBadInput, BinaryFileAsHeader) {
    const uint8_t junk[8] = {0, 1, 2, 3, 0, 0, 0, 9};
    write_binary(path(), junk, sizeof junk);
    expect_input_error([&] { io::read_dat(path()); }, "v.dat", "header");
}

TEST_F(DatBadInput, HeaderDoesNotExist) {
    expect_input_error([&] { io::read_dat(dir.file("none.dat")); }, "none.dat", "path");
}

TEST(DatIo, WriterRefusesRawAsHeaderName) {
    TempDir dir;
    const Volume vol = test::edge_value_volume(VoxelType::UInt8, {2, 2, 2}, {});
    expect_input_error([&] { io::write_dat(vol, dir.file("v.raw")); }, "v.raw", "path");
}

}  // namespace
}  // namespace vvis
