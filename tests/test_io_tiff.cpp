// TIFF series import: natural file order, 8/16-bit strips and tiles, multi-page files, every
// voxel compared with what libtiff wrote, and slices or files that do not fit.
#include <gtest/gtest.h>
#include <tiffio.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"
#include "test_util.h"

namespace vvis {
namespace {

using test::expect_input_error;
using test::TempDir;

struct Image {
    uint32_t width = 0, height = 0;
    uint16_t bits = 8;
    uint16_t sample_format = SAMPLEFORMAT_UINT;
    uint16_t photometric = PHOTOMETRIC_MINISBLACK;
    uint16_t samples = 1;
    uint32_t subfile_type = FILETYPE_PAGE;  // FILETYPE_REDUCEDIMAGE for a thumbnail
    std::vector<uint8_t> data;              // native byte order, row 0 first
};

struct WriteMode {
    bool tiled = false;
    uint32_t rows_per_strip = 3;
    uint16_t compression = COMPRESSION_NONE;
};

// Writes each image as one directory of a TIFF file with libtiff.
void write_tiff(const std::string& path, const std::vector<Image>& pages, WriteMode mode = {}) {
    TIFF* tif = TIFFOpen(path.c_str(), "w");
    ASSERT_NE(tif, nullptr);
    for (const Image& im : pages) {
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, im.width);
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, im.height);
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, im.bits);
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, im.samples);
        TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, im.sample_format);
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, im.photometric);
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
        TIFFSetField(tif, TIFFTAG_COMPRESSION, mode.compression);
        if (pages.size() > 1) TIFFSetField(tif, TIFFTAG_SUBFILETYPE, im.subfile_type);
        const size_t pixel = size_t(im.bits / 8) * im.samples;
        if (mode.tiled) {
            const uint32_t tw = 16, th = 16;
            TIFFSetField(tif, TIFFTAG_TILEWIDTH, tw);
            TIFFSetField(tif, TIFFTAG_TILELENGTH, th);
            std::vector<uint8_t> tile(size_t(tw) * th * pixel);
            for (uint32_t y0 = 0; y0 < im.height; y0 += th) {
                for (uint32_t x0 = 0; x0 < im.width; x0 += tw) {
                    std::fill(tile.begin(), tile.end(), uint8_t(0xAB));  // padding garbage
                    for (uint32_t r = 0; r < th && y0 + r < im.height; ++r) {
                        const uint32_t w = std::min(tw, im.width - x0);
                        std::memcpy(tile.data() + size_t(r) * tw * pixel,
                                    im.data.data() + (size_t(y0 + r) * im.width + x0) * pixel,
                                    w * pixel);
                    }
                    ASSERT_GE(TIFFWriteTile(tif, tile.data(), x0, y0, 0, 0), 0);
                }
            }
        } else {
            TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, mode.rows_per_strip);
            std::vector<uint8_t> row(size_t(im.width) * pixel);
            for (uint32_t y = 0; y < im.height; ++y) {
                std::memcpy(row.data(), im.data.data() + y * row.size(), row.size());
                ASSERT_EQ(TIFFWriteScanline(tif, row.data(), y, 0), 1);
            }
        }
        ASSERT_EQ(TIFFWriteDirectory(tif), 1);
    }
    TIFFClose(tif);
}

Image image8(uint32_t w, uint32_t h, int seed) {
    Image im;
    im.width = w;
    im.height = h;
    im.bits = 8;
    im.data.resize(size_t(w) * h);
    for (size_t i = 0; i < im.data.size(); ++i) im.data[i] = uint8_t(i * 31 + seed * 17);
    return im;
}

Image image16(uint32_t w, uint32_t h, int seed, uint16_t format = SAMPLEFORMAT_UINT) {
    Image im;
    im.width = w;
    im.height = h;
    im.bits = 16;
    im.sample_format = format;
    im.data.resize(size_t(w) * h * 2);
    uint16_t* p = reinterpret_cast<uint16_t*>(im.data.data());
    for (size_t i = 0; i < size_t(w) * h; ++i) p[i] = uint16_t(i * 2917 + seed * 40503);
    p[0] = 65535;
    return im;
}

// Every voxel of slice k equals the image's samples, row 0 at y = 0.
void expect_slice(const Volume& vol, int64_t k, const Image& im) {
    const size_t bytes = im.data.size();
    ASSERT_EQ(size_t(vol.dims().x * vol.dims().y) * voxel_bytes(vol.type()), bytes);
    EXPECT_EQ(std::memcmp(vol.bytes() + size_t(k) * bytes, im.data.data(), bytes), 0)
        << "slice " << k;
}

TEST(TiffIo, NaturalLessComparesDigitRunsByValue) {
    EXPECT_TRUE(io::natural_less("slice2.tif", "slice10.tif"));
    EXPECT_FALSE(io::natural_less("slice10.tif", "slice2.tif"));
    EXPECT_TRUE(io::natural_less("img009", "img10"));
    EXPECT_TRUE(io::natural_less("a", "a1"));
    EXPECT_TRUE(io::natural_less("a1b2", "a1b10"));
    EXPECT_TRUE(io::natural_less("abc", "abd"));
    EXPECT_TRUE(io::natural_less("x99999999999999999999998", "x99999999999999999999999"));
    EXPECT_FALSE(io::natural_less("same", "same"));
    // Equal by value but different text: exactly one order holds.
    EXPECT_NE(io::natural_less("a01", "a1"), io::natural_less("a1", "a01"));
    std::vector<std::string> names = {"s10", "s9", "s1", "s100", "s2", "s010x"};
    std::sort(names.begin(), names.end(), io::natural_less);
    EXPECT_EQ(names, (std::vector<std::string>{"s1", "s2", "s9", "s10", "s010x", "s100"}));
}

TEST(TiffIo, ReadsNaturallySortedSeriesOf8BitFiles) {
    TempDir dir;
    std::vector<std::string> paths;
    std::vector<Image> images;
    for (int k = 1; k <= 12; ++k) {
        images.push_back(image8(7, 5, k));
        paths.push_back(dir.file("slice" + std::to_string(k) + ".tif"));
        write_tiff(paths.back(), {images.back()});
    }
    std::sort(paths.begin(), paths.end());  // slice1, slice10, slice11, slice12, slice2, ...
    std::shuffle(paths.begin(), paths.end(), std::mt19937(7));
    const Volume vol = io::read_tiff_series(paths, {0.5, 0.5, 2});
    EXPECT_EQ(vol.dims(), (Dims{7, 5, 12}));
    EXPECT_EQ(vol.type(), VoxelType::UInt8);
    EXPECT_EQ(vol.spacing(), (Spacing{0.5, 0.5, 2}));
    EXPECT_EQ(vol.format, "tiff");
    EXPECT_EQ(vol.source, dir.file("slice1.tif"));
    for (int k = 0; k < 12; ++k) expect_slice(vol, k, images[size_t(k)]);
    EXPECT_EQ(vol.stored_value(vol.index(1, 0, 0)), uint8_t(31 + 17));
}

TEST(TiffIo, ReadsMultiPage16BitStrips) {
    TempDir dir;
    std::vector<Image> pages;
    for (int k = 0; k < 4; ++k) pages.push_back(image16(9, 6, k));
    write_tiff(dir.file("stack.tif"), pages, {false, 4, COMPRESSION_NONE});
    const Volume vol = io::read_tiff_series({dir.file("stack.tif")}, {1, 1, 1});
    EXPECT_EQ(vol.dims(), (Dims{9, 6, 4}));
    EXPECT_EQ(vol.type(), VoxelType::UInt16);
    EXPECT_EQ(vol.value_max(), 65535);
    for (int k = 0; k < 4; ++k) expect_slice(vol, k, pages[size_t(k)]);
}

TEST(TiffIo, ReadsTiledCompressed16BitWithPartialTiles) {
    TempDir dir;
    std::vector<Image> pages;
    for (int k = 0; k < 3; ++k) pages.push_back(image16(20, 18, k + 5));
    write_tiff(dir.file("tiles.tif"), pages, {true, 0, COMPRESSION_ADOBE_DEFLATE});
    const Volume vol = io::read_tiff_series({dir.file("tiles.tif")}, {0.25, 0.25, 1.5});
    EXPECT_EQ(vol.dims(), (Dims{20, 18, 3}));
    for (int k = 0; k < 3; ++k) expect_slice(vol, k, pages[size_t(k)]);
}

TEST(TiffIo, ReadsTiledAndLzw8BitSeries) {
    TempDir dir;
    const Image a = image8(17, 33, 1), b = image8(17, 33, 2);
    write_tiff(dir.file("p1.tif"), {a}, {true, 0, COMPRESSION_LZW});
    write_tiff(dir.file("p2.tif"), {b}, {false, 5, COMPRESSION_LZW});
    const Volume vol = io::read_tiff_series({dir.file("p2.tif"), dir.file("p1.tif")}, {});
    EXPECT_EQ(vol.dims(), (Dims{17, 33, 2}));
    expect_slice(vol, 0, a);
    expect_slice(vol, 1, b);
}

TEST(TiffIo, ReducedResolutionPagesAreSkipped) {
    TempDir dir;
    Image thumbnail = image8(3, 2, 9);
    thumbnail.subfile_type = FILETYPE_REDUCEDIMAGE;
    const Image a = image8(10, 8, 1), b = image8(10, 8, 2);
    write_tiff(dir.file("t.tif"), {a, thumbnail, b});
    const Volume vol = io::read_tiff_series({dir.file("t.tif")}, {});
    EXPECT_EQ(vol.dims(), (Dims{10, 8, 2}));
    expect_slice(vol, 0, a);
    expect_slice(vol, 1, b);
}

TEST(TiffIo, SignedSixteenBitBecomesInt16) {
    TempDir dir;
    write_tiff(dir.file("s.tif"), {image16(4, 3, 1, SAMPLEFORMAT_INT)});
    const Volume vol = io::read_tiff_series({dir.file("s.tif")}, {});
    EXPECT_EQ(vol.type(), VoxelType::Int16);
    EXPECT_EQ(vol.voxels<int16_t>()[0], -1);  // 0xffff
}

TEST(TiffIo, MinIsWhiteValuesAreKeptAsStored) {
    TempDir dir;
    Image im = image8(5, 4, 3);
    im.photometric = PHOTOMETRIC_MINISWHITE;
    write_tiff(dir.file("w.tif"), {im});
    const Volume vol = io::read_tiff_series({dir.file("w.tif")}, {});
    EXPECT_EQ(vol.dims(), (Dims{5, 4, 1}));
    expect_slice(vol, 0, im);
}

class TiffBadInput : public ::testing::Test {
  protected:
    std::vector<std::string> series(const Image& odd, int odd_index) {
        std::vector<std::string> paths;
        for (int k = 1; k <= 4; ++k) {
            paths.push_back(dir.file("slice" + std::to_string(k) + ".tif"));
            write_tiff(paths.back(), {k == odd_index ? odd : image8(8, 6, k)});
        }
        return paths;
    }
    TempDir dir;
};

TEST_F(TiffBadInput, SliceOfDifferentWidth) {
    const auto paths = series(image8(9, 6, 0), 3);
    expect_input_error([&] { io::read_tiff_series(paths, {}); }, "slice3.tif", "ImageWidth");
}

TEST_F(TiffBadInput, SliceOfDifferentHeight) {
    const auto paths = series(image8(8, 5, 0), 2);
    expect_input_error([&] { io::read_tiff_series(paths, {}); }, "slice2.tif", "ImageLength");
}

TEST_F(TiffBadInput, SliceOfDifferentBitDepth) {
    const auto paths = series(image16(8, 6, 0), 4);
    expect_input_error([&] { io::read_tiff_series(paths, {}); }, "slice4.tif", "BitsPerSample");
}

TEST_F(TiffBadInput, PageOfDifferentSizeInMultiPageFile) {
    write_tiff(dir.file("m.tif"), {image16(8, 6, 0), image16(8, 6, 1), image16(8, 7, 2)});
    try {
        io::read_tiff_series({dir.file("m.tif")}, {});
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.field(), "ImageLength");
        EXPECT_NE(std::string(e.what()).find("m.tif (page 3)"), std::string::npos) << e.what();
    }
}

TEST_F(TiffBadInput, BrokenLinkToTheNextPage) {
    write_tiff(dir.file("m.tif"), {image8(8, 6, 0), image8(8, 6, 1)});
    std::vector<uint8_t> b = io::read_file(dir.file("m.tif"));
    ASSERT_EQ(b[0], 'I');  // libtiff writes the host's byte order
    const uint32_t ifd = b[4] | b[5] << 8 | b[6] << 16 | uint32_t(b[7]) << 24;
    const size_t next = ifd + 2 + size_t(b[ifd] | b[ifd + 1] << 8) * 12;
    ASSERT_LE(next + 4, b.size());
    b[next] = 0x00;  // the second page now starts far beyond the end of the file
    b[next + 1] = 0xff;
    b[next + 2] = 0xff;
    b[next + 3] = 0x7f;
    test::write_binary(dir.file("m.tif"), b.data(), b.size());
    expect_input_error([&] { io::read_tiff_series({dir.file("m.tif")}, {}); }, "m.tif", "TIFF");
}

TEST_F(TiffBadInput, RgbImage) {
    Image im = image8(4, 4, 0);
    im.samples = 3;
    im.photometric = PHOTOMETRIC_RGB;
    im.data.resize(4 * 4 * 3, 9);
    write_tiff(dir.file("rgb.tif"), {im});
    expect_input_error([&] { io::read_tiff_series({dir.file("rgb.tif")}, {}); }, "rgb.tif",
                       "SamplesPerPixel");
}

TEST_F(TiffBadInput, ThirtyTwoBitSamples) {
    Image im;
    im.width = 2;
    im.height = 2;
    im.bits = 32;
    im.sample_format = SAMPLEFORMAT_IEEEFP;
    im.data.assign(16, 0);
    write_tiff(dir.file("f.tif"), {im});
    expect_input_error([&] { io::read_tiff_series({dir.file("f.tif")}, {}); }, "f.tif",
                       "BitsPerSample");
}

TEST_F(TiffBadInput, NotATiff) {
    test::write_text(dir.file("junk.tif"), "this is not a TIFF file at all");
    expect_input_error([&] { io::read_tiff_series({dir.file("junk.tif")}, {}); }, "junk.tif",
                       "TIFF");
}

TEST_F(TiffBadInput, MissingFile) {
    expect_input_error([&] { io::read_tiff_series({dir.file("none.tif")}, {}); }, "none.tif",
                       "path");
}

TEST_F(TiffBadInput, NoFiles) {
    EXPECT_THROW(io::read_tiff_series({}, {}), InputError);
}

TEST_F(TiffBadInput, BadSpacing) {
    write_tiff(dir.file("a.tif"), {image8(2, 2, 0)});
    expect_input_error(
        [&] {
            io::read_tiff_series({dir.file("a.tif")}, {1, 0, 1});
        },
        "a.tif", "spacing");
}

TEST_F(TiffBadInput, LyingStripByteCountsRefusedBeforeAllocating) {
    // A hand-made little-endian TIFF claiming 60000 x 60000 uncompressed 8-bit pixels in
    // one strip of 16 bytes.
    std::vector<uint8_t> b = {'I', 'I', 42, 0, 8, 0, 0, 0};
    const auto u16 = [&](uint32_t v) {
        b.push_back(uint8_t(v));
        b.push_back(uint8_t(v >> 8));
    };
    const auto u32 = [&](uint32_t v) {
        u16(v & 0xffff);
        u16(v >> 16);
    };
    const auto entry = [&](uint16_t tag, uint16_t type, uint32_t value) {
        u16(tag);
        u16(type);
        u32(1);
        if (type == 3) {
            u16(value);
            u16(0);
        } else {
            u32(value);
        }
    };
    const uint16_t kShort = 3, kLong = 4;
    const uint32_t entries = 9;
    const uint32_t data_offset = 8 + 2 + entries * 12 + 4;
    u16(entries);
    entry(256, kLong, 60000);  // ImageWidth
    entry(257, kLong, 60000);  // ImageLength
    entry(258, kShort, 8);     // BitsPerSample
    entry(259, kShort, 1);     // Compression: none
    entry(262, kShort, 1);     // min-is-black
    entry(273, kLong, data_offset);
    entry(277, kShort, 1);     // SamplesPerPixel
    entry(278, kLong, 60000);  // RowsPerStrip
    entry(279, kLong, 16);     // StripByteCounts
    u32(0);                    // no next IFD
    b.resize(b.size() + 16, 5);
    test::write_binary(dir.file("lie.tif"), b.data(), b.size());
    try {
        io::read_tiff_series({dir.file("lie.tif")}, {});
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("lie.tif"), std::string::npos) << e.what();
        // libtiff replaces the implausible count by the image size, which the file lacks.
        EXPECT_TRUE(e.field() == "StripOffsets" || e.field() == "StripByteCounts") << e.what();
    }
}

}  // namespace
}  // namespace vvis
