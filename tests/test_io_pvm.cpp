// PVM volumes and the DDS codec: round trips through the writer (raw and DDS-compressed,
// 8 and 16 bit), hand-written PVM / PVM2 / PVM3 headers, hand-made DDS bit streams decoded to
// their known bytes (run widths, the row predictor, byte-plane interleaving), and malformed
// files refused with the file and the field named.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/pvm.h"
#include "core/volume_io.h"
#include "test_util.h"

namespace vvis {
namespace {

using test::expect_input_error;
using test::expect_same_volume;
using test::pattern_volume;
using test::TempDir;
using test::write_binary;

// A hand-made DDS stream: the magic, then fields written MSB first.
class DdsStream {
  public:
    explicit DdsStream(bool v3e = false) {
        const char* m = v3e ? "DDS v3e\n" : "DDS v3d\n";
        bytes_.assign(m, m + 8);
    }
    DdsStream& bits(uint32_t value, int count) {
        for (int b = count - 1; b >= 0; --b) {
            if (filled_ == 0) bytes_.push_back(0);
            if ((value >> b) & 1) bytes_.back() |= uint8_t(0x80 >> filled_);
            filled_ = (filled_ + 1) % 8;
        }
        return *this;
    }
    // skip-1 (2 bits), strip-1 (16 bits).
    DdsStream& header(unsigned skip, unsigned strip) {
        return bits(skip - 1, 2).bits(strip - 1, 16);
    }
    // A run: count (7 bits), code (3 bits; width = code + 1, or 0 for code 0), residuals.
    DdsStream& run(int width, const std::vector<int>& residuals) {
        bits(uint32_t(residuals.size()), 7);
        bits(width == 0 ? 0 : uint32_t(width - 1), 3);
        for (int r : residuals)
            if (width > 0) bits(uint32_t(r + (1 << (width - 1))), width);
        return *this;
    }
    DdsStream& end() { return bits(0, 7); }
    const std::vector<uint8_t>& bytes() const { return bytes_; }

  private:
    std::vector<uint8_t> bytes_;
    int filled_ = 0;
};

std::vector<uint8_t> decode(const DdsStream& s, uint64_t max = 1 << 20) {
    return io::dds_decode(s.bytes().data(), s.bytes().size(), max, "test.dds");
}

TEST(PvmDds, FirstOrderPredictionAndEveryWidth) {
    // strip 65536: every byte is predicted by the previous one (x[-1] = 0).
    DdsStream s;
    s.header(1, 65536)
        .run(8, {100, -50})        // 100, 50
        .run(0, {0, 0, 0})         // 50, 50, 50
        .run(2, {1, -2, 0})        // 51, 49, 49
        .run(5, {15, -16})         // 64, 48
        .run(8, {127, 127, -128})  // 175, 302 -> 46, 174
        .end();
    const std::vector<uint8_t> expect = {100, 50, 50, 50, 50, 51, 49, 49, 64, 48, 175, 46, 174};
    EXPECT_EQ(decode(s), expect);
}

TEST(PvmDds, RowPredictionAfterStripBytes) {
    // strip 2: x[i] = x[i-1] + x[i-2] - x[i-3] + r for i > 2.
    DdsStream s;
    s.header(1, 2).run(8, {10, 20, 5}).run(0, std::vector<int>(5, 0)).run(3, {3}).end();
    // 10, 30, 35, then +20, +5 alternately: 55, 60, 80, 85, 105; then 105 + 85 - 80 + 3.
    const std::vector<uint8_t> expect = {10, 30, 35, 55, 60, 80, 85, 105, 113};
    EXPECT_EQ(decode(s), expect);
}

TEST(PvmDds, SkipInterleavesBytePlanes) {
    // skip 2: the stream holds all first bytes of the 2-byte voxels, then all second bytes.
    DdsStream s;
    s.header(2, 65536).run(8, {1, 1, 1, 7, 1, 1}).end();  // 1 2 3 | 10 11 12
    const std::vector<uint8_t> expect = {1, 10, 2, 11, 3, 12};
    EXPECT_EQ(decode(s), expect);
}

TEST(PvmDds, InterleaveInBlocksForV3e) {
    std::vector<uint8_t> data(23);
    for (size_t i = 0; i < data.size(); ++i) data[i] = uint8_t(i);
    std::vector<uint8_t> d = data;
    io::dds_deinterleave(d.data(), d.size(), 3, 2);  // chunks of 6 bytes, then 5
    const std::vector<uint8_t> expect = {0,  3,  1,  4,  2,  5,  6,  9,  7,  10, 8, 11,
                                         12, 15, 13, 16, 14, 17, 18, 21, 19, 22, 20};
    EXPECT_EQ(d, expect);
    io::dds_interleave(d.data(), d.size(), 3, 2);
    EXPECT_EQ(d, data);
    // v3d interleaves the whole stream at once.
    d = data;
    io::dds_deinterleave(d.data(), d.size(), 2, 0);
    EXPECT_EQ(d[0], 0);
    EXPECT_EQ(d[1], 2);
    EXPECT_EQ(d[12], 1);
}

TEST(PvmDds, EncoderRoundTrips) {
    std::mt19937 rng(3);
    for (unsigned skip : {1u, 2u, 3u, 4u}) {
        for (unsigned strip : {1u, 7u, 64u, 65536u}) {
            std::vector<uint8_t> data(5000);
            for (size_t i = 0; i < data.size(); ++i)  // smooth with noise and flat stretches
                data[i] = uint8_t(i % 700 < 300 ? 40 : (i / 3) % 256 + rng() % 5);
            const std::vector<uint8_t> packed =
                io::dds_encode(data.data(), data.size(), skip, strip);
            EXPECT_LT(packed.size(), data.size());
            EXPECT_EQ(io::dds_decode(packed.data(), packed.size(), 1 << 20, "x"), data)
                << skip << " " << strip;
        }
    }
    // Noise does not compress, but survives.
    std::vector<uint8_t> noise(3001);
    for (uint8_t& b : noise) b = uint8_t(rng());
    const std::vector<uint8_t> packed = io::dds_encode(noise.data(), noise.size(), 2, 100);
    EXPECT_EQ(io::dds_decode(packed.data(), packed.size(), 1 << 20, "x"), noise);
}

TEST(PvmDds, TruncatedAndOversizedStreams) {
    DdsStream s;
    s.header(1, 65536).run(8, std::vector<int>(100, 3)).end();
    std::vector<uint8_t> cut = s.bytes();
    cut.resize(cut.size() / 2);
    expect_input_error([&] { io::dds_decode(cut.data(), cut.size(), 1 << 20, "cut.pvm"); },
                       "cut.pvm", "DDS stream");
    // max_bytes bounds the output, whatever the stream says.
    expect_input_error([&] { decode(s, 50); }, "test.dds", "DDS stream");
    DdsStream empty;
    empty.header(1, 1).end();
    expect_input_error([&] { decode(empty); }, "test.dds", "DDS stream");
}

TEST(PvmWrite, RoundTripRawAndCompressed) {
    TempDir dir;
    for (VoxelType type : {VoxelType::UInt8, VoxelType::UInt16}) {
        Volume v = pattern_volume(type, {13, 7, 5}, {0.5, 1.25, 3.1});
        v.notes.push_back({"description", "test volume", false});
        v.notes.push_back({"comment", "made by vvis tests", false});
        for (bool dds : {false, true}) {
            const std::string path = dir.file(dds ? "c.pvm" : "r.pvm");
            io::write_pvm(v, path, dds);
            const Volume back = read_volume(path);
            expect_same_volume(back, v);
            EXPECT_EQ(back.format, "pvm");
            bool description = false, comment = false;
            for (const VolumeNote& n : back.notes) {
                description |= n.key == "description" && n.text == "test volume";
                comment |= n.key == "comment" && n.text == "made by vvis tests";
            }
            EXPECT_TRUE(description && comment);
        }
    }
    // Through the registry by extension.
    const Volume big = test::nested_spheres_volume();
    write_volume(big, dir.file("s.pvm"));
    expect_same_volume(read_volume(dir.file("s.pvm")), big);
}

TEST(PvmWrite, SixteenBitIsMostSignificantByteFirst) {
    TempDir dir;
    Volume v({2, 1, 1}, VoxelType::UInt16, {1, 1, 1});
    v.voxels<uint16_t>()[0] = 0x1234;
    v.voxels<uint16_t>()[1] = 0xABCD;
    v.update_value_range();
    io::write_pvm(v, dir.file("v.pvm"));
    const std::vector<uint8_t> b = test::read_binary(dir.file("v.pvm"));
    const std::string text(b.begin(), b.end());
    const std::string header = "PVM3\n2 1 1\n1 1 1\n2\n";
    ASSERT_EQ(text.compare(0, header.size(), header), 0) << text;
    const std::vector<uint8_t> tail(b.begin() + long(header.size()), b.end());
    const std::vector<uint8_t> expect = {0x12, 0x34, 0xAB, 0xCD, 0, 0, 0, 0};
    EXPECT_EQ(tail, expect);
    // int16 and float32 have no PVM form.
    expect_input_error([&] { io::write_pvm(pattern_volume(VoxelType::Int16), dir.file("i.pvm")); },
                       "i.pvm", "voxel type");
}

TEST(PvmRead, HandWrittenHeaders) {
    TempDir dir;
    const std::string v1 = std::string("PVM\n2 2 1\n1\n") + "\x01\x02\x03\x04";
    write_binary(dir.file("a.pvm"), v1.data(), v1.size());
    const Volume a = read_volume(dir.file("a.pvm"));
    EXPECT_EQ(a.dims(), (Dims{2, 2, 1}));
    EXPECT_EQ(a.type(), VoxelType::UInt8);
    EXPECT_EQ(a.spacing(), (Spacing{1, 1, 1}));
    EXPECT_EQ(a.voxels<uint8_t>()[3], 4);

    const std::string v2 =
        std::string("PVM2\n1 1 2\n0.5 0.5 2\n2\n") + std::string("\x01\x00\xff\xfe", 4);
    write_binary(dir.file("b.pvm"), v2.data(), v2.size());
    const Volume b = read_volume(dir.file("b.pvm"));
    EXPECT_EQ(b.type(), VoxelType::UInt16);
    EXPECT_EQ(b.spacing(), (Spacing{0.5, 0.5, 2}));
    EXPECT_EQ(b.voxels<uint16_t>()[0], 0x0100);
    EXPECT_EQ(b.voxels<uint16_t>()[1], 0xfffe);

    const std::string v3 = std::string("PVM3\n1 1 1\n1 1 1\n1\n") + std::string("\x07", 1) +
                           std::string("desc\0who\0\0note\0", 15);
    write_binary(dir.file("c.pvm"), v3.data(), v3.size());
    const Volume c = read_volume(dir.file("c.pvm"));
    EXPECT_EQ(c.voxels<uint8_t>()[0], 7);
    std::string keys;
    for (const VolumeNote& n : c.notes) keys += n.key + "=" + n.text + ";";
    EXPECT_NE(keys.find("description=desc;courtesy=who;comment=note;"), std::string::npos) << keys;
}

TEST(PvmRead, HandMadeCompressedFile) {
    // "PVM\n3 1 1\n1\n" and the voxels 9 8 200, DDS-coded with first-order residuals.
    const std::string text = std::string("PVM\n3 1 1\n1\n") + "\x09\x08\xc8";
    std::vector<int> residuals;
    int prev = 0;
    for (unsigned char ch : text) {
        int r = (int(ch) - prev) & 0xff;
        if (r >= 128) r -= 256;
        residuals.push_back(r);
        prev = ch;
    }
    DdsStream s;
    s.header(1, 65536).run(8, residuals).end();
    TempDir dir;
    write_binary(dir.file("h.pvm"), s.bytes().data(), s.bytes().size());
    const Volume v = read_volume(dir.file("h.pvm"));
    EXPECT_EQ(v.dims(), (Dims{3, 1, 1}));
    EXPECT_EQ(v.voxels<uint8_t>()[0], 9);
    EXPECT_EQ(v.voxels<uint8_t>()[1], 8);
    EXPECT_EQ(v.voxels<uint8_t>()[2], 200);
}

TEST(PvmBadInput, MalformedFiles) {
    TempDir dir;
    const auto bad = [&](const std::string& name, const std::string& content,
                         const std::string& field) {
        write_binary(dir.file(name), content.data(), content.size());
        expect_input_error([&] { read_volume(dir.file(name)); }, name, field);
    };
    bad("magic.pvm", "PVX\n1 1 1\n1\n\x01", "magic");
    bad("magic4.pvm", "PVM4\n1 1 1\n1\n\x01", "magic");
    bad("dims.pvm", "PVM\n1 1\n1\n\x01", "dimensions");
    bad("zero.pvm", "PVM\n0 1 1\n1\n", "dimensions");
    bad("short.pvm", "PVM\n4 4 4\n1\n\x01\x02", "data");
    bad("huge.pvm", "PVM\n100000 100000 100000\n1\n\x01", "dimensions");
    bad("rgb.pvm", "PVM\n1 1 1\n3\n\x01\x02\x03", "components");
    bad("comp.pvm", "PVM\n1 1 1\n0\n", "components");
    bad("scale.pvm", "PVM2\n1 1 1\n1 -1 1\n1\n\x01", "scale");
    bad("noline.pvm", "PVM2\n1 1 1\n", "scale");
    bad("extra.pvm", std::string("PVM\n1 1 1\n1\n\x01\x02", 14), "data");
    bad("strings.pvm", std::string("PVM3\n1 1 1\n1 1 1\n1\n\x01") + std::string("a\0b\0", 4),
        "parameter");
    // A compressed file whose header promises more than the stream holds.
    const std::string text = "PVM\n1000 1000 1000\n1\n";
    const std::vector<uint8_t> packed =
        io::dds_encode(reinterpret_cast<const uint8_t*>(text.data()), text.size(), 1, 1000);
    write_binary(dir.file("lie.pvm"), packed.data(), packed.size());
    expect_input_error([&] { read_volume(dir.file("lie.pvm")); }, "lie.pvm", "data");
    // The CLI: exit 2 with the file and the field.
    const test::RunResult r = test::run_vvis("info '" + dir.file("rgb.pvm") + "'");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("rgb.pvm: components"), std::string::npos) << r.output;
}

// Random damage to raw and DDS-compressed PVM files: an InputError or a volume, no crash.
TEST(PvmBadInput, RandomDamageNeverCrashes) {
    TempDir dir;
    Volume v = pattern_volume(VoxelType::UInt16, {31, 17, 9});
    v.notes.push_back({"courtesy", "vvis", false});
    for (bool dds : {false, true}) {
        io::write_pvm(v, dir.file("v.pvm"), dds);
        const std::vector<uint8_t> orig = test::read_binary(dir.file("v.pvm"));
        std::mt19937 rng(dds ? 11 : 12);
        int errors = 0;
        for (int trial = 0; trial < 300; ++trial) {
            std::vector<uint8_t> b = orig;
            const size_t span = dds ? b.size() : std::min<size_t>(b.size(), 40);
            for (int h = 0; h < 1 + int(rng() % 3); ++h) b[rng() % span] = uint8_t(rng());
            if (trial % 5 == 0) b.resize(rng() % b.size());
            write_binary(dir.file("d.pvm"), b.data(), b.size());
            try {
                const Volume r = read_volume(dir.file("d.pvm"));
                EXPECT_LE(r.byte_count(), size_t(1) << 24);
            } catch (const InputError& e) {
                ++errors;
                EXPECT_NE(std::string(e.what()).find("d.pvm"), std::string::npos) << e.what();
            }
        }
        EXPECT_GT(errors, 50);
    }
}

TEST(CliPvm, InfoAndConvert) {
    TempDir dir;
    const std::string pvm = dir.file("brain.pvm");
    const test::RunResult c = test::run_vvis(
        "convert '" + test::source_path("data/brainsmall.dat") + "' -o '" + pvm + "'");
    ASSERT_EQ(c.status, 0) << c.output;
    const test::RunResult i = test::run_vvis("info '" + pvm + "'");
    ASSERT_EQ(i.status, 0) << i.output;
    EXPECT_NE(i.output.find("dimensions:    128 x 128 x 84"), std::string::npos) << i.output;
    EXPECT_NE(i.output.find("value range:   0 .. 202"), std::string::npos) << i.output;
    EXPECT_NE(i.output.find("PVM3, uncompressed"), std::string::npos) << i.output;
    expect_same_volume(read_volume(pvm), read_volume(test::source_path("data/brainsmall.dat")));
}

}  // namespace
}  // namespace vvis
