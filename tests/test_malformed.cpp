// The malformed-file corpus (issue 9): hand-made bad files, generated here at test time
// from valid ones written by vvis's own writers and then cut, patched or replaced (no
// binary blobs are committed; directories, symlink loops and device files have to be made
// at run time anyway). Each case runs `vvis info FILE` (`vvis tf validate` for transfer
// functions) and expects exit status 2 with a message that names the file and the field.
//
// Kinds of damage: empty files, truncation at every header boundary, wrong magic, lying
// dimensions (including a 100000^3 header that must be refused at once), absurd and NaN
// spacing, bad gzip, a data file that is a directory, a device or a symlink loop, and
// broken or non-UTF-8 XML.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <cstring>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "core/io/formats.h"
#include "core/io/io_util.h"
#include "test_util.h"

namespace vvis {
namespace {

using Bytes = std::vector<uint8_t>;

// A folder for one case's files.
struct Files {
    const test::TempDir& dir;
    std::string at(const std::string& name) const { return dir.file(name); }
    void put(const std::string& name, const Bytes& b) const {
        test::write_binary(at(name), b.data(), b.size());
    }
    void put(const std::string& name, const std::string& s) const { test::write_text(at(name), s); }
    void link(const std::string& name, const std::string& target) const {
        ASSERT_EQ(::symlink(target.c_str(), at(name).c_str()), 0) << name;
    }
    void sparse(const std::string& name, uint64_t size) const {
        put(name, "");
        ASSERT_EQ(::truncate(at(name).c_str(), off_t(size)), 0) << "cannot make a sparse " << name;
    }
    void folder(const std::string& name) const { ASSERT_EQ(::mkdir(at(name).c_str(), 0755), 0); }
    // The bytes a vvis writer makes for a small pattern volume.
    Bytes written(const std::string& name, VoxelType type = VoxelType::UInt8) const {
        const Volume v = test::pattern_volume(type);
        const std::string p = at(".w-" + name);
        if (io::iends_with(name, ".nii") || io::iends_with(name, ".nii.gz"))
            io::write_nifti(v, p + (io::iends_with(name, ".gz") ? ".nii.gz" : ".nii"));
        else if (io::iends_with(name, ".fld"))
            io::write_fld(v, p + ".fld");
        else if (io::iends_with(name, ".den"))
            io::write_den(v, p + ".den");
        else if (io::iends_with(name, ".mha"))
            io::write_metaimage(v, p + ".mha");
        else if (io::iends_with(name, ".pvm"))
            io::write_pvm(v, p + ".pvm");
        else
            io::write_nrrd(v, p + ".nrrd", io::iends_with(name, ".gz.nrrd"));
        const std::string ext = io::iends_with(name, ".nii.gz")    ? ".nii.gz"
                                : io::iends_with(name, ".gz.nrrd") ? ".nrrd"
                                                                   : name.substr(name.rfind('.'));
        return test::read_binary(p + ext);
    }
};

Bytes cut(Bytes b, size_t n) {
    b.resize(std::min(n, b.size()));
    return b;
}
std::string cut(const std::string& s, size_t n) {
    return s.substr(0, std::min(n, s.size()));
}
template <class T>
Bytes patch(Bytes b, size_t offset, T value) {
    std::memcpy(b.data() + offset, &value, sizeof value);  // little-endian host (CI)
    return b;
}
std::string replace(std::string s, const std::string& from, const std::string& to) {
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
}
Bytes bytes(const std::string& s) {
    return Bytes(s.begin(), s.end());
}
Bytes join(const std::string& header, const Bytes& data) {
    Bytes b = bytes(header);
    b.insert(b.end(), data.begin(), data.end());
    return b;
}

// Valid headers the cases damage.
const std::string kDat =
    "ObjectFileName: a.raw\nResolution: 5 4 3\nSliceThickness: 1 1 2\nFormat: UCHAR\n";
const std::string kNhdr =
    "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 5 4 3\nspacings: 1 1 2\nencoding: raw\n"
    "data file: a.raw\n";
const std::string kNrrdAttached =
    "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 5 4 3\nencoding: raw\n\n";
const std::string kMhd =
    "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nElementSpacing = 1 1 2\n"
    "ElementType = MET_UCHAR\nElementDataFile = a.raw\n";
const std::string kFld =
    "# AVS field file\nndim=3\ndim1=5\ndim2=4\ndim3=3\nnspace=3\nveclen=1\ndata=byte\n"
    "field=uniform\n";
const std::string kTf =
    "<vvis-transfer-function version=\"1\">\n  <box description=\"skin\">\n"
    "    <density min=\"0.2\" max=\"0.4\"/>\n    <absorptivity value=\"0.5\"/>\n  </box>\n"
    "</vvis-transfer-function>\n";
const Bytes kVoxels(60, 7);  // 5 x 4 x 3 uint8

// NIfTI-1 header offsets (nifti.cpp).
constexpr size_t kNiiDim = 40, kNiiPixdim = 76, kNiiVoxOffset = 108, kNiiMagic = 344;

struct Case {
    std::string name;   // the test's name
    std::string file;   // the path given to vvis, in the case's folder
    std::string field;  // what the message must name besides the file
    std::function<void(const Files&)> make;
    bool tf = false;  // vvis tf validate instead of vvis info
};

std::vector<Case> cases() {
    std::vector<Case> c;
    const auto add = [&](std::string name, std::string file, std::string field,
                         std::function<void(const Files&)> make, bool tf = false) {
        c.push_back({std::move(name), std::move(file), std::move(field), std::move(make), tf});
    };

    // ---- empty files ----
    for (const char* ext :
         {"dat", "fld", "nrrd", "nhdr", "nii", "mhd", "mha", "den", "tif", "pvm"}) {
        const std::string f = std::string("empty.") + ext;
        const std::string field = std::strcmp(ext, "dat") == 0   ? "ObjectFileName"
                                  : std::strcmp(ext, "fld") == 0 ? "header"
                                  : std::strcmp(ext, "nii") == 0 ? "sizeof_hdr"
                                  : std::strcmp(ext, "mhd") == 0 || std::strcmp(ext, "mha") == 0
                                      ? "ElementDataFile"
                                  : std::strcmp(ext, "den") == 0 ? "header"
                                  : std::strcmp(ext, "tif") == 0 ? "TIFF"
                                                                 : "magic";
        add(std::string("Empty_") + ext, f, field, [f](const Files& d) { d.put(f, ""); });
    }
    add(
        "Empty_TfXml", "empty.xml", "line 1", [](const Files& d) { d.put("empty.xml", ""); }, true);

    // ---- wrong magic ----
    add("Magic_NrrdVersion", "a.nrrd", "magic",
        [](const Files& d) { d.put("a.nrrd", replace(kNrrdAttached, "NRRD0004", "NRRD0009")); });
    add("Magic_NrrdLetters", "a.nrrd", "magic",
        [](const Files& d) { d.put("a.nrrd", replace(kNrrdAttached, "NRRD", "XRRD")); });
    add("Magic_NiftiSizeofHdr", "a.nii", "sizeof_hdr",
        [](const Files& d) { d.put("a.nii", patch<int32_t>(d.written("a.nii"), 0, 349)); });
    add("Magic_Nifti2", "a.nii", "sizeof_hdr",
        [](const Files& d) { d.put("a.nii", patch<int32_t>(d.written("a.nii"), 0, 540)); });
    add("Magic_NiftiPair", "a.nii", "magic", [](const Files& d) {
        d.put("a.nii", patch<uint32_t>(d.written("a.nii"), kNiiMagic, 0x0031696e));  // "ni1\0"
    });
    add("Magic_NiftiGarbage", "a.nii", "magic", [](const Files& d) {
        d.put("a.nii", patch<uint32_t>(d.written("a.nii"), kNiiMagic, 0x217a7978));
    });
    add("Magic_Den", "a.den", "map_version",
        [](const Files& d) { d.put("a.den", patch<uint16_t>(d.written("a.den"), 0, 7)); });
    add("Magic_Fld", "a.fld", "header",
        [](const Files& d) { d.put("a.fld", replace(kFld, "# AVS", "# XYZ") + "\f\f"); });
    add("Magic_Tiff", "a.tif", "TIFF", [](const Files& d) {
        d.put("a.tif", std::string("II*\0\x10\0\0\0garbage-garbage-garbage", 30));
    });
    add("Magic_Pvm", "a.pvm", "magic",
        [](const Files& d) { d.put("a.pvm", "PVM9\n5 4 3\n1\n" + std::string(60, 'x')); });
    add(
        "Magic_TfRoot", "a.xml", "<transfer-function>",
        [](const Files& d) { d.put("a.xml", "<transfer-function version=\"1\"/>\n"); }, true);

    // ---- truncation at every header boundary ----
    add("Truncated_NiftiInHeader", "a.nii", "sizeof_hdr",
        [](const Files& d) { d.put("a.nii", cut(d.written("a.nii"), 100)); });
    add("Truncated_NiftiAfterHeader", "a.nii", "dim",
        [](const Files& d) { d.put("a.nii", cut(d.written("a.nii"), 348)); });
    add("Truncated_NiftiInData", "a.nii", "dim",
        [](const Files& d) { d.put("a.nii", cut(d.written("a.nii"), 352 + 30)); });
    add("Truncated_NiftiGzip", "a.nii.gz", "gzip", [](const Files& d) {
        const Bytes b = d.written("a.nii.gz");
        d.put("a.nii.gz", cut(b, b.size() - 12));  // the header survives, the data does not
    });
    add("Truncated_DenInHeader", "a.den", "header",
        [](const Files& d) { d.put("a.den", cut(d.written("a.den"), 30)); });
    add("Truncated_DenAfterHeader", "a.den", "map_length",
        [](const Files& d) { d.put("a.den", cut(d.written("a.den"), 62)); });
    add("Truncated_DenInData", "a.den", "map_length",
        [](const Files& d) { d.put("a.den", cut(d.written("a.den"), 62 + 59)); });
    add("Truncated_FldInHeader", "a.fld", "header",
        [](const Files& d) { d.put("a.fld", cut(kFld, 40)); });
    add("Truncated_FldAfterHeader", "a.fld", "data",
        [](const Files& d) { d.put("a.fld", kFld + "\f\f"); });
    add("Truncated_FldInData", "a.fld", "data", [](const Files& d) {
        const Bytes b = d.written("a.fld");
        d.put("a.fld", cut(b, b.size() - 1));
    });
    add("Truncated_NrrdInMagic", "a.nrrd", "magic", [](const Files& d) { d.put("a.nrrd", "NRR"); });
    add("Truncated_NrrdInHeader", "a.nrrd", "data file",
        [](const Files& d) { d.put("a.nrrd", cut(kNrrdAttached, kNrrdAttached.size() - 1)); });
    add("Truncated_NrrdInData", "a.nrrd", "sizes",
        [](const Files& d) { d.put("a.nrrd", join(kNrrdAttached, cut(kVoxels, 59))); });
    add("Truncated_NrrdGzip", "a.nrrd", "data", [](const Files& d) {
        const Bytes b = d.written("a.gz.nrrd", VoxelType::Float32);
        d.put("a.nrrd", cut(b, b.size() - 12));
    });
    add("Truncated_NhdrBeforeSizes", "a.nhdr", "sizes", [](const Files& d) {
        d.put("a.nhdr", cut(kNhdr, kNhdr.find("sizes")));
        d.put("a.raw", kVoxels);
    });
    add("Truncated_DatRaw", "a.dat", "ObjectFileName", [](const Files& d) {
        d.put("a.dat", kDat);
        d.put("a.raw", cut(kVoxels, 59));
    });
    add("Truncated_DatBeforeResolution", "a.dat", "Resolution", [](const Files& d) {
        d.put("a.dat", cut(kDat, kDat.find("Resolution")));
        d.put("a.raw", kVoxels);
    });
    add("Truncated_MhaInData", "a.mha", "DimSize", [](const Files& d) {
        const Bytes b = d.written("a.mha");
        d.put("a.mha", cut(b, b.size() - 1));
    });
    add("Truncated_MhdBeforeDataFile", "a.mhd", "ElementDataFile",
        [](const Files& d) { d.put("a.mhd", cut(kMhd, kMhd.find("ElementDataFile"))); });
    add("Truncated_TiffHalf", "a.tif", "TIFF", [](const Files& d) {
        // A header that promises a directory beyond the end of the file.
        d.put("a.tif", std::string("II*\0\x00\x10\0\0", 8));
    });
    add("Truncated_PvmInHeader", "a.pvm", "components",
        [](const Files& d) { d.put("a.pvm", "PVM\n5 4 3\n"); });
    add("Truncated_PvmInData", "a.pvm", "data", [](const Files& d) {
        const Bytes b = d.written("a.pvm");
        d.put("a.pvm", cut(b, b.size() / 2));
    });
    add(
        "Truncated_TfXml", "a.xml", "line 3",
        [](const Files& d) { d.put("a.xml", cut(kTf, kTf.find("<density") + 12)); }, true);

    // ---- lying dimensions; 100000^3 is refused before anything is allocated ----
    add("Huge_Dat", "a.dat", "Resolution", [](const Files& d) {
        d.put("a.dat", replace(kDat, "5 4 3", "100000 100000 100000"));
        d.put("a.raw", kVoxels);
    });
    add("Huge_Nrrd", "a.nrrd", "sizes", [](const Files& d) {
        d.put("a.nrrd", join(replace(kNrrdAttached, "5 4 3", "100000 100000 100000"), kVoxels));
    });
    add("Huge_Mhd", "a.mhd", "DimSize", [](const Files& d) {
        d.put("a.mhd", replace(kMhd, "5 4 3", "100000 100000 100000"));
        d.put("a.raw", kVoxels);
    });
    add("Huge_Fld", "a.fld", "dim1 dim2 dim3", [](const Files& d) {
        d.put("a.fld",
              join(replace(replace(replace(kFld, "dim1=5", "dim1=100000"), "dim2=4", "dim2=100000"),
                           "dim3=3", "dim3=100000") +
                       "\f\f",
                   kVoxels));
    });
    add("Huge_Pvm", "a.pvm", "dimensions", [](const Files& d) {
        d.put("a.pvm", "PVM\n100000 100000 100000\n1\n" + std::string(60, 'x'));
    });
    add("Lying_DatBeyondFile", "a.dat", "ObjectFileName", [](const Files& d) {
        d.put("a.dat", replace(kDat, "5 4 3", "1000 1000 1000"));  // 1 GB promised, 60 held
        d.put("a.raw", kVoxels);
    });
    add("Lying_DatBeyondMemory", "a.dat", "Resolution", [](const Files& d) {
        // 2^36 float voxels (256 GiB) in a sparse raw file that holds them all: the file
        // check passes, the memory check must refuse before allocating.
        d.put("a.dat", replace(replace(kDat, "5 4 3", "4096 4096 4096"), "UCHAR", "FLOAT"));
        d.sparse("a.raw", uint64_t(1) << 38);
    });
    add("Lying_NrrdGzipRatio", "a.nrrd", "sizes", [](const Files& d) {
        const Bytes b = d.written("a.gz.nrrd");
        const std::string s(b.begin(), b.end());
        d.put("a.nrrd", replace(s, "sizes: 5 4 3", "sizes: 999 999 999"));
    });
    add("Lying_NiftiGzipRatio", "a.nii.gz", "dim", [](const Files& d) {
        Bytes h = d.written("a.nii");
        h = patch<int16_t>(patch<int16_t>(patch<int16_t>(h, kNiiDim + 2, 1000), kNiiDim + 4, 1000),
                           kNiiDim + 6, 1000);
        d.put("a.nii.gz", io::gzip(h.data(), h.size()));
    });
    add("Lying_MhaCompressed", "a.mha", "DimSize", [](const Files& d) {
        const Bytes packed = io::gzip(kVoxels.data(), kVoxels.size());
        d.put("a.mha",
              join(replace(replace(kMhd, "5 4 3", "2000 2000 2000"), "ElementDataFile = a.raw",
                           "CompressedData = True\n"
                           "ElementDataFile = LOCAL"),
                   packed));
    });
    add("Lying_NiftiNegativeDim", "a.nii", "dim", [](const Files& d) {
        d.put("a.nii", patch<int16_t>(d.written("a.nii"), kNiiDim + 4, -4));
    });
    add("Lying_NrrdZeroSize", "a.nrrd", "sizes", [](const Files& d) {
        d.put("a.nrrd", join(replace(kNrrdAttached, "5 4 3", "0 4 3"), kVoxels));
    });
    add("Lying_DatTwoNumbers", "a.dat", "Resolution", [](const Files& d) {
        d.put("a.dat", replace(kDat, "5 4 3", "5 4"));
        d.put("a.raw", kVoxels);
    });
    add("Lying_DenMapLength", "a.den", "map_length",
        [](const Files& d) { d.put("a.den", patch<int32_t>(d.written("a.den"), 58, 61)); });
    add("Lying_NiftiVoxOffset", "a.nii", "vox_offset", [](const Files& d) {
        d.put("a.nii", patch<float>(d.written("a.nii"), kNiiVoxOffset, 1e20f));
    });
    add("Lying_NrrdByteSkip", "a.nrrd", "sizes", [](const Files& d) {
        d.put("a.nrrd",
              join(replace(kNrrdAttached, "encoding: raw", "encoding: raw\nbyte skip: 100000"),
                   kVoxels));
    });
    add("Lying_NrrdLineSkip", "a.nhdr", "line skip", [](const Files& d) {
        d.put("a.nhdr", replace(kNhdr, "encoding: raw", "encoding: raw\nline skip: 1000"));
        d.put("a.raw", kVoxels);
    });
    add("Lying_MhdHeaderSize", "a.mhd", "DimSize", [](const Files& d) {
        d.put("a.mhd", replace(kMhd, "ElementDataFile", "HeaderSize = 1000000\nElementDataFile"));
        d.put("a.raw", kVoxels);
    });
    // libtiff may re-estimate a single strip's byte count: StripByteCounts or StripOffsets.
    add("Lying_TiffWidth", "a.tif", "Strip", [](const Files& d) {
        // An uncompressed 5x4 image whose header then claims 60000 columns.
        std::string t("II*\0\x08\0\0\0", 8);
        const auto entry = [&](uint16_t tag, uint16_t type, uint32_t count, uint32_t value) {
            t.append(reinterpret_cast<const char*>(&tag), 2);
            t.append(reinterpret_cast<const char*>(&type), 2);
            t.append(reinterpret_cast<const char*>(&count), 4);
            t.append(reinterpret_cast<const char*>(&value), 4);
        };
        const uint16_t n = 8;
        t.append(reinterpret_cast<const char*>(&n), 2);
        const uint32_t data_at = 8 + 2 + 8 * 12 + 4;
        entry(256, 4, 1, 60000);    // ImageWidth (the lie)
        entry(257, 4, 1, 4);        // ImageLength
        entry(258, 3, 1, 8);        // BitsPerSample
        entry(259, 3, 1, 1);        // Compression none
        entry(262, 3, 1, 1);        // min-is-black
        entry(273, 4, 1, data_at);  // StripOffsets
        entry(278, 4, 1, 4);        // RowsPerStrip
        entry(279, 4, 1, 20);       // StripByteCounts
        t.append(4, '\0');          // no next directory
        t.append(20, '\x40');
        d.put("a.tif", t);
    });

    // ---- absurd and NaN spacing ----
    for (const char* s : {"0 1 1", "-1 1 1", "1 1e300 1", "nan 1 1", "1 inf 1"}) {
        add(std::string("Spacing_Dat_") + std::to_string(c.size()), "a.dat", "SliceThickness",
            [s](const Files& d) {
                d.put("a.dat",
                      replace(kDat, "SliceThickness: 1 1 2", std::string("SliceThickness: ") + s));
                d.put("a.raw", kVoxels);
            });
    }
    add("Spacing_NrrdHuge", "a.nhdr", "spacings", [](const Files& d) {
        d.put("a.nhdr", replace(kNhdr, "spacings: 1 1 2", "spacings: 1 1e200 2"));
        d.put("a.raw", kVoxels);
    });
    add("Spacing_NrrdNanDirection", "a.nhdr", "space directions", [](const Files& d) {
        d.put("a.nhdr",
              replace(kNhdr, "spacings: 1 1 2", "space directions: (nan,0,0) (0,1,0) (0,0,1)"));
        d.put("a.raw", kVoxels);
    });
    add("Spacing_NrrdZeroDirection", "a.nhdr", "space directions", [](const Files& d) {
        d.put("a.nhdr",
              replace(kNhdr, "spacings: 1 1 2", "space directions: (0,0,0) (0,1,0) (0,0,1)"));
        d.put("a.raw", kVoxels);
    });
    add("Spacing_MhdZero", "a.mhd", "ElementSpacing", [](const Files& d) {
        d.put("a.mhd", replace(kMhd, "ElementSpacing = 1 1 2", "ElementSpacing = 1 0 2"));
        d.put("a.raw", kVoxels);
    });
    add("Spacing_MhdNan", "a.mhd", "ElementSpacing", [](const Files& d) {
        d.put("a.mhd", replace(kMhd, "ElementSpacing = 1 1 2", "ElementSpacing = nan 1 2"));
        d.put("a.raw", kVoxels);
    });
    add("Spacing_NiftiNan", "a.nii", "pixdim", [](const Files& d) {
        d.put("a.nii", patch<float>(d.written("a.nii"), kNiiPixdim + 4, __builtin_nanf("")));
    });
    add("Spacing_NiftiHuge", "a.nii", "pixdim", [](const Files& d) {
        d.put("a.nii", patch<float>(d.written("a.nii"), kNiiPixdim + 8, 1e30f));
    });
    add("Spacing_FldInverted", "a.fld", "max_ext", [](const Files& d) {
        d.put("a.fld", join(kFld + "min_ext=0 0 0\nmax_ext=4 -3 2\n\f\f", kVoxels));
    });
    add("Spacing_PvmNan", "a.pvm", "scale",
        [](const Files& d) { d.put("a.pvm", "PVM2\n5 4 3\nnan 1 1\n1\n" + std::string(60, 'x')); });

    // ---- bad gzip ----
    add("Gzip_NrrdGarbage", "a.nrrd", "data", [](const Files& d) {
        d.put("a.nrrd", replace(kNrrdAttached, "encoding: raw", "encoding: gzip") +
                            "\x1f\x8b\x08\x00garbage-that-is-not-deflate-data");
    });
    add("Gzip_NiftiGarbage", "a.nii.gz", "gzip", [](const Files& d) {
        d.put("a.nii.gz",
              std::string("\x1f\x8b\x08\x00\0\0\0\0\0\x03", 10) + std::string(400, '\x07'));
    });
    add("Gzip_MhaGarbage", "a.mha", "CompressedData", [](const Files& d) {
        d.put("a.mha", replace(kMhd, "ElementDataFile = a.raw",
                               "CompressedData = True\nElementDataFile = LOCAL") +
                           "\x78\x9c" + std::string(30, 'q'));
    });
    add("Gzip_NhdrTooLong", "a.nhdr", "data file", [](const Files& d) {
        // The stream holds more than the header promises.
        const Bytes big(600, 9);
        d.put("a.nhdr",
              replace(replace(kNhdr, "encoding: raw", "encoding: gzip"), "a.raw", "a.raw.gz"));
        d.put("a.raw.gz", io::gzip(big.data(), big.size()));
    });

    // ---- data files that are directories, devices, missing or symlink loops ----
    add("Path_DatRawIsDirectory", "a.dat", "ObjectFileName", [](const Files& d) {
        d.put("a.dat", kDat);
        d.folder("a.raw");
    });
    add("Path_NhdrDataIsDirectory", "a.nhdr", "data file", [](const Files& d) {
        d.put("a.nhdr", kNhdr);
        d.folder("a.raw");
    });
    add("Path_MhdDataIsDirectory", "a.mhd", "ElementDataFile", [](const Files& d) {
        d.put("a.mhd", kMhd);
        d.folder("a.raw");
    });
    add("Path_HeaderIsDirectory", "a.nrrd", "path", [](const Files& d) { d.folder("a.nrrd"); });
    add("Path_DatRawIsDevice", "a.dat", "ObjectFileName", [](const Files& d) {
        d.put("a.dat", kDat);
        d.link("a.raw", "/dev/zero");
    });
    add("Path_DatRawMissing", "a.dat", "ObjectFileName",
        [](const Files& d) { d.put("a.dat", kDat); });
    add("Path_Missing", "missing.nii", "path", [](const Files&) {});
    add("Path_HeaderSymlinkLoop", "loop.nii", "path", [](const Files& d) {
        d.link("loop.nii", d.at("loop2.nii"));
        d.link("loop2.nii", d.at("loop.nii"));
    });
    add("Path_DatRawSymlinkLoop", "a.dat", "ObjectFileName", [](const Files& d) {
        d.put("a.dat", kDat);
        d.link("a.raw", d.at("a.raw"));
    });
    add("Path_NhdrDataSymlinkLoop", "a.nhdr", "data file", [](const Files& d) {
        d.put("a.nhdr", kNhdr);
        d.link("a.raw", d.at("a.raw"));
    });
    add("Path_MhdDataSymlinkLoop", "a.mhd", "ElementDataFile", [](const Files& d) {
        d.put("a.mhd", kMhd);
        d.link("a.raw", d.at("a.raw"));
    });
    add(
        "Path_TfSymlinkLoop", "a.xml", "path",
        [](const Files& d) { d.link("a.xml", d.at("a.xml")); }, true);
    add("Path_RawWithoutLayout", "a.raw", "format",
        [](const Files& d) { d.put("a.raw", kVoxels); });

    // ---- other header lies ----
    add("Header_DatBinary", "a.dat", "header",
        [](const Files& d) { d.put("a.dat", std::string("Resolution: 5 4 3\0\1\2", 20)); });
    add("Header_DatNoColon", "a.dat", "line 2",
        [](const Files& d) { d.put("a.dat", replace(kDat, "Resolution:", "Resolution")); });
    add("Header_DatFormat", "a.dat", "Format", [](const Files& d) {
        d.put("a.dat", replace(kDat, "UCHAR", "DOUBLE"));
        d.put("a.raw", kVoxels);
    });
    add("Header_NrrdType", "a.nrrd", "type", [](const Files& d) {
        d.put("a.nrrd", join(replace(kNrrdAttached, "uint8", "double"), kVoxels));
    });
    add("Header_NrrdEncoding", "a.nrrd", "encoding", [](const Files& d) {
        d.put("a.nrrd", join(replace(kNrrdAttached, "encoding: raw", "encoding: bzip2"), kVoxels));
    });
    add("Header_NrrdDuplicate", "a.nrrd", "sizes", [](const Files& d) {
        d.put("a.nrrd",
              join(replace(kNrrdAttached, "sizes: 5 4 3", "sizes: 5 4 3\nsizes: 5 4 3"), kVoxels));
    });
    add("Header_NrrdDataFileList", "a.nhdr", "data file", [](const Files& d) {
        d.put("a.nhdr", replace(kNhdr, "data file: a.raw", "data file: LIST\na.raw"));
    });
    add("Header_MhdElementType", "a.mhd", "ElementType", [](const Files& d) {
        d.put("a.mhd", replace(kMhd, "MET_UCHAR", "MET_DOUBLE"));
        d.put("a.raw", kVoxels);
    });
    add("Header_NiftiDatatype", "a.nii", "datatype",
        [](const Files& d) { d.put("a.nii", patch<int16_t>(d.written("a.nii"), 70, 64)); });
    add("Header_Nifti4D", "a.nii", "dim", [](const Files& d) {
        d.put("a.nii",
              patch<int16_t>(patch<int16_t>(d.written("a.nii"), kNiiDim, 4), kNiiDim + 8, 2));
    });
    add("Header_FldVeclen", "a.fld", "veclen", [](const Files& d) {
        d.put("a.fld", join(replace(kFld, "veclen=1", "veclen=3") + "\f\f", kVoxels));
    });
    add("Header_PvmComponents", "a.pvm", "components",
        [](const Files& d) { d.put("a.pvm", "PVM\n5 4 3\n4\n" + std::string(240, 'x')); });

    // ---- transfer functions ----
    add(
        "Tf_NotUtf8", "a.xml", "UTF-8",
        [](const Files& d) { d.put("a.xml", replace(kTf, "skin", "sk\xff\xfein")); }, true);
    add(
        "Tf_NotUtf8Overlong", "a.xml", "UTF-8",
        [](const Files& d) {
            d.put("a.xml", replace(kTf, "skin", "sk\xc0\xafin"));  // an overlong '/'
        },
        true);
    add(
        "Tf_UnknownElement", "a.xml", "<bone>",
        [](const Files& d) {
            d.put("a.xml", replace(kTf, "<absorptivity value=\"0.5\"/>", "<bone value=\"1\"/>"));
        },
        true);
    add(
        "Tf_InfiniteNumber", "a.xml", "<absorptivity>",
        [](const Files& d) { d.put("a.xml", replace(kTf, "0.5", "1e999")); }, true);
    add(
        "Tf_NanOpacity", "a.xml", "<opacity>",
        [](const Files& d) {
            d.put("a.xml", replace(kTf,
                                   "<box description=\"skin\">\n    <density min=\"0.2\" "
                                   "max=\"0.4\"/>\n    <absorptivity value=\"0.5\"/>\n  </box>",
                                   "<triangle density=\"0.5\" half-width=\"0.1\"><opacity "
                                   "value=\"nan\"/></triangle>"));
        },
        true);
    add(
        "Tf_Version", "a.xml", "<vvis-transfer-function>",
        [](const Files& d) { d.put("a.xml", replace(kTf, "version=\"1\"", "version=\"7\"")); },
        true);
    add(
        "Tf_Binary", "a.xml", "line 1",
        [](const Files& d) { d.put("a.xml", std::string("\0\1\2\3<vvis", 9)); }, true);
    return c;
}

// The case's name, not its bytes, in test listings (ctest shows GetParam()).
void PrintTo(const Case& c, std::ostream* os) {
    *os << c.name;
}

class Malformed : public ::testing::TestWithParam<Case> {};

std::string quoted(const std::string& s) {
    return "'" + s + "'";
}

TEST_P(Malformed, ExitsWithStatus2NamingFileAndField) {
    const Case& c = GetParam();
    test::TempDir dir;
    const Files files{dir};
    c.make(files);
    const std::string path = dir.file(c.file);
    const test::RunResult r =
        test::run_vvis(std::string(c.tf ? "tf validate " : "info ") + quoted(path));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find(path), std::string::npos) << "the message must name " << path << ":\n"
                                                      << r.output;
    EXPECT_NE(r.output.find(c.field), std::string::npos)
        << "the message must name the field '" << c.field << "':\n"
        << r.output;
    // No sanitizer report, no internal error: a clean refusal.
    EXPECT_EQ(r.output.find("ERROR: "), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("runtime error"), std::string::npos) << r.output;
}

INSTANTIATE_TEST_SUITE_P(Corpus, Malformed, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                             return info.param.name;
                         });

TEST(MalformedCorpus, HoldsAtLeastFiftyCases) {
    EXPECT_GE(cases().size(), 50u);
}

}  // namespace
}  // namespace vvis
