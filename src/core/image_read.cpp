// Reading images back (vvis compare, tests): PNG through stb_image (8 and 16 bit) and
// RGBA/RGB/grey TIFF through libtiff (8 and 16 bit, contiguous). Files hold straight
// alpha (image.h); the Image gets premultiplied colour.
#include <stb/stb_image.h>
#include <tiffio.h>

#include <memory>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "core/io/io_util.h"

namespace vvis {

namespace {

Image from_straight(int w, int h, int channels, const std::vector<double>& v) {
    Image img(w, h);
    for (size_t p = 0; p < img.pixel_count(); ++p) {
        const double* s = &v[p * size_t(channels)];
        double r, g, b, a = 1;
        if (channels <= 2) {
            r = g = b = s[0];
            if (channels == 2) a = s[1];
        } else {
            r = s[0], g = s[1], b = s[2];
            if (channels == 4) a = s[3];
        }
        float* o = &img.rgba[4 * p];
        o[0] = float(r * a), o[1] = float(g * a), o[2] = float(b * a), o[3] = float(a);
    }
    return img;
}

Image read_png(const std::string& path) {
    io::file_size(path);
    int w = 0, h = 0, n = 0;
    const bool sixteen = stbi_is_16_bit(path.c_str());
    std::vector<double> v;
    if (sixteen) {
        std::unique_ptr<stbi_us, void (*)(void*)> data(stbi_load_16(path.c_str(), &w, &h, &n, 0),
                                                       stbi_image_free);
        if (!data)
            throw InputError(path, "PNG", std::string("cannot decode: ") + stbi_failure_reason());
        v.resize(size_t(w) * size_t(h) * size_t(n));
        for (size_t i = 0; i < v.size(); ++i) v[i] = data.get()[i] / 65535.0;
    } else {
        std::unique_ptr<stbi_uc, void (*)(void*)> data(stbi_load(path.c_str(), &w, &h, &n, 0),
                                                       stbi_image_free);
        if (!data)
            throw InputError(path, "PNG", std::string("cannot decode: ") + stbi_failure_reason());
        v.resize(size_t(w) * size_t(h) * size_t(n));
        for (size_t i = 0; i < v.size(); ++i) v[i] = data.get()[i] / 255.0;
    }
    return from_straight(w, h, n, v);
}

Image read_tiff_image(const std::string& path) {
    io::file_size(path);
    TIFFSetWarningHandler(nullptr);
    std::unique_ptr<TIFF, void (*)(TIFF*)> tif(TIFFOpen(path.c_str(), "r"), TIFFClose);
    if (!tif) throw InputError(path, "TIFF", "cannot open as TIFF");
    uint32_t w = 0, h = 0;
    uint16_t bits = 8, spp = 1, planar = PLANARCONFIG_CONTIG;
    TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &w);
    TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &h);
    TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bits);
    TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(tif.get(), TIFFTAG_PLANARCONFIG, &planar);
    if ((bits != 8 && bits != 16) || spp < 1 || spp > 4 || planar != PLANARCONFIG_CONTIG ||
        w == 0 || h == 0 || w > 65536 || h > 65536)
        throw InputError(path, "BitsPerSample",
                         "needs an 8- or 16-bit contiguous grey, RGB or RGBA image");
    std::vector<uint8_t> row(size_t(TIFFScanlineSize(tif.get())));
    if (row.size() < size_t(w) * spp * (bits / 8))
        throw InputError(path, "ImageWidth", "scanline too short");
    std::vector<double> v(size_t(w) * h * spp);
    const double max = bits == 8 ? 255.0 : 65535.0;
    for (uint32_t y = 0; y < h; ++y) {
        if (TIFFReadScanline(tif.get(), row.data(), y, 0) < 0)
            throw InputError(path, "row " + std::to_string(y), "cannot decode");
        for (size_t i = 0; i < size_t(w) * spp; ++i)
            v[size_t(y) * w * spp + i] =
                (bits == 8 ? row[i] : reinterpret_cast<const uint16_t*>(row.data())[i]) / max;
    }
    return from_straight(int(w), int(h), spp, v);
}

}  // namespace

Image read_image(const std::string& path) {
    if (io::iends_with(path, ".png")) return read_png(path);
    if (io::iends_with(path, ".tif") || io::iends_with(path, ".tiff")) return read_tiff_image(path);
    throw InputError(path, "extension", "needs .png, .tif or .tiff");
}

}  // namespace vvis
