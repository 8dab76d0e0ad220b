// Image: what every renderer produces (DESIGN.md section 3, "Images").
//
// RGBA float, premultiplied alpha, row 0 at the top, 4 floats per pixel; a fresh image is
// black and fully transparent (Image::uninitialized: undefined, for renderers that write
// every pixel). Converted to 8 or 16 bits only when written:
//   .png          8-bit RGBA (stb_image_write)
//   .tif / .tiff  8- or 16-bit RGBA (libtiff, deflate-compressed)
// Files hold STRAIGHT (un-premultiplied) colour, colour / alpha where alpha > 0 and 0 where
// alpha is 0, because PNG defines its alpha as non-premultiplied and TIFF readers treat
// "unassociated alpha" the same way: a viewer then shows the image as composited in memory.
// Values are clamped to [0, 1] and rounded; NaN is written as 0.
// Every writer is atomic (temporary file in the same folder, then rename).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/memory.h"

namespace vvis {

struct Image {
    int width = 0, height = 0;
    LargeVector<float> rgba;  // premultiplied, size 4 * width * height (huge pages)

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgba(size_t(4) * size_t(w) * size_t(h), 0.0f) {}
    // Without the zero fill, for a renderer that writes every pixel itself.
    static Image uninitialized(int w, int h) {
        Image image;
        image.width = w, image.height = h;
        image.rgba.resize(size_t(4) * size_t(w) * size_t(h));  // default-initialised floats
        return image;
    }

    bool empty() const { return width <= 0 || height <= 0; }
    size_t pixel_count() const { return size_t(width) * size_t(height); }
    float* pixel(int x, int y) { return rgba.data() + 4 * (size_t(y) * size_t(width) + size_t(x)); }
    const float* pixel(int x, int y) const {
        return rgba.data() + 4 * (size_t(y) * size_t(width) + size_t(x));
    }
    void set(int x, int y, float r, float g, float b, float a) {
        float* p = pixel(x, y);
        p[0] = r, p[1] = g, p[2] = b, p[3] = a;
    }
};

// 8-bit greyscale picture (histograms): row 0 at the top.
struct Grey8Image {
    int width = 0, height = 0;
    std::vector<uint8_t> pixels;  // width * height

    Grey8Image() = default;
    Grey8Image(int w, int h, uint8_t fill = 0)
        : width(w), height(h), pixels(size_t(w) * size_t(h), fill) {}
    uint8_t& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
    uint8_t at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

// Quantisation used by the writers: clamp to [0, 1] (NaN -> 0), round to 0..max_value.
uint16_t quantize(float value, uint16_t max_value);

// Straight (un-premultiplied) RGBA quantised to 8 or 16 bits, row 0 first: what the files
// hold. bits is 8 or 16; 8-bit samples are stored one per uint16 too.
std::vector<uint16_t> straight_rgba(const Image& image, int bits);

// The image over its black background, as the viewer shows it: the premultiplied colour as it
// is, alpha 1. Files of it keep what straight alpha cannot hold (below).
Image opaque_over_black(const Image& image);

// Light a straight-alpha file (what PNG and TIFF with unassociated alpha hold) cannot keep:
// where the premultiplied colour exceeds alpha (glowing material that absorbs little or
// nothing: vvis's box materials emit independently of their absorption), the file's colour
// is clipped at 1, and where alpha is 0 it is lost. pixels: those exceeding alpha by more
// than 1/255 in some channel; fraction: the colour above alpha over all colour (RGB sums).
// opaque_over_black keeps all of it.
struct StraightAlphaLoss {
    int64_t pixels = 0;
    double fraction = 0;
};
StraightAlphaLoss straight_alpha_loss(const Image& image);

// Chooses by extension: .png (bits must be 8), .tif/.tiff (bits 8 or 16). An unknown
// extension or an unsupported bit depth is an InputError naming the path and the field.
void write_image(const Image& image, const std::string& path, int bits = 8);
void write_png(const Image& image, const std::string& path);
void write_tiff(const Image& image, const std::string& path, int bits);
void write_png_grey8(const Grey8Image& image, const std::string& path);

// Reads a .png (8/16 bit) or .tif/.tiff (8/16 bit grey, RGB, RGBA) into premultiplied
// floats (image_read.cpp).
Image read_image(const std::string& path);

}  // namespace vvis
