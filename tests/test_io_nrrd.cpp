// NRRD reader and writer: the shared sample files, bit-exact round trips through every
// writer variant, header features (space directions, byte/line skip, big endian), and bad
// input that must be refused with the file and the field named.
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
using test::expect_same_volume;
using test::pattern_volume;
using test::TempDir;
using test::write_binary;
using test::write_text;

TEST(NrrdRead, SharedNutDetachedRaw) {
    const std::string path = test::shared_data("nut.nhdr");
    const Volume v = io::read_nrrd(path);
    EXPECT_EQ(v.dims(), (Dims{68, 41, 59}));
    EXPECT_EQ(v.type(), VoxelType::UInt8);
    EXPECT_EQ(v.spacing(), (Spacing{1, 1, 1}));
    EXPECT_EQ(v.format, "nrrd");
    EXPECT_EQ(v.source, path);
    // The voxels are exactly the bytes of nut.raw.
    const std::vector<uint8_t> raw = test::read_binary(test::shared_data("nut.raw"));
    ASSERT_EQ(raw.size(), v.byte_count());
    EXPECT_EQ(std::memcmp(raw.data(), v.bytes(), raw.size()), 0);
    const auto [lo, hi] = std::minmax_element(raw.begin(), raw.end());
    EXPECT_EQ(v.value_min(), *lo);
    EXPECT_EQ(v.value_max(), *hi);
    EXPECT_GT(v.value_max(), v.value_min());
}

TEST(NrrdRead, SharedH2OAttachedGzipFloat) {
    const Volume v = io::read_nrrd(test::shared_data("h2o_density_response.nrrd"));
    EXPECT_EQ(v.dims(), (Dims{64, 64, 64}));
    EXPECT_EQ(v.type(), VoxelType::Float32);
    // The header says "spacings: 0.165368 ..." (the data README rounds it to 0.165).
    EXPECT_EQ(v.spacing(), (Spacing{0.165368, 0.165368, 0.165368}));
    EXPECT_NEAR(v.value_min(), -0.21056, 1e-5);
    EXPECT_NEAR(v.value_max(), 0.21261, 1e-5);
    EXPECT_EQ(v.nan_count(), 0);
    // Very sparse: about 98.5 % of the voxels are below 1 % of the largest magnitude.
    const float* p = v.voxels<float>();
    int64_t small = 0;
    for (int64_t i = 0; i < v.voxel_count(); ++i) small += std::fabs(p[i]) < 0.0021261f;
    EXPECT_NEAR(double(small) / double(v.voxel_count()), 0.985, 0.002);
    EXPECT_FLOAT_EQ(p[0], 1.7422e-05f);
    EXPECT_FLOAT_EQ(p[v.index(32, 32, 32)], 0.01487f);
}

TEST(NrrdWrite, RoundTripEveryTypeAndVariant) {
    TempDir dir;
    for (VoxelType type : test::kAllVoxelTypes) {
        const Volume original = pattern_volume(type, {7, 5, 3}, {0.5, 1.25, 3});
        for (const char* name : {"a.nrrd", "b.nhdr"}) {
            for (bool gz : {false, true}) {
                SCOPED_TRACE(std::string(voxel_type_name(type)) + " " + name +
                             (gz ? " gzip" : " raw"));
                const std::string path = dir.file(std::string(gz ? "gz_" : "raw_") + name);
                io::write_nrrd(original, path, gz);
                const Volume back = io::read_nrrd(path);
                expect_same_volume(original, back);
                EXPECT_EQ(back.format, "nrrd");
            }
        }
    }
}

TEST(NrrdWrite, DetachedWritesStemRawAndRelativeDataFile) {
    TempDir dir;
    const Volume v = pattern_volume(VoxelType::Int16);
    io::write_nrrd(v, dir.file("vol.nhdr"), false);
    io::write_nrrd(v, dir.file("volz.nhdr"), true);
    const std::vector<uint8_t> raw = test::read_binary(dir.file("vol.raw"));
    ASSERT_EQ(raw.size(), v.byte_count());
    EXPECT_EQ(std::memcmp(raw.data(), v.bytes(), raw.size()), 0);  // little-endian host
    const std::vector<uint8_t> header = test::read_binary(dir.file("vol.nhdr"));
    const std::string text(header.begin(), header.end());
    EXPECT_EQ(text.rfind("NRRD0004\n", 0), 0u);
    EXPECT_NE(text.find("data file: vol.raw\n"), std::string::npos);
    EXPECT_NE(text.find("endian: little\n"), std::string::npos);
    EXPECT_NE(text.find("spacings: 0.5 1.25 3\n"), std::string::npos);
    const std::vector<uint8_t> gz = test::read_binary(dir.file("volz.raw.gz"));
    EXPECT_TRUE(io::is_gzip(gz.data(), gz.size()));
}

TEST(NrrdWrite, KeepsBitsStoredAndUnroundedSpacing) {
    TempDir dir;
    Volume v = pattern_volume(VoxelType::UInt16, {4, 3, 2}, {0.1, 1.0 / 3.0, 2.7e-3});
    v.set_bits_stored(12);
    const std::string path = dir.file("ct.nrrd");
    io::write_nrrd(v, path, true);
    const Volume back = io::read_nrrd(path);
    EXPECT_EQ(back.bits_stored(), 12);
    EXPECT_EQ(back.spacing().y, 1.0 / 3.0);
    expect_same_volume(v, back);
}

TEST(NrrdRead, HeaderFeatures) {
    TempDir dir;
    // Big-endian shorts, comments, key/value pairs, CRLF lines, space directions (vector
    // lengths 2, 1.5, 3 with a negative component) and a 2-line skip plus 3-byte skip.
    const int16_t values[8] = {-2, -1, 0, 1, 300, -300, 32767, -32768};
    std::string data = "junk line 1\njunk 2\nXYZ";
    for (int16_t v : values) {
        data += char(uint16_t(v) >> 8);
        data += char(uint16_t(v) & 0xff);
    }
    write_binary(dir.file("d.bin"), data.data(), data.size());
    write_text(dir.file("h.nhdr"),
               "NRRD0005\r\n# a comment\r\ntype: signed short int\r\ndimension: 3\r\n"
               "space: right-anterior-superior\r\nsizes: 2 2 2\r\n"
               "space directions: (0,2,0) (1.5,0,0) (0,0,-3)\r\nkinds: domain domain domain\r\n"
               "endian: big\r\nencoding: raw\r\nmy key:=my: value\r\nline skip: 2\r\n"
               "byte skip: 3\r\ndatafile: d.bin\r\n");
    const Volume v = io::read_nrrd(dir.file("h.nhdr"));
    EXPECT_EQ(v.type(), VoxelType::Int16);
    EXPECT_EQ(v.spacing(), (Spacing{2, 1.5, 3}));
    for (int i = 0; i < 8; ++i) EXPECT_EQ(v.voxels<int16_t>()[i], values[i]) << i;
    EXPECT_EQ(v.value_min(), -32768);
    EXPECT_EQ(v.value_max(), 32767);
}

TEST(NrrdRead, ByteSkipMinusOneNoneDirectionAndNanSpacing) {
    TempDir dir;
    // byte skip -1: the voxels are the last 8 bytes of the data file.
    const std::string data = "0123456789ABCDEFGH";
    write_binary(dir.file("d.raw"), data.data(), data.size());
    write_text(dir.file("h.nhdr"),
               "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nspacings: nan 4 5\n"
               "space directions: none (0,0.25,0) (0,0,0.5)\nencoding: raw\nbyte skip: -1\n"
               "data file: d.raw\n");
    const Volume v = io::read_nrrd(dir.file("h.nhdr"));
    EXPECT_EQ(v.voxels<uint8_t>()[0], 'A');
    EXPECT_EQ(v.voxels<uint8_t>()[7], 'H');
    // "none" falls back to spacings, whose NaN means unknown (1); the vectors win elsewhere.
    EXPECT_EQ(v.spacing(), (Spacing{1, 0.25, 0.5}));
}

TEST(NrrdRead, AttachedUInt8WithoutEndian) {
    TempDir dir;
    const std::string text = std::string("NRRD0001\ntype: uint8\ndimension: 3\nsizes: 2 1 1\n") +
                             "encoding: raw\n\n" + char(7) + char(250);
    write_binary(dir.file("a.nrrd"), text.data(), text.size());
    const Volume v = io::read_nrrd(dir.file("a.nrrd"));
    EXPECT_EQ(v.voxels<uint8_t>()[0], 7);
    EXPECT_EQ(v.voxels<uint8_t>()[1], 250);
    EXPECT_EQ(v.spacing(), (Spacing{1, 1, 1}));
}

// ---- bad input ----

std::string attached(const std::string& fields, const std::string& data) {
    return "NRRD0004\n" + fields + "\n" + data;
}

TEST(NrrdBadInput, TruncatedRawAttached) {
    TempDir dir;
    const std::string path = dir.file("short.nrrd");
    write_text(path, attached("type: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n",
                              std::string(63, 'x')));
    expect_input_error([&] { io::read_nrrd(path); }, path, "sizes");
}

TEST(NrrdBadInput, TruncatedRawDetached) {
    TempDir dir;
    write_text(dir.file("d.raw"), std::string(100, 'x'));
    const std::string path = dir.file("h.nhdr");
    write_text(path,
               "NRRD0004\ntype: short\nendian: little\ndimension: 3\nsizes: 10 10 1\n"
               "encoding: raw\ndata file: d.raw\n");
    expect_input_error([&] { io::read_nrrd(path); }, path, "sizes");
}

TEST(NrrdBadInput, TruncatedGzip) {
    TempDir dir;
    const Volume v = pattern_volume(VoxelType::Float32, {16, 16, 16});
    const std::string good = dir.file("good.nrrd");
    io::write_nrrd(v, good, true);
    std::vector<uint8_t> bytes = test::read_binary(good);
    bytes.resize(bytes.size() - 200);
    const std::string path = dir.file("cut.nrrd");
    write_binary(path, bytes.data(), bytes.size());
    expect_input_error([&] { io::read_nrrd(path); }, path, "data");
}

TEST(NrrdBadInput, CorruptGzip) {
    TempDir dir;
    const Volume v = pattern_volume(VoxelType::UInt16, {32, 16, 8});
    const std::string path = dir.file("bad.nrrd");
    io::write_nrrd(v, path, true);
    std::vector<uint8_t> bytes = test::read_binary(path);
    const std::vector<uint8_t> header = test::read_binary(path);
    const size_t data_start = std::string(header.begin(), header.end()).find("\n\n") + 2;
    const size_t middle = data_start + (bytes.size() - data_start) / 2;
    for (size_t i = middle; i < middle + 16; ++i) bytes[i] ^= 0x5a;
    write_binary(path, bytes.data(), bytes.size());
    expect_input_error([&] { io::read_nrrd(path); }, path, "data");
}

TEST(NrrdBadInput, OverflowingSizesRefusedAtOnce) {
    TempDir dir;
    const std::string path = dir.file("huge.nrrd");
    write_text(path, attached("type: float\nendian: little\ndimension: 3\n"
                              "sizes: 100000 100000 100000\nencoding: raw\n",
                              "tiny"));
    expect_input_error([&] { io::read_nrrd(path); }, path, "sizes");
}

TEST(NrrdBadInput, SizesBeyondFileRefusedBeforeAllocating) {
    // 4096 x 4096 x 4095 uint8 is below the voxel limit but would need 64 GiB: it must be
    // refused by comparing with the file size, not by trying to allocate.
    TempDir dir;
    const std::string raw = dir.file("raw.nrrd");
    write_text(
        raw, attached("type: uchar\ndimension: 3\nsizes: 4096 4096 4095\nencoding: raw\n", "tiny"));
    expect_input_error([&] { io::read_nrrd(raw); }, raw, "sizes");
    const std::string gz = dir.file("gz.nrrd");
    const std::vector<uint8_t> small = io::gzip(reinterpret_cast<const uint8_t*>("tiny"), 4);
    const std::string text =
        attached("type: uchar\ndimension: 3\nsizes: 4096 4096 4095\nencoding: gzip\n",
                 std::string(small.begin(), small.end()));
    write_binary(gz, text.data(), text.size());
    expect_input_error([&] { io::read_nrrd(gz); }, gz, "sizes");
}

TEST(NrrdBadInput, UnknownType) {
    TempDir dir;
    const std::string path = dir.file("t.nrrd");
    write_text(path, attached("type: double\nendian: little\ndimension: 3\nsizes: 1 1 1\n"
                              "encoding: raw\n",
                              std::string(8, '\0')));
    expect_input_error([&] { io::read_nrrd(path); }, path, "type");
    try {
        io::read_nrrd(path);
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("ushort"), std::string::npos) << e.what();
    }
}

TEST(NrrdBadInput, UnsupportedEncodings) {
    TempDir dir;
    for (const char* encoding : {"ascii", "hex", "bzip2", "txt"}) {
        const std::string path = dir.file(std::string(encoding) + ".nrrd");
        write_text(path, attached(std::string("type: uchar\ndimension: 3\nsizes: 1 1 1\n") +
                                      "encoding: " + encoding + "\n",
                                  "1"));
        expect_input_error([&] { io::read_nrrd(path); }, path, "encoding");
    }
}

TEST(NrrdBadInput, MissingDetachedDataFile) {
    TempDir dir;
    const std::string path = dir.file("lost.nhdr");
    write_text(path,
               "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
               "data file: lost.raw\n");
    expect_input_error([&] { io::read_nrrd(path); }, path, "data file");
}

TEST(NrrdBadInput, DetachedHeaderWithoutDataFile) {
    TempDir dir;
    const std::string path = dir.file("nodata.nhdr");
    write_text(path, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n");
    expect_input_error([&] { io::read_nrrd(path); }, path, "data file");
}

TEST(NrrdBadInput, DataFileListAndPatternRefused) {
    TempDir dir;
    const std::string list = dir.file("list.nhdr");
    write_text(list,
               "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
               "data file: LIST\na.raw\nb.raw\n");
    expect_input_error([&] { io::read_nrrd(list); }, list, "data file");
    const std::string pattern = dir.file("pattern.nhdr");
    write_text(pattern,
               "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
               "data file: slice%03d.raw 1 2 1\n");
    expect_input_error([&] { io::read_nrrd(pattern); }, pattern, "data file");
}

TEST(NrrdBadInput, DimensionNotThree) {
    TempDir dir;
    const std::string path = dir.file("2d.nrrd");
    write_text(path, attached("type: uchar\ndimension: 2\nsizes: 2 2\nencoding: raw\n", "abcd"));
    expect_input_error([&] { io::read_nrrd(path); }, path, "dimension");
}

TEST(NrrdBadInput, MissingEndianForShorts) {
    TempDir dir;
    const std::string path = dir.file("e.nrrd");
    write_text(path, attached("type: short\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n", "ab"));
    expect_input_error([&] { io::read_nrrd(path); }, path, "endian");
}

TEST(NrrdBadInput, BadMagicAndFieldSyntax) {
    TempDir dir;
    const std::string magic = dir.file("m.nrrd");
    write_text(magic, "NRRD0009\ntype: uchar\n\n");
    expect_input_error([&] { io::read_nrrd(magic); }, magic, "magic");
    const std::string syntax = dir.file("s.nrrd");
    write_text(syntax, "NRRD0004\ntype uchar\n\n");
    expect_input_error([&] { io::read_nrrd(syntax); }, syntax, "header");
    const std::string sizes = dir.file("z.nrrd");
    write_text(sizes, attached("type: uchar\ndimension: 3\nsizes: 2 2 x\nencoding: raw\n", ""));
    expect_input_error([&] { io::read_nrrd(sizes); }, sizes, "sizes");
}

TEST(NrrdBadInput, ByteSkipMinusOneWithGzip) {
    TempDir dir;
    const std::string path = dir.file("bs.nrrd");
    write_text(path, attached("type: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: gzip\n"
                              "byte skip: -1\n",
                              ""));
    expect_input_error([&] { io::read_nrrd(path); }, path, "byte skip");
}

TEST(NrrdBadInput, ZeroLengthSpaceDirection) {
    TempDir dir;
    const std::string path = dir.file("sd.nrrd");
    write_text(path, attached("type: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n"
                              "space directions: (0,0,0) (0,1,0) (0,0,1)\n",
                              "a"));
    expect_input_error([&] { io::read_nrrd(path); }, path, "space directions");
}

}  // namespace
}  // namespace vvis
