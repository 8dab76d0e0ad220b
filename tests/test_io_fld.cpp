// AVS field files: the shared heart CT, byte orders, spacing from min_ext/max_ext, every
// voxel type through write_fld/read_fld bit-exactly, and bad input.
#include <gtest/gtest.h>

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
using test::read_text;
using test::TempDir;
using test::write_binary;
using test::write_text;

void write_fld_file(const std::string& path, const std::string& header,
                    const std::vector<uint8_t>& data) {
    std::string bytes = header + "\f\f";
    bytes.append(data.begin(), data.end());
    write_binary(path, bytes.data(), bytes.size());
}

std::string uniform_header(const std::string& dims, const std::string& data,
                           const std::string& extra = "") {
    std::string h = "# AVS field file\nndim=3\n";
    const std::vector<std::string> d = io::split_ws(dims);
    for (size_t i = 0; i < d.size(); ++i) h += "dim" + std::to_string(i + 1) + "=" + d[i] + "\n";
    return h + "nspace=3\nveclen=1\ndata=" + data + "\nfield=uniform\n" + extra;
}

TEST(FldIo, ReadsSharedHeartCt) {
    const std::string path = test::shared_data("heart_ct.fld");
    const Volume vol = io::read_fld(path);
    EXPECT_EQ(vol.dims(), (Dims{32, 32, 12}));
    EXPECT_EQ(vol.type(), VoxelType::UInt8);
    // The README's 1 1 4 spacing is not in the file; the file alone gives 1 1 1.
    EXPECT_EQ(vol.spacing(), (Spacing{1, 1, 1}));
    EXPECT_EQ(vol.format, "fld");
    EXPECT_EQ(vol.source, path);
    const std::vector<uint8_t> file = io::read_file(path);
    const std::string text(file.begin(), file.end());
    const size_t start = text.find("\f\f") + 2;
    ASSERT_EQ(file.size() - start, vol.byte_count());
    EXPECT_EQ(std::memcmp(vol.bytes(), file.data() + start, vol.byte_count()), 0);
    EXPECT_EQ(vol.stored_value(vol.index(31, 31, 11)), file.back());
    EXPECT_GT(vol.value_max(), vol.value_min());
}

TEST(FldIo, RoundTripsEveryTypeBitExactly) {
    const Spacing aniso{0.1, 0.7, 3.3};
    for (VoxelType type : {VoxelType::UInt8, VoxelType::Int16, VoxelType::Float32}) {
        SCOPED_TRACE(voxel_type_name(type));
        TempDir dir;
        const Volume vol = test::edge_value_volume(type, {5, 4, 3}, aniso);
        io::write_fld(vol, dir.file("v.fld"));
        const Volume back = io::read_fld(dir.file("v.fld"));
        expect_same_volume(vol, back);
    }
}

TEST(FldIo, SpacingRoundTripsExactlyThroughExtents) {
    TempDir dir;
    const double spacings[] = {0.1, 0.3, 1.0 / 3.0, 0.859375, 2.2, 3.3, 1e-3, 7.77, 0.0625};
    for (double s : spacings) {
        for (int64_t n : {2, 3, 7, 10, 49, 99}) {
            Volume vol({n, 1, 2}, VoxelType::UInt8, {s, 1.5, s * 3});
            io::write_fld(vol, dir.file("s.fld"));
            const Volume back = io::read_fld(dir.file("s.fld"));
            EXPECT_EQ(back.spacing().x, s) << "n " << n;
            EXPECT_EQ(back.spacing().y, 1.5);  // one sample: kept by the vvis comment
            EXPECT_EQ(back.spacing().z, s * 3) << "n " << n;
        }
    }
}

TEST(FldIo, ExtentsWinOverAStaleSpacingComment) {
    TempDir dir;
    const std::string header = uniform_header(
        "3 5 1", "byte", "min_ext=0 0 0\nmax_ext=2 8 0\n# vvis spacing: 1 2.000000001 7\n");
    write_fld_file(dir.file("c.fld"), header, std::vector<uint8_t>(15, 1));
    const Volume vol = io::read_fld(dir.file("c.fld"));
    // x agrees (taken), y differs by more than rounding (extents win), z has one sample.
    EXPECT_EQ(vol.spacing(), (Spacing{1, 2, 7}));
}

TEST(FldIo, OneSampleAxisWithoutCommentHasSpacingOne) {
    TempDir dir;
    write_fld_file(dir.file("c.fld"),
                   uniform_header("2 2 1", "byte", "min_ext=0 0 5\nmax_ext=3 1 5\n"),
                   std::vector<uint8_t>(4, 1));
    EXPECT_EQ(io::read_fld(dir.file("c.fld")).spacing(), (Spacing{3, 1, 1}));
}

TEST(FldIo, Uint16IsWrittenAsShortWhenItFitsAndReadBackAsUint16) {
    TempDir dir;
    Volume vol({2, 2, 1}, VoxelType::UInt16, {1, 2, 3});
    const uint16_t values[4] = {0, 1, 32767, 1234};
    std::memcpy(vol.bytes(), values, sizeof values);
    vol.update_value_range();
    io::write_fld(vol, dir.file("u.fld"));
    // AVS readers see data=short with the same values...
    const std::string text = read_text(dir.file("u.fld"));
    EXPECT_NE(text.find("data=short"), std::string::npos);
    EXPECT_NE(text.find("# vvis uint16: 16"), std::string::npos);
    // ... vvis reads uint16 with its bits stored, so the densities stay (v / 65535 here,
    // not over the int16 value range as before).
    const Volume back = io::read_fld(dir.file("u.fld"));
    EXPECT_EQ(back.type(), VoxelType::UInt16);
    EXPECT_EQ(back.bits_stored(), 16);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(back.voxels<uint16_t>()[i], values[i]);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(back.density(size_t(i)), vol.density(size_t(i)));
    EXPECT_EQ(back.spacing(), (Spacing{1, 2, 3}));
    // 12-bit CT keeps its 12 bits.
    Volume ct({2, 1, 1}, VoxelType::UInt16);
    ct.voxels<uint16_t>()[1] = 4095;
    ct.update_value_range();
    ct.set_bits_stored(12);
    io::write_fld(ct, dir.file("ct.fld"));
    EXPECT_EQ(io::read_fld(dir.file("ct.fld")).bits_stored(), 12);
    // A comment that lies about the bits is an error, not a wrong density.
    std::string bad = read_text(dir.file("ct.fld"));
    bad.replace(bad.find("uint16: 12"), 10, "uint16: 11");
    write_text(dir.file("bad.fld"), bad);
    EXPECT_THROW(io::read_fld(dir.file("bad.fld")), InputError);
}

TEST(FldIo, Uint16AboveShortRangeIsRefused) {
    TempDir dir;
    Volume vol({2, 1, 1}, VoxelType::UInt16);
    vol.voxels<uint16_t>()[1] = 40000;
    expect_input_error([&] { io::write_fld(vol, dir.file("u.fld")); }, "u.fld", "data");
    EXPECT_THROW(io::file_size(dir.file("u.fld")), InputError);  // nothing left behind
}

TEST(FldIo, ReadsXdrShortAndFloatBigEndian) {
    TempDir dir;
    write_fld_file(dir.file("s.fld"), uniform_header("2 1 1", "xdr_short"),
                   {0xff, 0xfe, 0x01, 0x02});
    const Volume s = io::read_fld(dir.file("s.fld"));
    EXPECT_EQ(s.type(), VoxelType::Int16);
    EXPECT_EQ(s.voxels<int16_t>()[0], -2);
    EXPECT_EQ(s.voxels<int16_t>()[1], 0x0102);

    write_fld_file(dir.file("f.fld"), uniform_header("1 1 1", "xdr_float"),
                   {0x3f, 0xc0, 0x00, 0x00});  // 1.5f
    const Volume f = io::read_fld(dir.file("f.fld"));
    EXPECT_EQ(f.type(), VoxelType::Float32);
    EXPECT_EQ(f.voxels<float>()[0], 1.5f);
}

TEST(FldIo, ReadsLittleEndianShort) {
    TempDir dir;
    write_fld_file(dir.file("s.fld"), uniform_header("2 1 1", "short"), {0xfe, 0xff, 0x02, 0x01});
    const Volume s = io::read_fld(dir.file("s.fld"));
    EXPECT_EQ(s.voxels<int16_t>()[0], -2);
    EXPECT_EQ(s.voxels<int16_t>()[1], 0x0102);
}

TEST(FldIo, SpacingFromExtentsAndIgnoredLines) {
    TempDir dir;
    const std::string header =
        uniform_header("3 5 2", "byte",
                       "min_ext=1 0 -2   # extents\nmax_ext=2 10 2\nlabel=density\nunit=HU\n"
                       "min_val=0\nmax_val=9\n");
    write_fld_file(dir.file("e.fld"), header, std::vector<uint8_t>(30, 9));
    const Volume vol = io::read_fld(dir.file("e.fld"));
    EXPECT_EQ(vol.spacing(), (Spacing{0.5, 2.5, 4}));
    EXPECT_EQ(vol.value_max(), 9);
}

TEST(FldIo, TrailingBytesAfterTheDataAreAllowed) {
    TempDir dir;
    std::vector<uint8_t> data(4, 5);
    data.resize(4 + 24, 0);  // AVS may append the coordinate extents as floats
    write_fld_file(dir.file("t.fld"), uniform_header("2 2 1", "byte"), data);
    const Volume vol = io::read_fld(dir.file("t.fld"));
    EXPECT_EQ(vol.byte_count(), 4u);
    EXPECT_EQ(vol.value_min(), 5);
}

class FldBadInput : public ::testing::Test {
  protected:
    void expect_error(const std::string& header, const std::vector<uint8_t>& data,
                      const std::string& field) {
        write_fld_file(path(), header, data);
        expect_input_error([&] { io::read_fld(path()); }, "bad.fld", field);
    }
    std::string path() const { return dir.file("bad.fld"); }
    TempDir dir;
    std::vector<uint8_t> bytes8 = std::vector<uint8_t>(8, 1);
};

TEST_F(FldBadInput, NotAnAvsFile) {
    expect_error("ndim=3\n", bytes8, "header");
}

TEST_F(FldBadInput, NoFormFeeds) {
    const std::string text = uniform_header("2 2 2", "byte") + "\x01\x01\x01\x01\x01\x01\x01\x01";
    test::write_text(path(), text);
    expect_input_error([&] { io::read_fld(path()); }, "bad.fld", "header");
}

TEST_F(FldBadInput, NdimTwo) {
    expect_error("# AVS\nndim=2\ndim1=2\ndim2=4\nnspace=2\nveclen=1\ndata=byte\nfield=uniform\n",
                 bytes8, "ndim");
}

TEST_F(FldBadInput, VectorData) {
    expect_error("# AVS\nndim=3\ndim1=2\ndim2=2\ndim3=1\nnspace=3\nveclen=2\ndata=byte\n", bytes8,
                 "veclen");
}

TEST_F(FldBadInput, RectilinearField) {
    std::string h = uniform_header("2 2 2", "byte");
    h.replace(h.find("uniform"), 7, "rectilinear");
    expect_error(h, bytes8, "field");
}

TEST_F(FldBadInput, UnsupportedDataType) {
    expect_error(uniform_header("2 2 2", "double"), bytes8, "data");
}

TEST_F(FldBadInput, MissingData) {
    expect_error("# AVS\nndim=3\ndim1=2\ndim2=2\ndim3=2\n", bytes8, "data");
}

TEST_F(FldBadInput, MissingDim) {
    expect_error(uniform_header("2 2", "byte"), bytes8, "dim3");
}

TEST_F(FldBadInput, ZeroDim) {
    expect_error(uniform_header("2 0 2", "byte"), bytes8, "dim1 dim2 dim3");
}

TEST_F(FldBadInput, NegativeDim) {
    expect_error(uniform_header("2 -2 2", "byte"), bytes8, "dim1 dim2 dim3");
}

TEST_F(FldBadInput, DimsProductOverflow) {
    expect_error(uniform_header("4000000000 4000000000 4000000000", "byte"), bytes8,
                 "dim1 dim2 dim3");
}

TEST_F(FldBadInput, TruncatedData) {
    expect_error(uniform_header("2 2 3", "byte"), bytes8, "data");
}

TEST_F(FldBadInput, TruncatedFloatData) {
    expect_error(uniform_header("2 2 1", "float"), bytes8, "data");
}

TEST_F(FldBadInput, ExternalVariableFile) {
    expect_error(uniform_header("2 2 2", "byte", "variable 1 file=heart.raw filetype=binary\n"),
                 bytes8, "variable");
}

TEST_F(FldBadInput, MinExtWithoutMaxExt) {
    expect_error(uniform_header("2 2 2", "byte", "min_ext=0 0 0\n"), bytes8, "max_ext");
}

TEST_F(FldBadInput, ExtentsGiveNegativeSpacing) {
    expect_error(uniform_header("2 2 2", "byte", "min_ext=0 0 0\nmax_ext=1 -1 1\n"), bytes8,
                 "max_ext");
}

TEST_F(FldBadInput, ExtentsWithTwoNumbers) {
    expect_error(uniform_header("2 2 2", "byte", "min_ext=0 0\nmax_ext=1 1 1\n"), bytes8,
                 "min_ext");
}

TEST_F(FldBadInput, LineWithoutEquals) {
    expect_error(uniform_header("2 2 2", "byte", "something odd\n"), bytes8, "header");
}

TEST_F(FldBadInput, FileIsADirectory) {
    expect_input_error([&] { io::read_fld(dir.path()); }, dir.path(), "path");
}

}  // namespace
}  // namespace vvis
