// TIFF import with libtiff: a stack of single-image files or one multi-page file becomes
// one volume, one image (directory) per z slice, in natural file-name order and then page
// order. Image row 0 (the top, for the default Orientation) becomes y = 0.
//
// Supported: SamplesPerPixel 1, BitsPerSample 8 (uint8) or 16 (uint16; int16 when
// SampleFormat is signed), strips or tiles, any compression libtiff decodes.
// PhotometricInterpretation min-is-black or min-is-white; min-is-white values are kept as
// stored (not inverted), so the voxels are exactly the file's samples. Reduced-resolution
// subfiles (thumbnails) are skipped. All slices must share width, height and sample type.
//
// libtiff reports problems through handlers; they are captured per file (and the global
// handlers silenced while reading) and become InputErrors naming the file.
#include <tiffio.h>

#include <algorithm>
#include <cctype>
#include <cstdarg>
#include <cstring>
#include <memory>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"
#include "core/progress.h"

namespace vvis::io {

namespace {

// The last message libtiff reported on this thread.
thread_local std::string g_tiff_message;

void capture_global(const char* module, const char* format, va_list args) {
    char buf[1024];
    std::vsnprintf(buf, sizeof buf, format, args);
    g_tiff_message = std::string(module ? module : "libtiff") + ": " + buf;
}

void ignore_global(const char*, const char*, va_list) {}

int capture_error(TIFF*, void*, const char* module, const char* format, va_list args) {
    capture_global(module, format, args);
    return 1;  // handled: do not call the global handler
}

int ignore_warning(TIFF*, void*, const char*, const char*, va_list) {
    return 1;
}

// Silences libtiff's stderr output while a series is read and restores the handlers after.
class TiffHandlerScope {
  public:
    TiffHandlerScope()
        : error_(TIFFSetErrorHandler(capture_global)),
          warning_(TIFFSetWarningHandler(ignore_global)) {}
    ~TiffHandlerScope() {
        TIFFSetErrorHandler(error_);
        TIFFSetWarningHandler(warning_);
    }
    TiffHandlerScope(const TiffHandlerScope&) = delete;
    TiffHandlerScope& operator=(const TiffHandlerScope&) = delete;

  private:
    TIFFErrorHandler error_;
    TIFFErrorHandler warning_;
};

struct TiffCloser {
    void operator()(TIFF* t) const {
        if (t) TIFFClose(t);
    }
};
using TiffPtr = std::unique_ptr<TIFF, TiffCloser>;

std::string last_message() {
    return g_tiff_message.empty() ? std::string("libtiff reported an error") : g_tiff_message;
}

TiffPtr open_tiff(const std::string& path) {
    (void)file_size(path);  // a clear error for a missing file or a directory
    g_tiff_message.clear();
    TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
    TIFFOpenOptionsSetErrorHandlerExtR(options, capture_error, nullptr);
    TIFFOpenOptionsSetWarningHandlerExtR(options, ignore_warning, nullptr);
    TiffPtr tif(TIFFOpenExt(path.c_str(), "r", options));
    TIFFOpenOptionsFree(options);
    if (!tif) throw InputError(path, "TIFF", "cannot read as TIFF: " + last_message());
    return tif;
}

// The sample layout of one image (directory), checked against what vvis supports.
struct SliceInfo {
    uint32_t width = 0, height = 0;
    uint16_t bits = 0;
    VoxelType type = VoxelType::UInt8;
};

std::string page_name(const std::string& path, int page) {
    return page == 0 ? path : path + " (page " + std::to_string(page + 1) + ")";
}

bool is_reduced_image(TIFF* tif) {
    uint32_t subfile = 0;
    return TIFFGetField(tif, TIFFTAG_SUBFILETYPE, &subfile) && (subfile & FILETYPE_REDUCEDIMAGE);
}

SliceInfo slice_info(TIFF* tif, const std::string& name) {
    SliceInfo info;
    uint16_t samples = 1, format = SAMPLEFORMAT_UINT, photometric = PHOTOMETRIC_MINISBLACK;
    uint32_t depth = 1;
    if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &info.width) || info.width == 0)
        throw InputError(name, "ImageWidth", "missing or zero");
    if (!TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &info.height) || info.height == 0)
        throw InputError(name, "ImageLength", "missing or zero");
    TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &info.bits);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &samples);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
    TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric);
    TIFFGetField(tif, TIFFTAG_IMAGEDEPTH, &depth);

    if (samples != 1)
        throw InputError(name, "SamplesPerPixel",
                         "expected 1 (greyscale), got " + std::to_string(samples));
    if (photometric != PHOTOMETRIC_MINISBLACK && photometric != PHOTOMETRIC_MINISWHITE)
        throw InputError(
            name, "PhotometricInterpretation",
            "expected min-is-black (1) or min-is-white (0), got " + std::to_string(photometric));
    if (depth != 1)
        throw InputError(name, "ImageDepth", "expected 1, got " + std::to_string(depth));
    if (info.bits == 8 && format == SAMPLEFORMAT_UINT) {
        info.type = VoxelType::UInt8;
    } else if (info.bits == 16 && format == SAMPLEFORMAT_UINT) {
        info.type = VoxelType::UInt16;
    } else if (info.bits == 16 && format == SAMPLEFORMAT_INT) {
        info.type = VoxelType::Int16;
    } else if (info.bits != 8 && info.bits != 16) {
        throw InputError(name, "BitsPerSample",
                         "expected 8 or 16, got " + std::to_string(info.bits));
    } else {
        throw InputError(name, "SampleFormat",
                         "expected unsigned integers (or signed 16-bit), got SampleFormat " +
                             std::to_string(format) + " with " + std::to_string(info.bits) +
                             " bits");
    }
    return info;
}

// Bytes of samples the image's strips or tiles hold in the file; for uncompressed data they
// must cover the image, for compressed data they bound what the image can decode to.
uint64_t stored_bytes(TIFF* tif, const std::string& name, uint64_t file_bytes) {
    const bool tiled = TIFFIsTiled(tif);
    const uint32_t n = tiled ? TIFFNumberOfTiles(tif) : TIFFNumberOfStrips(tif);
    uint64_t total = 0;
    for (uint32_t i = 0; i < n; ++i) {
        const uint64_t offset = TIFFGetStrileOffset(tif, i);
        const uint64_t count = TIFFGetStrileByteCount(tif, i);
        if (offset > file_bytes || count > file_bytes - offset)
            throw InputError(name, tiled ? "TileOffsets" : "StripOffsets",
                             "data block " + std::to_string(i) + " lies beyond the end of the " +
                                 std::to_string(file_bytes) + "-byte file");
        total += count;
    }
    return total;
}

// Copies one image into slice (width*height samples of bytes_per_sample each, row 0 first).
void read_image(TIFF* tif, const SliceInfo& info, const std::string& name, uint8_t* slice) {
    const size_t bps = info.bits / 8;
    const size_t row_bytes = size_t(info.width) * bps;
    if (TIFFIsTiled(tif)) {
        uint32_t tw = 0, th = 0;
        if (!TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tw) ||
            !TIFFGetField(tif, TIFFTAG_TILELENGTH, &th) || tw == 0 || th == 0)
            throw InputError(name, "TileWidth", "missing or zero");
        const tmsize_t tile_size = TIFFTileSize(tif);
        if (tile_size <= 0 || uint64_t(tile_size) < uint64_t(tw) * th * bps)
            throw InputError(name, "TileWidth", "inconsistent tile size: " + last_message());
        std::vector<uint8_t> tile(static_cast<size_t>(tile_size));
        for (uint32_t y0 = 0; y0 < info.height; y0 += th) {
            for (uint32_t x0 = 0; x0 < info.width; x0 += tw) {
                const uint32_t index = TIFFComputeTile(tif, x0, y0, 0, 0);
                if (TIFFReadEncodedTile(tif, index, tile.data(), tile_size) < 0)
                    throw InputError(
                        name, "TIFF",
                        "cannot decode tile " + std::to_string(index) + ": " + last_message());
                const uint32_t w = std::min(tw, info.width - x0);
                const uint32_t h = std::min(th, info.height - y0);
                for (uint32_t r = 0; r < h; ++r)
                    std::memcpy(slice + (size_t(y0 + r) * info.width + x0) * bps,
                                tile.data() + size_t(r) * tw * bps, size_t(w) * bps);
            }
        }
        return;
    }
    uint32_t rows_per_strip = info.height;
    TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &rows_per_strip);
    rows_per_strip = std::max<uint32_t>(1, std::min(rows_per_strip, info.height));
    if (uint64_t(TIFFScanlineSize64(tif)) != row_bytes)
        throw InputError(name, "BitsPerSample",
                         "unexpected scanline size " + std::to_string(TIFFScanlineSize64(tif)));
    const uint32_t strips = TIFFNumberOfStrips(tif);
    for (uint32_t s = 0; s < strips; ++s) {
        const uint64_t y0 = uint64_t(s) * rows_per_strip;
        if (y0 >= info.height) break;
        const uint64_t rows = std::min<uint64_t>(rows_per_strip, info.height - y0);
        const tmsize_t want = tmsize_t(rows * row_bytes);
        const tmsize_t got = TIFFReadEncodedStrip(tif, s, slice + y0 * row_bytes, want);
        if (got != want)
            throw InputError(name, "TIFF",
                             "cannot decode strip " + std::to_string(s) + ": " +
                                 (got < 0 ? last_message()
                                          : "got " + std::to_string(got) + " of " +
                                                std::to_string(want) + " bytes"));
    }
}

struct Page {
    size_t file;
    tdir_t directory;
};

}  // namespace

bool natural_less(const std::string& a, const std::string& b) {
    size_t i = 0, j = 0;
    const auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
    while (i < a.size() && j < b.size()) {
        if (digit(a[i]) && digit(b[j])) {
            // Compare digit runs by value: skip leading zeros, then longer is larger.
            size_t ia = i, jb = j;
            while (ia < a.size() && a[ia] == '0') ++ia;
            while (jb < b.size() && b[jb] == '0') ++jb;
            size_t ea = ia, eb = jb;
            while (ea < a.size() && digit(a[ea])) ++ea;
            while (eb < b.size() && digit(b[eb])) ++eb;
            if (ea - ia != eb - jb) return ea - ia < eb - jb;
            const int c = a.compare(ia, ea - ia, b, jb, eb - jb);
            if (c != 0) return c < 0;
            i = ea;
            j = eb;
        } else {
            if (a[i] != b[j])
                return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
            ++i;
            ++j;
        }
    }
    if (i < a.size() || j < b.size()) return j < b.size();
    return a < b;  // equal by value ("a01" vs "a1"): keep a strict order
}

Volume read_tiff_series(const std::vector<std::string>& paths, const Spacing& spacing) {
    if (paths.empty()) throw InputError("", "paths", "no TIFF files given");
    std::vector<std::string> files = paths;
    std::stable_sort(files.begin(), files.end(), natural_less);
    check_spacing(spacing, files[0], "spacing");

    TiffHandlerScope quiet;

    // Pass 1: every header, checked against the first slice and the file sizes, before
    // anything is allocated.
    std::vector<Page> pages;
    SliceInfo first;
    std::string first_name;
    for (size_t f = 0; f < files.size(); ++f) {
        const std::string& path = files[f];
        const uint64_t file_bytes = file_size(path);
        TiffPtr tif = open_tiff(path);
        int page = 0;
        do {
            const std::string name = page_name(path, page);
            if (!is_reduced_image(tif.get())) {
                const SliceInfo info = slice_info(tif.get(), name);
                if (pages.empty()) {
                    first = info;
                    first_name = name;
                } else if (info.width != first.width) {
                    throw InputError(name, "ImageWidth",
                                     "expected " + std::to_string(first.width) + " as in " +
                                         first_name + ", got " + std::to_string(info.width));
                } else if (info.height != first.height) {
                    throw InputError(name, "ImageLength",
                                     "expected " + std::to_string(first.height) + " as in " +
                                         first_name + ", got " + std::to_string(info.height));
                } else if (info.bits != first.bits) {
                    throw InputError(name, "BitsPerSample",
                                     "expected " + std::to_string(first.bits) + " as in " +
                                         first_name + ", got " + std::to_string(info.bits));
                } else if (info.type != first.type) {
                    throw InputError(name, "SampleFormat",
                                     std::string("expected ") + voxel_type_name(first.type) +
                                         " as in " + first_name + ", got " +
                                         voxel_type_name(info.type));
                }
                const uint64_t need = uint64_t(info.width) * info.height * (info.bits / 8);
                const uint64_t stored = stored_bytes(tif.get(), name, file_bytes);
                uint16_t compression = COMPRESSION_NONE;
                TIFFGetFieldDefaulted(tif.get(), TIFFTAG_COMPRESSION, &compression);
                // Uncompressed strips must hold the image; compressed ones are bounded by a
                // generous expansion ratio so that a lying header cannot allocate gigabytes.
                const uint64_t limit = compression == COMPRESSION_NONE ? stored : stored * 65536;
                if (need > limit)
                    throw InputError(
                        name, compression == COMPRESSION_NONE ? "StripByteCounts" : "Compression",
                        "the image needs " + std::to_string(need) +
                            " bytes, its data blocks hold " + std::to_string(stored));
                pages.push_back({f, TIFFCurrentDirectory(tif.get())});
            }
            if (TIFFLastDirectory(tif.get())) break;
            ++page;
            if (!TIFFReadDirectory(tif.get()))
                throw InputError(page_name(path, page), "TIFF",
                                 "cannot read the image directory: " + last_message());
        } while (true);
    }
    if (pages.empty()) throw InputError(files[0], "TIFF", "holds no full-resolution image");

    const Dims dims{first.width, first.height, int64_t(pages.size())};
    const int64_t count = checked_voxel_count(dims, first.type, files[0], "ImageWidth ImageLength");
    check_memory(uint64_t(count) * voxel_bytes(first.type), files[0], "ImageWidth ImageLength");
    Volume vol(dims, first.type, spacing);
    const size_t slice_bytes = size_t(first.width) * first.height * voxel_bytes(first.type);

    // Pass 2: the samples, in native byte order (libtiff swaps 16-bit samples itself).
    TiffPtr tif;
    size_t open_file = SIZE_MAX;
    Progress progress("TIFF slices", int64_t(pages.size()));
    for (size_t k = 0; k < pages.size(); ++k, progress.advance()) {
        const Page& p = pages[k];
        if (p.file != open_file) {
            tif = open_tiff(files[p.file]);
            open_file = p.file;
        }
        const std::string name = page_name(files[p.file], int(p.directory));
        if (!TIFFSetDirectory(tif.get(), p.directory))
            throw InputError(name, "TIFF", "cannot reopen the image: " + last_message());
        read_image(tif.get(), slice_info(tif.get(), name), name, vol.bytes() + k * slice_bytes);
    }
    vol.update_value_range();
    vol.format = "tiff";
    vol.source = files[0];
    vol.files = files;
    return vol;
}

}  // namespace vvis::io
