#include <dirent.h>
#include <gtest/gtest.h>
#include <tiffio.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "core/metrics.h"
#include "test_util.h"

namespace vvis {

namespace {
std::vector<unsigned char> read_all(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::vector<unsigned char>(std::istreambuf_iterator<char>(f), {});
}

uint32_t be32(const std::vector<unsigned char>& b, size_t at) {
    return uint32_t(b[at]) << 24 | uint32_t(b[at + 1]) << 16 | uint32_t(b[at + 2]) << 8 | b[at + 3];
}

int files_in(const std::string& dir) {
    int n = 0;
    DIR* d = opendir(dir.c_str());
    while (dirent* e = readdir(d)) n += e->d_name[0] != '.';
    closedir(d);
    return n;
}

// Three pixels: half-covered orange, transparent, out of range / NaN.
Image sample_image() {
    Image img(3, 2);
    img.set(0, 0, 0.25f, 0.5f, 0.0f, 0.5f);  // straight colour (0.5, 1, 0), alpha 0.5
    img.set(1, 0, 0.3f, 0.3f, 0.3f, 0.0f);   // no coverage: written black, alpha 0
    img.set(2, 0, 2.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(), 1.0f);
    img.set(0, 1, 1.0f, 1.0f, 1.0f, 1.0f);
    img.set(1, 1, 0.1f, 0.2f, 0.4f, 1.0f);
    return img;
}

struct TiffPixels {
    uint32_t width = 0, height = 0;
    uint16_t bits = 0, samples = 0, extra_type = 0;
    std::vector<uint32_t> values;  // width * height * samples
};

TiffPixels read_tiff(const std::string& path) {
    TiffPixels t;
    TIFF* tif = TIFFOpen(path.c_str(), "r");
    if (!tif) return t;
    TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &t.width);
    TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &t.height);
    TIFFGetField(tif, TIFFTAG_BITSPERSAMPLE, &t.bits);
    TIFFGetField(tif, TIFFTAG_SAMPLESPERPIXEL, &t.samples);
    uint16_t count = 0;
    uint16_t* types = nullptr;
    if (TIFFGetField(tif, TIFFTAG_EXTRASAMPLES, &count, &types) && count == 1)
        t.extra_type = types[0];
    std::vector<unsigned char> row(TIFFScanlineSize(tif));
    for (uint32_t y = 0; y < t.height; ++y) {
        TIFFReadScanline(tif, row.data(), y, 0);
        for (uint32_t s = 0; s < t.width * t.samples; ++s) {
            if (t.bits == 8) {
                t.values.push_back(row[s]);
            } else {
                uint16_t v;
                std::memcpy(&v, row.data() + 2 * s, 2);
                t.values.push_back(v);
            }
        }
    }
    TIFFClose(tif);
    return t;
}
}  // namespace

TEST(Image, FreshImageIsBlackAndTransparent) {
    const Image img(4, 3);
    EXPECT_EQ(img.rgba.size(), 48u);
    for (float v : img.rgba) EXPECT_EQ(v, 0.0f);
    EXPECT_FALSE(img.empty());
    EXPECT_TRUE(Image().empty());
}

TEST(Image, StraightAlphaQuantisation) {
    const std::vector<uint16_t> v8 = straight_rgba(sample_image(), 8);
    EXPECT_EQ(std::vector<uint16_t>(v8.begin(), v8.begin() + 12),
              (std::vector<uint16_t>{128, 255, 0, 128, 0, 0, 0, 0, 255, 0, 0, 255}));
    EXPECT_EQ(std::vector<uint16_t>(v8.begin() + 16, v8.begin() + 20),
              (std::vector<uint16_t>{26, 51, 102, 255}));
    const std::vector<uint16_t> v16 = straight_rgba(sample_image(), 16);
    EXPECT_EQ(std::vector<uint16_t>(v16.begin(), v16.begin() + 4),
              (std::vector<uint16_t>{32768, 65535, 0, 32768}));
    EXPECT_EQ(quantize(std::numeric_limits<float>::quiet_NaN(), 255), 0);
}

TEST(Image, PngHasSignatureSizeAndRgba) {
    test::TempDir dir;
    write_image(sample_image(), dir.file("a.png"));
    const auto b = read_all(dir.file("a.png"));
    ASSERT_GT(b.size(), 33u);
    const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    EXPECT_TRUE(std::equal(sig, sig + 8, b.begin()));
    EXPECT_EQ(std::string(b.begin() + 12, b.begin() + 16), "IHDR");
    EXPECT_EQ(be32(b, 16), 3u);
    EXPECT_EQ(be32(b, 20), 2u);
    EXPECT_EQ(b[24], 8);  // bit depth
    EXPECT_EQ(b[25], 6);  // RGBA
    EXPECT_EQ(std::string(b.end() - 8, b.end() - 4), "IEND");
    EXPECT_EQ(files_in(dir.path()), 1);  // no temporary left behind

    Grey8Image grey(5, 7, 200);
    write_png_grey8(grey, dir.file("g.png"));
    const auto g = read_all(dir.file("g.png"));
    EXPECT_EQ(be32(g, 16), 5u);
    EXPECT_EQ(be32(g, 20), 7u);
    EXPECT_EQ(g[25], 0);  // greyscale
}

TEST(Image, TiffRoundTrip8And16Bit) {
    test::TempDir dir;
    const Image img = sample_image();
    for (int bits : {8, 16}) {
        SCOPED_TRACE(bits);
        const std::string path = dir.file(bits == 8 ? "a.tif" : "a.tiff");
        write_image(img, path, bits);
        const TiffPixels t = read_tiff(path);
        EXPECT_EQ(t.width, 3u);
        EXPECT_EQ(t.height, 2u);
        EXPECT_EQ(t.bits, bits);
        EXPECT_EQ(t.samples, 4);
        EXPECT_EQ(t.extra_type, EXTRASAMPLE_UNASSALPHA);
        const std::vector<uint16_t> expected = straight_rgba(img, bits);
        ASSERT_EQ(t.values.size(), expected.size());
        for (size_t s = 0; s < expected.size(); ++s) EXPECT_EQ(t.values[s], expected[s]) << s;
    }
    EXPECT_EQ(files_in(dir.path()), 2);
}

TEST(Image, WriterErrorsNameFileAndField) {
    test::TempDir dir;
    const Image img(2, 2);
    const auto expect_error = [](const std::function<void()>& f, const std::string& path,
                                 const std::string& field) {
        try {
            f();
            FAIL() << "no error for " << path;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
            EXPECT_EQ(e.field(), field) << e.what();
        }
    };
    const std::string png = dir.file("x.png"), bmp = dir.file("x.bmp");
    expect_error([&] { write_image(img, png, 16); }, png, "bits");
    expect_error([&] { write_image(img, bmp); }, bmp, "extension");
    expect_error([&] { write_tiff(img, dir.file("x.tif"), 12); }, dir.file("x.tif"), "bits");
    expect_error([&] { write_image(Image(), png); }, png, "size");
    const std::string missing = "/nonexistent-vvis-dir/x.tif";
    expect_error([&] { write_image(img, missing, 16); }, missing, "output");
    EXPECT_EQ(files_in(dir.path()), 0);
}

TEST(Metrics, IdenticalImages) {
    const Image a = sample_image();
    const Image b = a;
    Image c(3, 2);
    c.rgba = a.rgba;
    c.set(2, 0, 1.0f, 0.0f, 0.0f, 1.0f);  // the NaN pixel replaced
    Image d = c;
    const ImageError e = compare_images(c, d);
    EXPECT_EQ(e.rmse, 0.0);
    EXPECT_EQ(e.max_abs, 0.0);
    EXPECT_TRUE(std::isinf(e.psnr) && e.psnr > 0);
    EXPECT_TRUE(std::isnan(rmse(a, b)));  // a NaN pixel is never "equal"
}

TEST(Metrics, KnownOffset) {
    Image a(4, 4), b(4, 4);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            a.set(x, y, 0.5f, 0.25f, 0.75f, 1.0f);
            b.set(x, y, 0.5f + 0.125f, 0.25f + 0.125f, 0.75f - 0.125f, 0.3f);  // alpha ignored
        }
    EXPECT_DOUBLE_EQ(rmse(a, b), 0.125);
    EXPECT_DOUBLE_EQ(psnr(a, b), 20 * std::log10(8.0));
    EXPECT_DOUBLE_EQ(max_abs_error(a, b), 0.125);

    // One channel of one pixel off by 0.5: MSE = 0.25 / (3 * 16).
    Image c = a;
    c.pixel(3, 2)[1] += 0.5f;
    EXPECT_DOUBLE_EQ(rmse(a, c), std::sqrt(0.25 / 48));
    EXPECT_DOUBLE_EQ(max_abs_error(a, c), 0.5);

    // Values are clamped to [0, 1] before comparing.
    Image over = a;
    over.set(0, 0, 5.0f, 0.25f, 0.75f, 1.0f);
    EXPECT_DOUBLE_EQ(max_abs_error(a, over), 0.5);
}

TEST(Metrics, SizeMismatchIsAnError) {
    try {
        compare_images(Image(2, 2), Image(2, 3));
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.field(), "size");
        EXPECT_NE(std::string(e.what()).find("2x2 vs 2x3"), std::string::npos);
    }
}

TEST(Image, OpaqueOverBlackKeepsLightThatStraightAlphaCannotHold) {
    Image im(3, 1);
    im.set(0, 0, 0.2f, 0.1f, 0.0f, 0.0f);  // glow, no opacity
    im.set(1, 0, 0.5f, 0.2f, 0.1f, 0.1f);  // brighter than its opacity
    im.set(2, 0, 0.3f, 0.2f, 0.1f, 0.5f);  // ordinary
    const StraightAlphaLoss loss = straight_alpha_loss(im);
    EXPECT_EQ(loss.pixels, 2);
    // Above alpha: 0.2 + 0.1 (pixel 0) and 0.4 + 0.1 (pixel 1) of 1.7 in all.
    EXPECT_NEAR(loss.fraction, 0.8 / 1.7, 1e-6);
    const Image o = opaque_over_black(im);
    for (int x = 0; x < 3; ++x) {
        EXPECT_EQ(o.pixel(x, 0)[3], 1.0f);
        for (int c = 0; c < 3; ++c) EXPECT_EQ(o.pixel(x, 0)[c], im.pixel(x, 0)[c]);
    }
    EXPECT_EQ(straight_alpha_loss(o).pixels, 0);
}

}  // namespace vvis
