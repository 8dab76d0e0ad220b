#include "core/image.h"

#include <stb/stb_image_write.h>  // implementation in Debian's libstb
#include <tiffio.h>
#include <unistd.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/io/io_util.h"

namespace vvis {

namespace {

void check_size(int width, int height, const std::string& path) {
    // stb and libtiff take int sizes; 4 channels x 2 bytes per row must fit as well.
    if (width <= 0 || height <= 0)
        throw InputError(path, "size",
                         "cannot write an empty image (" + std::to_string(width) + "x" +
                             std::to_string(height) + ")");
    if (width > (std::numeric_limits<int>::max() / 8))
        throw InputError(path, "size", "image width " + std::to_string(width) + " is too large");
}

void stb_append(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    const auto* bytes = static_cast<const uint8_t*>(data);
    out->insert(out->end(), bytes, bytes + size);
}

void write_png_bytes(const uint8_t* pixels, int width, int height, int channels,
                     const std::string& path) {
    check_size(width, height, path);
    std::vector<uint8_t> encoded;
    if (!stbi_write_png_to_func(stb_append, &encoded, width, height, channels, pixels,
                                width * channels))
        throw InputError(path, "output", "PNG encoding failed");
    io::write_file_atomic(
        path, [&](std::FILE* f) { io::write_bytes(f, encoded.data(), encoded.size(), path); });
}

}  // namespace

uint16_t quantize(float value, uint16_t max_value) {
    if (!(value > 0)) return 0;  // also NaN
    if (value >= 1) return max_value;
    return uint16_t(std::lround(double(value) * max_value));
}

std::vector<uint16_t> straight_rgba(const Image& image, int bits) {
    VVIS_CHECK(bits == 8 || bits == 16);
    const uint16_t max_value = bits == 8 ? 255 : 65535;
    std::vector<uint16_t> out(4 * image.pixel_count());
    for (size_t p = 0; p < image.pixel_count(); ++p) {
        const float* px = image.rgba.data() + 4 * p;
        const float alpha = px[3];
        // Un-premultiply where there is coverage; fully transparent pixels are black.
        const bool covered = alpha > 0;  // false for NaN too
        for (int c = 0; c < 3; ++c)
            out[4 * p + c] = covered ? quantize(px[c] / std::fmin(alpha, 1.0f), max_value) : 0;
        out[4 * p + 3] = quantize(alpha, max_value);
    }
    return out;
}

Image opaque_over_black(const Image& image) {
    Image shown = image;
    for (size_t i = 3; i < shown.rgba.size(); i += 4) shown.rgba[i] = 1.0f;
    return shown;
}

StraightAlphaLoss straight_alpha_loss(const Image& image) {
    StraightAlphaLoss loss;
    double above = 0, total = 0;
    for (size_t p = 0; p < image.pixel_count(); ++p) {
        const float* px = image.rgba.data() + 4 * p;
        const float a = std::fmin(std::fmax(px[3], 0.0f), 1.0f);  // NaN -> 0
        bool counted = false;
        for (int c = 0; c < 3; ++c) {
            const float v = px[c] > 0 ? px[c] : 0.0f;
            total += v;
            if (v > a) above += v - a;
            counted = counted || v > a + 1.0f / 255.0f;
        }
        loss.pixels += counted;
    }
    loss.fraction = total > 0 ? above / total : 0.0;
    return loss;
}

void write_png(const Image& image, const std::string& path) {
    check_size(image.width, image.height, path);
    const std::vector<uint16_t> wide = straight_rgba(image, 8);
    std::vector<uint8_t> bytes(wide.begin(), wide.end());
    write_png_bytes(bytes.data(), image.width, image.height, 4, path);
}

void write_png_grey8(const Grey8Image& image, const std::string& path) {
    VVIS_CHECK_EQ(image.pixels.size(), size_t(image.width) * size_t(image.height));
    write_png_bytes(image.pixels.data(), image.width, image.height, 1, path);
}

void write_tiff(const Image& image, const std::string& path, int bits) {
    if (bits != 8 && bits != 16)
        throw InputError(path, "bits",
                         "TIFF output needs 8 or 16 bits, got " + std::to_string(bits));
    check_size(image.width, image.height, path);
    const std::vector<uint16_t> samples = straight_rgba(image, bits);
    const size_t row_samples = 4 * size_t(image.width);
    io::write_file_atomic(path, [&](std::FILE* f) {
        // libtiff writes through its own descriptor (closed by TIFFClose); the FILE* of the
        // temporary file stays untouched until write_file_atomic syncs and renames it.
        const int fd = ::dup(::fileno(f));
        if (fd < 0) throw InputError(path, "output", "cannot duplicate file descriptor");
        TIFF* tif = TIFFFdOpen(fd, path.c_str(), "w");
        if (!tif) {
            ::close(fd);
            throw InputError(path, "output", "libtiff cannot open the file for writing");
        }
        const uint16_t extra[1] = {EXTRASAMPLE_UNASSALPHA};  // straight alpha, see image.h
        bool ok = TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(image.width)) &&
                  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(image.height)) &&
                  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, uint16_t(4)) &&
                  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, uint16_t(bits)) &&
                  TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, uint16_t(SAMPLEFORMAT_UINT)) &&
                  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, uint16_t(PHOTOMETRIC_RGB)) &&
                  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, uint16_t(PLANARCONFIG_CONTIG)) &&
                  TIFFSetField(tif, TIFFTAG_EXTRASAMPLES, uint16_t(1), extra) &&
                  TIFFSetField(tif, TIFFTAG_COMPRESSION, uint16_t(COMPRESSION_ADOBE_DEFLATE)) &&
                  TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(tif, 0));
        std::vector<uint8_t> row8(bits == 8 ? row_samples : 0);
        for (int y = 0; ok && y < image.height; ++y) {
            const uint16_t* src = samples.data() + size_t(y) * row_samples;
            void* row = const_cast<uint16_t*>(src);
            if (bits == 8) {
                for (size_t s = 0; s < row_samples; ++s) row8[s] = uint8_t(src[s]);
                row = row8.data();
            }
            ok = TIFFWriteScanline(tif, row, uint32_t(y), 0) == 1;
        }
        ok = ok && TIFFWriteDirectory(tif) == 1;
        TIFFClose(tif);
        if (!ok) throw InputError(path, "output", "libtiff failed to write the image");
    });
}

void write_image(const Image& image, const std::string& path, int bits) {
    if (io::iends_with(path, ".png")) {
        if (bits != 8)
            throw InputError(path, "bits",
                             "PNG output is 8-bit only, got " + std::to_string(bits) +
                                 " (use .tif or .tiff for 16 bits)");
        write_png(image, path);
    } else if (io::iends_with(path, ".tif") || io::iends_with(path, ".tiff")) {
        write_tiff(image, path, bits);
    } else {
        throw InputError(path, "extension", "expected .png, .tif or .tiff");
    }
}

}  // namespace vvis
