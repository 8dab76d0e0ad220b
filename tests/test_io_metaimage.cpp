// MetaImage reader and writer: the shared .mhd sample, bit-exact round trips through .mhd
// and .mha, header features (LOCAL data, big endian, HeaderSize, zlib compression), and bad
// input refused with the file and the field named.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"
#include "core/volume.h"
#include "test_util.h"

namespace vvis {
namespace {

using test::expect_input_error;
using test::expect_same_volume;
using test::pattern_volume;
using test::TempDir;
using test::write_binary;
using test::write_text;

std::string header(const std::string& fields, const std::string& data_file) {
    return "ObjectType = Image\nNDims = 3\n" + fields + "ElementDataFile = " + data_file + "\n";
}

TEST(MetaImageRead, SharedDipyAnisoBrain) {
    const std::string path = test::shared_data("dipy_aniso_brain.mhd");
    const Volume v = io::read_metaimage(path);
    EXPECT_EQ(v.dims(), (Dims{58, 58, 24}));
    EXPECT_EQ(v.type(), VoxelType::UInt16);
    EXPECT_EQ(v.spacing(), (Spacing{4, 4, 5}));
    EXPECT_EQ(v.format, "metaimage");
    EXPECT_EQ(v.source, path);
    const std::vector<uint8_t> raw = test::read_binary(test::shared_data("dipy_aniso_brain.raw"));
    ASSERT_EQ(raw.size(), v.byte_count());
    EXPECT_EQ(std::memcmp(raw.data(), v.bytes(), raw.size()), 0);  // little-endian host
    const uint16_t* p = v.voxels<uint16_t>();
    const auto [lo, hi] = std::minmax_element(p, p + v.voxel_count());
    EXPECT_EQ(v.value_min(), *lo);
    EXPECT_EQ(v.value_max(), *hi);
    EXPECT_GT(v.value_max(), 255);
}

TEST(MetaImageWrite, RoundTripEveryTypeMhdAndMha) {
    TempDir dir;
    for (VoxelType type : test::kAllVoxelTypes) {
        const Volume original = pattern_volume(type, {7, 5, 3}, {0.1, 1.0 / 3.0, 5});
        for (const char* ext : {".mhd", ".mha"}) {
            SCOPED_TRACE(std::string(voxel_type_name(type)) + ext);
            const std::string path = dir.file(std::string(voxel_type_name(type)) + ext);
            io::write_metaimage(original, path);
            const Volume back = io::read_metaimage(path);
            expect_same_volume(original, back);
        }
    }
}

TEST(MetaImageWrite, MhdWritesStemRawAndMhaIsOneFile) {
    TempDir dir;
    const Volume v = pattern_volume(VoxelType::Int16);
    io::write_metaimage(v, dir.file("brain.mhd"));
    const std::vector<uint8_t> raw = test::read_binary(dir.file("brain.raw"));
    ASSERT_EQ(raw.size(), v.byte_count());
    EXPECT_EQ(std::memcmp(raw.data(), v.bytes(), raw.size()), 0);
    const std::vector<uint8_t> h = test::read_binary(dir.file("brain.mhd"));
    const std::string text(h.begin(), h.end());
    EXPECT_NE(text.find("ElementDataFile = brain.raw\n"), std::string::npos);
    EXPECT_NE(text.find("ElementType = MET_SHORT\n"), std::string::npos);
    EXPECT_NE(text.find("BinaryDataByteOrderMSB = False\n"), std::string::npos);

    io::write_metaimage(v, dir.file("one.mha"));
    const std::vector<uint8_t> mha = test::read_binary(dir.file("one.mha"));
    const std::string local = "ElementDataFile = LOCAL\n";
    const std::string mtext(mha.begin(), mha.end());
    const size_t at = mtext.find(local);
    ASSERT_NE(at, std::string::npos);
    EXPECT_EQ(mha.size(), at + local.size() + v.byte_count());
    EXPECT_FALSE(std::ifstream(dir.file("one.raw")).good());
}

TEST(MetaImageWrite, BitsStoredIsNotKept) {
    TempDir dir;
    Volume v = pattern_volume(VoxelType::UInt16);
    v.set_bits_stored(12);
    io::write_metaimage(v, dir.file("b.mha"));
    const Volume back = io::read_metaimage(dir.file("b.mha"));
    EXPECT_EQ(back.bits_stored(), 16);  // MetaImage has no field for it
    EXPECT_EQ(std::memcmp(back.bytes(), v.bytes(), v.byte_count()), 0);
}

TEST(MetaImageRead, LocalBigEndianElementSize) {
    TempDir dir;
    const int16_t values[4] = {-300, 0, 1, 32767};
    std::string text = header(
        "DimSize = 2 2 1\nElementType = MET_SHORT\nElementSize = 0.5 2 7\n"
        "ElementByteOrderMSB = True\n",
        "LOCAL");
    for (int16_t v : values) {
        text += char(uint16_t(v) >> 8);
        text += char(uint16_t(v) & 0xff);
    }
    write_binary(dir.file("be.mha"), text.data(), text.size());
    const Volume v = io::read_metaimage(dir.file("be.mha"));
    for (int i = 0; i < 4; ++i) EXPECT_EQ(v.voxels<int16_t>()[i], values[i]);
    EXPECT_EQ(v.spacing(), (Spacing{0.5, 2, 7}));
}

TEST(MetaImageRead, HeaderSizeSkipAndMinusOne) {
    TempDir dir;
    const std::string data = "HEADERxxABCDEFGH";
    write_binary(dir.file("d.raw"), data.data(), data.size());
    write_text(dir.file("skip.mhd"),
               header("DimSize = 2 1 1\nElementType = MET_UCHAR\nHeaderSize = 6\n", "d.raw"));
    const Volume skip = io::read_metaimage(dir.file("skip.mhd"));
    EXPECT_EQ(skip.voxels<uint8_t>()[0], 'x');
    write_text(dir.file("end.mhd"),
               header("DimSize = 2 2 1\nElementType = MET_UCHAR\nHeaderSize = -1\n", "d.raw"));
    const Volume end = io::read_metaimage(dir.file("end.mhd"));
    EXPECT_EQ(end.voxels<uint8_t>()[0], 'E');
    EXPECT_EQ(end.voxels<uint8_t>()[3], 'H');
    EXPECT_EQ(end.spacing(), (Spacing{1, 1, 1}));
}

TEST(MetaImageRead, ZlibCompressedWithCompressedDataSize) {
    TempDir dir;
    const Volume v = pattern_volume(VoxelType::Float32, {6, 5, 4});
    uLongf size = compressBound(uLong(v.byte_count()));
    std::vector<uint8_t> z(size);
    ASSERT_EQ(compress(z.data(), &size, v.bytes(), uLong(v.byte_count())), Z_OK);
    z.resize(size);
    write_binary(dir.file("v.zraw"), z.data(), z.size());
    write_text(dir.file("z.mhd"),
               header("DimSize = 6 5 4\nElementType = MET_FLOAT\nElementSpacing = 0.5 1.25 3\n"
                      "CompressedData = True\nCompressedDataSize = " +
                          std::to_string(z.size()) + "\n",
                      "v.zraw"));
    expect_same_volume(v, io::read_metaimage(dir.file("z.mhd")));
    // The same stream attached to a .mha, without CompressedDataSize.
    std::string text = header(
        "DimSize = 6 5 4\nElementType = MET_FLOAT\n"
        "ElementSpacing = 0.5 1.25 3\nCompressedData = True\n",
        "LOCAL");
    text.append(z.begin(), z.end());
    write_binary(dir.file("z.mha"), text.data(), text.size());
    expect_same_volume(v, io::read_metaimage(dir.file("z.mha")));
}

// ---- bad input ----

TEST(MetaImageBadInput, TruncatedData) {
    TempDir dir;
    write_text(dir.file("d.raw"), std::string(99, 'x'));
    const std::string path = dir.file("t.mhd");
    write_text(path, header("DimSize = 10 10 1\nElementType = MET_UCHAR\n", "d.raw"));
    expect_input_error([&] { io::read_metaimage(path); }, path, "DimSize");
    const std::string local = dir.file("t.mha");
    write_text(local, header("DimSize = 10 10 1\nElementType = MET_SHORT\n", "LOCAL") +
                          std::string(199, 'x'));
    expect_input_error([&] { io::read_metaimage(local); }, local, "DimSize");
}

TEST(MetaImageBadInput, OverflowingDimsRefusedAtOnce) {
    TempDir dir;
    const std::string path = dir.file("huge.mha");
    write_text(path, header("DimSize = 100000 100000 100000\nElementType = MET_FLOAT\n", "LOCAL"));
    expect_input_error([&] { io::read_metaimage(path); }, path, "DimSize");
}

TEST(MetaImageBadInput, DimsBeyondFileRefusedBeforeAllocating) {
    TempDir dir;
    const std::string path = dir.file("big.mha");
    write_text(path,
               header("DimSize = 4096 4096 4095\nElementType = MET_UCHAR\n", "LOCAL") + "tiny");
    expect_input_error([&] { io::read_metaimage(path); }, path, "DimSize");
    const std::string zpath = dir.file("bigz.mha");
    write_text(zpath, header("DimSize = 4096 4096 4095\nElementType = MET_UCHAR\n"
                             "CompressedData = True\n",
                             "LOCAL") +
                          "tiny");
    expect_input_error([&] { io::read_metaimage(zpath); }, zpath, "DimSize");
}

TEST(MetaImageBadInput, UnknownElementType) {
    TempDir dir;
    const std::string path = dir.file("d.mha");
    write_text(path, header("DimSize = 1 1 1\nElementType = MET_DOUBLE\n", "LOCAL") +
                         std::string(8, '\0'));
    expect_input_error([&] { io::read_metaimage(path); }, path, "ElementType");
}

TEST(MetaImageBadInput, CorruptCompressedData) {
    TempDir dir;
    const Volume v = pattern_volume(VoxelType::UInt16, {32, 16, 8});
    uLongf size = compressBound(uLong(v.byte_count()));
    std::vector<uint8_t> z(size);
    ASSERT_EQ(compress(z.data(), &size, v.bytes(), uLong(v.byte_count())), Z_OK);
    z.resize(size);
    for (size_t i = z.size() / 2; i < z.size() / 2 + 16; ++i) z[i] ^= 0x5a;
    std::string text = header(
        "DimSize = 32 16 8\nElementType = MET_USHORT\n"
        "CompressedData = True\n",
        "LOCAL");
    text.append(z.begin(), z.end());
    const std::string path = dir.file("bad.mha");
    write_binary(path, text.data(), text.size());
    expect_input_error([&] { io::read_metaimage(path); }, path, "CompressedData");
}

TEST(MetaImageBadInput, MissingDataFile) {
    TempDir dir;
    const std::string path = dir.file("lost.mhd");
    write_text(path, header("DimSize = 2 2 2\nElementType = MET_UCHAR\n", "lost.raw"));
    expect_input_error([&] { io::read_metaimage(path); }, path, "ElementDataFile");
}

TEST(MetaImageBadInput, MissingElementDataFileAndListAndPattern) {
    TempDir dir;
    const std::string none = dir.file("none.mhd");
    write_text(none, "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n");
    expect_input_error([&] { io::read_metaimage(none); }, none, "ElementDataFile");
    const std::string list = dir.file("list.mhd");
    write_text(list, header("DimSize = 2 2 2\nElementType = MET_UCHAR\n", "LIST") + "a.raw\n");
    expect_input_error([&] { io::read_metaimage(list); }, list, "ElementDataFile");
    const std::string pattern = dir.file("pattern.mhd");
    write_text(pattern, header("DimSize = 2 2 2\nElementType = MET_UCHAR\n", "s%03d.raw 1 2 1"));
    expect_input_error([&] { io::read_metaimage(pattern); }, pattern, "ElementDataFile");
}

TEST(MetaImageBadInput, DimensionNotThree) {
    TempDir dir;
    const std::string path = dir.file("2d.mha");
    write_text(path,
               "NDims = 2\nDimSize = 2 2\nElementType = MET_UCHAR\n"
               "ElementDataFile = LOCAL\nabcd");
    expect_input_error([&] { io::read_metaimage(path); }, path, "NDims");
}

TEST(MetaImageBadInput, BadValues) {
    TempDir dir;
    const std::string spacing = dir.file("sp.mha");
    write_text(spacing, header("DimSize = 1 1 1\nElementType = MET_UCHAR\n"
                               "ElementSpacing = 1 0 1\n",
                               "LOCAL") +
                            "a");
    expect_input_error([&] { io::read_metaimage(spacing); }, spacing, "ElementSpacing");
    const std::string order = dir.file("bo.mha");
    write_text(order, header("DimSize = 1 1 1\nElementType = MET_SHORT\n"
                             "BinaryDataByteOrderMSB = maybe\n",
                             "LOCAL") +
                          "ab");
    expect_input_error([&] { io::read_metaimage(order); }, order, "BinaryDataByteOrderMSB");
    const std::string channels = dir.file("ch.mha");
    write_text(channels, header("DimSize = 1 1 1\nElementType = MET_UCHAR\n"
                                "ElementNumberOfChannels = 3\n",
                                "LOCAL") +
                             "abc");
    expect_input_error([&] { io::read_metaimage(channels); }, channels, "ElementNumberOfChannels");
}

}  // namespace
}  // namespace vvis
