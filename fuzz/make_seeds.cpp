// Writes the seed corpora of the fuzz targets: small valid files in every variant each
// reader supports, made by vvis's own writers (and libtiff), plus the shared sample files
// (../shared/data) and the bundled sample, cut to at most kMaxSeed bytes. Nothing binary is
// committed; run-smoke.sh calls this before fuzzing.
//
//   make_seeds OUT_DIR SOURCE_DIR SHARED_DATA_DIR
#include <sys/stat.h>
#include <tiffio.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "classify/tf_xml.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"
#include "core/volume.h"

namespace {

using namespace vvis;

constexpr size_t kMaxSeed = 1 << 16;

std::string g_out, g_source, g_shared, g_tmp;

std::vector<uint8_t> read(const std::string& path, size_t max = SIZE_MAX) {
    std::ifstream f(path, std::ios::binary);
    std::vector<uint8_t> b((std::istreambuf_iterator<char>(f)), {});
    if (b.size() > max) b.resize(max);
    return b;
}

std::string text(const std::string& path) {
    const std::vector<uint8_t> b = read(path);
    return std::string(b.begin(), b.end());
}

int g_count = 0;
void seed(const std::string& target, const std::string& name, std::vector<uint8_t> bytes,
          size_t max = kMaxSeed) {
    if (bytes.size() > max) bytes.resize(max);
    const std::string dir = g_out + "/" + target;
    ::mkdir(dir.c_str(), 0755);
    std::ofstream f(dir + "/" + name, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    ++g_count;
}
void seed(const std::string& target, const std::string& name, const std::string& s) {
    seed(target, name, std::vector<uint8_t>(s.begin(), s.end()));
}

// A detached header with its data-file line renamed to data.raw, a NUL, then the data.
std::vector<uint8_t> detached(std::string header, const std::string& key,
                              const std::vector<uint8_t>& data) {
    const size_t at = header.find(key);
    if (at != std::string::npos) {
        const size_t eol = header.find('\n', at);
        header.replace(at, eol - at, key + "data.raw");
    }
    std::vector<uint8_t> out(header.begin(), header.end());
    out.push_back(0);
    out.insert(out.end(), data.begin(), data.end());
    return out;
}

Volume pattern(VoxelType type, Dims dims = {5, 4, 3}) {
    Volume v(dims, type, Spacing{0.5, 1.25, 3});
    for (size_t i = 0; i < v.byte_count(); ++i) v.bytes()[i] = uint8_t(i * 37 + 11);
    v.update_value_range();
    return v;
}

const VoxelType kTypes[] = {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16,
                            VoxelType::Float32};

void volume_seeds() {
    for (VoxelType t : kTypes) {
        const std::string n = voxel_type_name(t);
        const Volume v = pattern(t);
        io::write_dat(v, g_tmp + "/a.dat");
        seed("dat", n,
             detached(text(g_tmp + "/a.dat"), "ObjectFileName: ", read(g_tmp + "/a.raw")));
        if (t != VoxelType::UInt16) {
            io::write_fld(v, g_tmp + "/a.fld");
            seed("fld", n, read(g_tmp + "/a.fld"));
        }
        for (bool gz : {false, true}) {
            const std::string g = gz ? "-gzip" : "-raw";
            io::write_nrrd(v, g_tmp + "/a.nrrd", gz);
            seed("nrrd", n + g + "-attached", read(g_tmp + "/a.nrrd"));
            // A fresh pair each time: the writer refuses a b.raw that b.nhdr does not name
            // (left by the gzip round before it).
            for (const char* f : {"/b.nhdr", "/b.raw", "/b.raw.gz"})
                std::remove((g_tmp + f).c_str());
            io::write_nrrd(v, g_tmp + "/b.nhdr", gz);
            seed("nrrd", n + g + "-detached",
                 detached(text(g_tmp + "/b.nhdr"),
                          "data file: ", read(g_tmp + (gz ? "/b.raw.gz" : "/b.raw"))));
        }
        io::write_nifti(v, g_tmp + "/a.nii");
        seed("nifti", n, read(g_tmp + "/a.nii"));
        io::write_nifti(v, g_tmp + "/a.nii.gz");
        seed("nifti", n + "-gz", read(g_tmp + "/a.nii.gz"));
        io::write_metaimage(v, g_tmp + "/a.mha");
        seed("metaimage", n + "-local", read(g_tmp + "/a.mha"));
        io::write_metaimage(v, g_tmp + "/c.mhd");
        seed("metaimage", n + "-detached",
             detached(text(g_tmp + "/c.mhd"), "ElementDataFile = ", read(g_tmp + "/c.raw")));
        std::vector<uint8_t> raw = read(g_tmp + "/c.raw");
        const std::string desc = "5x4x3:" + n + ":little\n";
        raw.insert(raw.begin(), desc.begin(), desc.end());
        seed("raw", n, raw);
    }
    // MetaImage with a zlib/gzip stream, the writer never makes one.
    const Volume v16 = pattern(VoxelType::UInt16);
    const std::vector<uint8_t> packed = io::gzip(v16.bytes(), v16.byte_count());
    std::string mha =
        "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nElementType = MET_USHORT\n"
        "CompressedData = True\nCompressedDataSize = " +
        std::to_string(packed.size()) + "\nElementDataFile = LOCAL\n";
    std::vector<uint8_t> m(mha.begin(), mha.end());
    m.insert(m.end(), packed.begin(), packed.end());
    seed("metaimage", "uint16-compressed", m);

    io::write_den(pattern(VoxelType::UInt8), g_tmp + "/a.den");
    seed("den", "uint8", read(g_tmp + "/a.den"));
}

void pvm_seeds() {
#ifdef VVIS_FUZZ_HAVE_PVM
    for (VoxelType t : {VoxelType::UInt8, VoxelType::UInt16}) {
        for (bool dds : {false, true}) {
            io::write_pvm(pattern(t, {9, 7, 5}), g_tmp + "/a.pvm", dds);
            seed("pvm", std::string(voxel_type_name(t)) + (dds ? "-dds" : "-raw"),
                 read(g_tmp + "/a.pvm"));
        }
    }
#endif
}

void write_tiff(const std::string& path, int pages, uint16_t bits, uint16_t format,
                uint16_t compression, bool tiled) {
    TIFF* tif = TIFFOpen(path.c_str(), "w");
    if (!tif) return;
    const uint32_t w = 20, h = 18;
    for (int p = 0; p < pages; ++p) {
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, w);
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, h);
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, bits);
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, uint16_t(1));
        TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, format);
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
        TIFFSetField(tif, TIFFTAG_COMPRESSION, compression);
        if (pages > 1) TIFFSetField(tif, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE);
        const size_t bps = bits / 8;
        std::vector<uint8_t> image(w * h * bps);
        for (size_t i = 0; i < image.size(); ++i) image[i] = uint8_t(i * 7 + p);
        if (tiled) {
            TIFFSetField(tif, TIFFTAG_TILEWIDTH, uint32_t(16));
            TIFFSetField(tif, TIFFTAG_TILELENGTH, uint32_t(16));
            std::vector<uint8_t> tile(16 * 16 * bps, 0);
            for (uint32_t y0 = 0; y0 < h; y0 += 16)
                for (uint32_t x0 = 0; x0 < w; x0 += 16)
                    TIFFWriteTile(tif, tile.data(), x0, y0, 0, 0);
        } else {
            TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, uint32_t(5));
            for (uint32_t y = 0; y < h; ++y)
                TIFFWriteScanline(tif, image.data() + y * w * bps, y, 0);
        }
        TIFFWriteDirectory(tif);
    }
    TIFFClose(tif);
}

void tiff_seeds() {
    struct Case {
        const char* name;
        int pages;
        uint16_t bits, format, compression;
        bool tiled;
    };
    const Case cases[] = {
        {"u8-strips", 1, 8, SAMPLEFORMAT_UINT, COMPRESSION_NONE, false},
        {"u16-multipage", 3, 16, SAMPLEFORMAT_UINT, COMPRESSION_NONE, false},
        {"i16-lzw", 2, 16, SAMPLEFORMAT_INT, COMPRESSION_LZW, false},
        {"u8-deflate", 2, 8, SAMPLEFORMAT_UINT, COMPRESSION_ADOBE_DEFLATE, false},
        {"u8-packbits", 1, 8, SAMPLEFORMAT_UINT, COMPRESSION_PACKBITS, false},
        {"u8-tiled", 1, 8, SAMPLEFORMAT_UINT, COMPRESSION_NONE, true},
        {"u16-tiled-lzw", 2, 16, SAMPLEFORMAT_UINT, COMPRESSION_LZW, true},
    };
    TIFFSetWarningHandler(nullptr);
    for (const Case& c : cases) {
        write_tiff(g_tmp + "/a.tif", c.pages, c.bits, c.format, c.compression, c.tiled);
        seed("tiff", c.name, read(g_tmp + "/a.tif"));
    }
}

void tf_seeds() {
    const std::string doc = text(g_source + "/docs/transfer-function.md");
    int k = 0;
    for (size_t at = doc.find("<vvis-transfer-function"); at != std::string::npos;
         at = doc.find("<vvis-transfer-function", at + 1)) {
        const size_t end = doc.find("</vvis-transfer-function>", at);
        if (end == std::string::npos) break;
        seed("tf_xml", "doc-" + std::to_string(k++),
             doc.substr(at, end - at + std::string("</vvis-transfer-function>").size()));
    }
    seed("tf_xml", "triangle",
         "<?xml version=\"1.0\"?>\n<vvis-transfer-function version=\"1\">\n"
         "  <triangle description=\"bone\" density=\"0.7\" half-width=\"0.1\" "
         "gradient-min=\"0.1\" gradient-max=\"0.9\" ramp=\"linear\">\n"
         "    <color r=\"1\" g=\"0.9\" b=\"0.8\"/>\n    <opacity value=\"0.5\"/>\n"
         "    <shading ambient=\"0.1\" diffuse=\"0.7\" specular=\"0.2\" exponent=\"20\"/>\n"
         "  </triangle>\n</vvis-transfer-function>\n");
}

void preferences_seeds() {
    seed("preferences", "defaults",
         "# vvis preferences (vvis manual chapter 5); written by the viewer\n"
         "texture_size_exponent = 8\nslices_exponent = 8\nimage_width = 0\n"
         "image_height = 0\npreview_size = 160\nstep = 1\nbrightness = 128\n"
         "renderer = raycast-1\n");
    seed("preferences", "edited",
         "  step=0.25\r\nbrightness = 300\nrenderer = shearwarp\n# comment\n\n"
         "texture_size_exponent = 10\nunknown = 1\nimage_width = 1024\nno equals sign\n");
}

void shared_seeds() {
    const std::string s = g_shared + "/";
    seed(
        "dat", "brainsmall",
        detached(text(s + "brainsmall.dat"), "ObjectFileName: ", read(s + "brainsmall.raw", 4096)));
    seed("dat", "sample",
         detached(text(g_source + "/data/brainsmall.dat"),
                  "ObjectFileName: ", read(g_source + "/data/brainsmall.raw", 4096)));
    seed("fld", "heart_ct", read(s + "heart_ct.fld"));
    seed("nrrd", "nut", detached(text(s + "nut.nhdr"), "data file: ", read(s + "nut.raw", 4096)));
    seed("nrrd", "h2o", read(s + "h2o_density_response.nrrd"));
    seed("nifti", "nibabel_be", read(s + "nibabel_anatomical_be.nii"));
    seed("nifti", "itk_t1_head", read(s + "itk_t1_head.nii.gz"));
    seed("metaimage", "dipy",
         detached(text(s + "dipy_aniso_brain.mhd"),
                  "ElementDataFile = ", read(s + "dipy_aniso_brain.raw", 4096)));
    seed("dicom", "brain_002", read(s + "dicom_brain_mr/brain_002.dcm"), size_t(1) << 18);
    seed("dicom", "brain_002-head", read(s + "dicom_brain_mr/brain_002.dcm", 4096));
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: make_seeds OUT_DIR SOURCE_DIR SHARED_DATA_DIR\n");
        return 2;
    }
    g_out = argv[1];
    g_source = argv[2];
    g_shared = argv[3];
    ::mkdir(g_out.c_str(), 0755);
    g_tmp = g_out + "/.tmp";
    ::mkdir(g_tmp.c_str(), 0755);
    try {
        volume_seeds();
        pvm_seeds();
        tiff_seeds();
        tf_seeds();
        preferences_seeds();
        shared_seeds();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "make_seeds: %s\n", e.what());
        return 1;
    }
    (void)!std::system(("rm -rf '" + g_tmp + "'").c_str());
    std::printf("make_seeds: %d seeds in %s\n", g_count, g_out.c_str());
    return 0;
}
