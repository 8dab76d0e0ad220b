// DICOM series import: the shared brain MR series (dimensions, spacing from the slice
// positions, uneven spacing and oblique orientation reported, value range, the padded first
// file), slice order by position rather than by name, a folder with two series and
// --series, data units and stored bits from the tags, and malformed files, which must give an
// InputError naming the file and the field, never a crash or a huge allocation.
//
// The test files are the shared slices copied and patched in place (same-length edits of
// explicit VR little-endian elements), so no DICOM writer is needed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include "core/error.h"
#include "core/io/dicom.h"
#include "core/volume_io.h"
#include "test_util.h"

namespace vvis {
namespace {

namespace fs = std::filesystem;
using test::expect_input_error;
using test::read_binary;
using test::run_vvis;
using test::TempDir;
using test::write_binary;

const char* const kUid = "0.0.0.0.3.8811.2.20010413115754.12432";

std::string series_dir() {
    return test::shared_data("dicom_brain_mr");
}
std::string slice_path(int i) {
    char name[32];
    std::snprintf(name, sizeof name, "/brain_%03d.dcm", i);
    return series_dir() + name;
}
bool have_data() {
    return fs::exists(slice_path(1)) && fs::exists(slice_path(20));
}
#define REQUIRE_DICOM_DATA() \
    if (!have_data()) GTEST_SKIP() << "shared data " << series_dir() << " is absent"

std::string quoted(const std::string& s) {
    return "'" + s + "'";
}

// Offset of the tag (group, element) of an explicit VR little-endian element with the VR
// vr; the test files hold each of the tags used here once.
size_t find_element(const std::vector<uint8_t>& b, uint16_t g, uint16_t e, const char* vr) {
    const uint8_t key[6] = {uint8_t(g & 0xff), uint8_t(g >> 8), uint8_t(e & 0xff),
                            uint8_t(e >> 8),   uint8_t(vr[0]),  uint8_t(vr[1])};
    const auto it = std::search(b.begin(), b.end(), key, key + 6);
    if (it == b.end()) throw std::runtime_error("element not found in test file");
    return size_t(it - b.begin());
}

void set_us(std::vector<uint8_t>& b, uint16_t g, uint16_t e, uint16_t v) {
    const size_t at = find_element(b, g, e, "US");
    b[at + 8] = uint8_t(v & 0xff);
    b[at + 9] = uint8_t(v >> 8);
}

// Replaces a short-VR text value by text padded with spaces to the same length.
void set_text(std::vector<uint8_t>& b, uint16_t g, uint16_t e, const char* vr,
              const std::string& text) {
    const size_t at = find_element(b, g, e, vr);
    const size_t len = size_t(b[at + 6] | b[at + 7] << 8);
    ASSERT_LE(text.size(), len);
    for (size_t i = 0; i < len; ++i) b[at + 8 + i] = i < text.size() ? uint8_t(text[i]) : ' ';
}

// Offset of the pixel values (the value of (7FE0,0010) OW).
size_t pixel_offset(const std::vector<uint8_t>& b) {
    return find_element(b, 0x7FE0, 0x0010, "OW") + 12;
}

// Copies the 20 slices into dir under names name(i) and returns their paths.
std::vector<std::string> copy_series(const TempDir& dir, std::string (*name)(int) = nullptr) {
    std::vector<std::string> out;
    for (int i = 1; i <= 20; ++i) {
        char def[32];
        std::snprintf(def, sizeof def, "brain_%03d.dcm", i);
        const std::string dst = dir.file(name ? name(i) : def);
        const std::vector<uint8_t> b = read_binary(slice_path(i));
        write_binary(dst, b.data(), b.size());
        out.push_back(dst);
    }
    return out;
}

void patch_file(const std::string& path, const std::function<void(std::vector<uint8_t>&)>& f) {
    std::vector<uint8_t> b = read_binary(path);
    f(b);
    write_binary(path, b.data(), b.size());
}

const VolumeNote* find_note(const Volume& v, const std::string& key) {
    for (const VolumeNote& n : v.notes)
        if (n.key == key) return &n;
    return nullptr;
}

TEST(IoDicom, ReadsTheSharedBrainSeries) {
    REQUIRE_DICOM_DATA();
    const Volume v = read_volume(series_dir());
    EXPECT_EQ(v.format, "dicom");
    EXPECT_EQ(v.dims(), (Dims{256, 256, 20}));
    EXPECT_EQ(v.type(), VoxelType::Int16);
    EXPECT_EQ(v.spacing().x, 0.859375);
    EXPECT_EQ(v.spacing().y, 0.859375);
    // The mean distance between the slice positions along the normal, not SliceThickness
    // (5 mm) nor SpacingBetweenSlices (2 mm).
    EXPECT_NEAR(v.spacing().z, 7.0005, 1e-3);
    EXPECT_EQ(v.value_min(), 0);
    EXPECT_EQ(v.value_max(), 1059);
    EXPECT_EQ(v.rescale_slope(), 1);
    EXPECT_EQ(v.rescale_intercept(), 0);
    const VolumeNote* spacing = find_note(v, "slice spacing");
    ASSERT_NE(spacing, nullptr);
    EXPECT_TRUE(spacing->warning);
    EXPECT_NE(spacing->text.find("uneven"), std::string::npos) << spacing->text;
    EXPECT_NE(spacing->text.find("6.95834 .. 7.07088"), std::string::npos) << spacing->text;
    const VolumeNote* orientation = find_note(v, "orientation");
    ASSERT_NE(orientation, nullptr);
    EXPECT_NE(orientation->text.find("oblique"), std::string::npos) << orientation->text;
    const VolumeNote* series = find_note(v, "series");
    ASSERT_NE(series, nullptr);
    EXPECT_NE(series->text.find(kUid), std::string::npos);
}

TEST(IoDicom, VoxelsAreThePixelDataInPositionOrder) {
    REQUIRE_DICOM_DATA();
    const Volume v = read_volume(series_dir());
    const size_t slice_bytes = 256 * 256 * 2;
    // File i lies at position i along the normal (InstanceNumber and name agree here).
    for (int i : {1, 2, 11, 20}) {
        const std::vector<uint8_t> b = read_binary(slice_path(i));
        const size_t at = pixel_offset(b);
        ASSERT_LE(at + slice_bytes, b.size());
        EXPECT_EQ(std::memcmp(v.bytes() + size_t(i - 1) * slice_bytes, b.data() + at, slice_bytes),
                  0)
            << "slice " << i;
    }
}

TEST(IoDicom, OrderComesFromPositionsNotNames) {
    REQUIRE_DICOM_DATA();
    const Volume ref = read_volume(series_dir());
    TempDir dir;
    // Names in the reverse order of the positions.
    copy_series(dir, [](int i) {
        char n[32];
        std::snprintf(n, sizeof n, "img%02d", 21 - i);  // no extension: found by 'DICM'
        return std::string(n);
    });
    const Volume v = read_volume(dir.path());
    test::expect_same_volume(v, ref);
    // The slice files named one by one, shuffled, and as a glob.
    std::vector<std::string> files;
    for (int i = 1; i <= 20; ++i) files.push_back(slice_path(i));
    std::shuffle(files.begin(), files.end(), std::mt19937(7));
    test::expect_same_volume(read_volume(files), ref);
    test::expect_same_volume(read_volume(series_dir() + "/brain_0*.dcm"), ref);
}

TEST(IoDicom, PaddingAfterThePixelDataIsNotRead) {
    REQUIRE_DICOM_DATA();
    // brain_001.dcm carries 2.4 MB of zeros after its pixel data.
    const std::vector<uint8_t> b = read_binary(slice_path(1));
    ASSERT_GT(b.size(), size_t(2) << 20);
    const Volume v = read_volume(slice_path(1));
    EXPECT_EQ(v.dims(), (Dims{256, 256, 1}));
    EXPECT_EQ(std::memcmp(v.bytes(), b.data() + pixel_offset(b), v.byte_count()), 0);
    EXPECT_EQ(v.spacing().z, 5);  // one slice: SliceThickness
}

TEST(IoDicom, TwoSeriesInAFolderAreListedAndPicked) {
    REQUIRE_DICOM_DATA();
    TempDir dir;
    const std::vector<std::string> files = copy_series(dir);
    const std::string other = "0.0.0.0.3.8811.2.20010413115754.99999";
    for (int i = 0; i < 5; ++i)
        patch_file(files[size_t(i)], [&](std::vector<uint8_t>& b) {
            set_text(b, 0x0020, 0x000E, "UI", other);
            set_text(b, 0x0008, 0x103E, "LO", "SECOND");
        });
    const std::vector<io::DicomSeries> series = io::scan_dicom_series({dir.path()});
    ASSERT_EQ(series.size(), 2u);
    EXPECT_EQ(series[0].uid, kUid);
    EXPECT_EQ(series[0].files.size(), 15u);
    EXPECT_EQ(series[1].uid, other);
    EXPECT_EQ(series[1].files.size(), 5u);
    EXPECT_EQ(series[1].description, "SECOND");

    // Unpicked: an error that lists both.
    try {
        read_volume(dir.path());
        FAIL() << "expected an InputError for --series";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_EQ(e.field(), "--series");
        EXPECT_NE(what.find(dir.path()), std::string::npos) << what;
        EXPECT_NE(what.find(kUid), std::string::npos) << what;
        EXPECT_NE(what.find(other), std::string::npos) << what;
        EXPECT_NE(what.find("15 slices"), std::string::npos) << what;
    }
    ReadOptions pick;
    pick.series = "2";
    const Volume second = read_volume(dir.path(), pick);
    EXPECT_EQ(second.dims(), (Dims{256, 256, 5}));
    pick.series = other;
    EXPECT_EQ(read_volume(dir.path(), pick).dims(), (Dims{256, 256, 5}));
    pick.series = kUid;
    EXPECT_EQ(read_volume(dir.path(), pick).dims(), (Dims{256, 256, 15}));
    pick.series = "3";
    expect_input_error([&] { read_volume(dir.path(), pick); }, dir.path(), "--series");
    pick.series = "1.2.3";
    expect_input_error([&] { read_volume(dir.path(), pick); }, dir.path(), "--series");
    // --series on a format without series.
    expect_input_error([&] { read_volume(test::shared_data("nut.nhdr"), pick); }, "nut.nhdr",
                       "--series");
}

TEST(IoDicom, RescaleGivesDataUnitsAndBitsStoredMasks) {
    REQUIRE_DICOM_DATA();
    TempDir dir;
    const std::vector<std::string> files = copy_series(dir);
    // Unsigned 12-bit stored data with overlay junk in the top bits of one pixel, and a
    // rescale to data units.
    for (const std::string& f : files)
        patch_file(f, [](std::vector<uint8_t>& b) {
            set_us(b, 0x0028, 0x0101, 12);  // BitsStored
            set_us(b, 0x0028, 0x0102, 11);  // HighBit
            set_us(b, 0x0028, 0x0103, 0);   // PixelRepresentation unsigned
            set_text(b, 0x0028, 0x1053, "DS", "2");
            set_text(b, 0x0028, 0x1052, "DS", "-5");
        });
    const Volume clean = read_volume(dir.path());
    patch_file(files[3], [](std::vector<uint8_t>& b) { b[pixel_offset(b) + 1] |= 0xF0; });
    const Volume v = read_volume(dir.path());
    EXPECT_EQ(v.type(), VoxelType::UInt16);
    EXPECT_EQ(v.bits_stored(), 12);
    test::expect_same_volume(v, clean);  // the overlay bits are dropped
    EXPECT_EQ(v.value_max(), 1059);
    EXPECT_EQ(v.rescale_slope(), 2);
    EXPECT_EQ(v.rescale_intercept(), -5);
    EXPECT_EQ(v.to_data_units(v.value_max()), 2113);

    // A slope that differs between slices: float32 in data units.
    patch_file(files[0], [](std::vector<uint8_t>& b) { set_text(b, 0x0028, 0x1053, "DS", "4"); });
    const Volume f = read_volume(dir.path());
    EXPECT_EQ(f.type(), VoxelType::Float32);
    EXPECT_EQ(f.rescale_slope(), 1);
    const Volume ref = read_volume(series_dir());
    const float* p = f.voxels<float>();
    const int16_t* r = ref.voxels<int16_t>();
    const size_t slice = 256 * 256;
    for (size_t i = 0; i < size_t(ref.voxel_count()); i += 997)
        ASSERT_EQ(p[i], float(r[i] * (i < slice ? 4 : 2) - 5)) << i;
}

// ---- the same slice in other transfer syntaxes, re-encoded here ----

struct Element {
    uint16_t group, element;
    std::string vr;
    std::vector<uint8_t> value;
};

bool long_vr(const std::string& vr) {
    return vr == "OB" || vr == "OW" || vr == "SQ" || vr == "UN" || vr == "UT" || vr == "OF";
}

// The elements of an explicit VR little-endian file without sequences, up to the pixel data.
std::vector<Element> parse_elements(const std::vector<uint8_t>& b) {
    std::vector<Element> out;
    size_t pos = 132;
    while (pos + 8 <= b.size()) {
        Element el;
        el.group = uint16_t(b[pos] | b[pos + 1] << 8);
        el.element = uint16_t(b[pos + 2] | b[pos + 3] << 8);
        el.vr = std::string(b.begin() + long(pos) + 4, b.begin() + long(pos) + 6);
        size_t len, header;
        if (long_vr(el.vr)) {
            len = size_t(b[pos + 8] | b[pos + 9] << 8 | b[pos + 10] << 16 |
                         size_t(b[pos + 11]) << 24);
            header = 12;
        } else {
            len = size_t(b[pos + 6] | b[pos + 7] << 8);
            header = 8;
        }
        el.value.assign(b.begin() + long(pos + header), b.begin() + long(pos + header + len));
        pos += header + len;
        const bool pixels = el.group == 0x7FE0 && el.element == 0x0010;
        out.push_back(std::move(el));
        if (pixels) break;
    }
    return out;
}

void put16(std::vector<uint8_t>& o, uint32_t v, bool big) {
    if (big) {
        o.push_back(uint8_t(v >> 8));
        o.push_back(uint8_t(v));
    } else {
        o.push_back(uint8_t(v));
        o.push_back(uint8_t(v >> 8));
    }
}
void put32(std::vector<uint8_t>& o, uint32_t v, bool big) {
    put16(o, big ? v >> 16 : v & 0xffff, big);
    put16(o, big ? v & 0xffff : v >> 16, big);
}

void put_element(std::vector<uint8_t>& o, const Element& el, bool implicit, bool big,
                 uint32_t length) {
    put16(o, el.group, big);
    put16(o, el.element, big);
    if (implicit) {
        put32(o, length, big);
        return;
    }
    o.push_back(uint8_t(el.vr[0]));
    o.push_back(uint8_t(el.vr[1]));
    if (long_vr(el.vr)) {
        put16(o, 0, big);
        put32(o, length, big);
    } else {
        put16(o, length, big);
    }
}

// DICOM RLE Lossless (PS3.5 Annex G) of 16-bit pixels: a 64-byte header (segment count,
// offsets), segment 1 the high bytes, segment 2 the low bytes, each PackBits-coded (here
// literal runs of up to 128 bytes, and runs of repeated bytes).
std::vector<uint8_t> rle_encode(const std::vector<uint8_t>& pixels) {
    std::vector<uint8_t> seg[2];
    for (int s = 0; s < 2; ++s) {
        std::vector<uint8_t> plane;
        for (size_t i = 0; i < pixels.size(); i += 2) plane.push_back(pixels[i + 1 - size_t(s)]);
        size_t i = 0;
        while (i < plane.size()) {
            size_t run = 1;
            while (i + run < plane.size() && run < 128 && plane[i + run] == plane[i]) ++run;
            if (run >= 3) {
                seg[s].push_back(uint8_t(257 - run));  // -(run-1)
                seg[s].push_back(plane[i]);
                i += run;
                continue;
            }
            size_t lit = 0;
            while (i + lit < plane.size() && lit < 128 &&
                   !(i + lit + 2 < plane.size() && plane[i + lit] == plane[i + lit + 1] &&
                     plane[i + lit] == plane[i + lit + 2]))
                ++lit;
            if (lit == 0) lit = 1;
            seg[s].push_back(uint8_t(lit - 1));
            seg[s].insert(seg[s].end(), plane.begin() + long(i), plane.begin() + long(i + lit));
            i += lit;
        }
        if (seg[s].size() % 2) seg[s].push_back(0x80);  // no-op, even length
    }
    std::vector<uint8_t> out;
    put32(out, 2, false);
    put32(out, 64, false);
    put32(out, uint32_t(64 + seg[0].size()), false);
    out.resize(64, 0);
    out.insert(out.end(), seg[0].begin(), seg[0].end());
    out.insert(out.end(), seg[1].begin(), seg[1].end());
    return out;
}

enum class Syntax { ImplicitLittle, ExplicitBig, Rle };

// brain_002.dcm re-encoded in another transfer syntax.
std::vector<uint8_t> reencode(Syntax syntax) {
    const std::vector<uint8_t> orig = read_binary(slice_path(2));
    std::vector<Element> els = parse_elements(orig);
    const std::string ts = syntax == Syntax::ImplicitLittle ? "1.2.840.10008.1.2"
                           : syntax == Syntax::ExplicitBig  ? "1.2.840.10008.1.2.2"
                                                            : "1.2.840.10008.1.2.5";
    std::vector<uint8_t> meta, body;
    for (const Element& el : els) {
        if (el.group != 2 || el.element == 0) continue;
        Element m = el;
        if (el.element == 0x0010) {
            m.value.assign(ts.begin(), ts.end());
            if (m.value.size() % 2) m.value.push_back(0);
        }
        put_element(meta, m, false, false, uint32_t(m.value.size()));
        meta.insert(meta.end(), m.value.begin(), m.value.end());
    }
    const bool big = syntax == Syntax::ExplicitBig;
    const bool implicit = syntax == Syntax::ImplicitLittle;
    for (Element el : els) {
        if (el.group == 2) continue;
        if (syntax == Syntax::Rle && el.group == 0x7FE0) {
            el.vr = "OB";
            put_element(body, el, false, false, 0xFFFFFFFFu);
            const std::vector<uint8_t> rle = rle_encode(el.value);
            put16(body, 0xFFFE, false);  // empty basic offset table
            put16(body, 0xE000, false);
            put32(body, 0, false);
            put16(body, 0xFFFE, false);  // the one fragment
            put16(body, 0xE000, false);
            put32(body, uint32_t(rle.size()), false);
            body.insert(body.end(), rle.begin(), rle.end());
            put16(body, 0xFFFE, false);  // sequence delimiter
            put16(body, 0xE0DD, false);
            put32(body, 0, false);
            continue;
        }
        if (big) {
            const size_t w = el.vr == "US" || el.vr == "SS" || el.vr == "OW"   ? 2
                             : el.vr == "UL" || el.vr == "SL" || el.vr == "FL" ? 4
                                                                               : 1;
            for (size_t i = 0; w > 1 && i + w <= el.value.size(); i += w)
                std::reverse(el.value.begin() + long(i), el.value.begin() + long(i + w));
        }
        put_element(body, el, implicit, big, uint32_t(el.value.size()));
        body.insert(body.end(), el.value.begin(), el.value.end());
    }
    std::vector<uint8_t> out(orig.begin(), orig.begin() + 132);
    const Element group_length{2, 0, "UL", {}};
    put_element(out, group_length, false, false, 4);
    put32(out, uint32_t(meta.size()), false);
    out.insert(out.end(), meta.begin(), meta.end());
    out.insert(out.end(), body.begin(), body.end());
    return out;
}

TEST(IoDicom, ImplicitBigEndianAndRleTransferSyntaxes) {
    REQUIRE_DICOM_DATA();
    const Volume ref = read_volume(slice_path(2));
    TempDir dir;
    const struct {
        Syntax syntax;
        const char* name;
    } cases[] = {{Syntax::ImplicitLittle, "implicit.dcm"},
                 {Syntax::ExplicitBig, "big.dcm"},
                 {Syntax::Rle, "rle.dcm"}};
    for (const auto& c : cases) {
        const std::vector<uint8_t> b = reencode(c.syntax);
        write_binary(dir.file(c.name), b.data(), b.size());
        const Volume v = read_volume(dir.file(c.name));
        test::expect_same_volume(v, ref);
    }
    // A fragment claiming more than the file holds; an RLE header listing 2^31 segments or
    // a segment beyond its fragment; a fragment cut short.
    const std::vector<uint8_t> rle = reencode(Syntax::Rle);
    const size_t px = find_element(rle, 0x7FE0, 0x0010, "OB");
    const size_t fragment = px + 12 + 8 + 8;  // after the empty offset table and item header
    const std::pair<size_t, uint8_t> lies[] = {
        {fragment - 1, 0x7F}, {fragment + 3, 0x80}, {fragment + 11, 0x40}, {fragment + 4, 0}};
    for (const auto& [at, value] : lies) {
        std::vector<uint8_t> b = rle;
        b[at] = value;
        write_binary(dir.file("liar.dcm"), b.data(), b.size());
        expect_input_error([&] { read_volume(dir.file("liar.dcm")); }, "liar.dcm", "PixelData");
    }
    std::vector<uint8_t> b = rle;
    b.resize(b.size() - 8);      // drop the sequence delimiter
    b.resize(b.size() - 30000);  // and most of the low-byte segment
    write_binary(dir.file("cut.dcm"), b.data(), b.size());
    expect_input_error([&] { read_volume(dir.file("cut.dcm")); }, "cut.dcm", "PixelData");
}

TEST(IoDicomBadInput, TruncatedPixelData) {
    REQUIRE_DICOM_DATA();
    TempDir dir;
    std::vector<uint8_t> b = read_binary(slice_path(2));
    b.resize(b.size() - 1000);
    write_binary(dir.file("cut.dcm"), b.data(), b.size());
    expect_input_error([&] { read_volume(dir.file("cut.dcm")); }, "cut.dcm", "PixelData");
}

TEST(IoDicomBadInput, ATruncatedSliceInAFolderIsAnErrorNotAGap) {
    // A slice cut before its pixel data used to be skipped like a DICOMDIR, and the series
    // came out one slice short with its spacing spread evenly.
    REQUIRE_DICOM_DATA();
    for (const size_t cut : {size_t(500), size_t(1000)}) {
        TempDir dir;
        const std::vector<std::string> files = copy_series(dir);
        patch_file(files[9], [&](std::vector<uint8_t>& b) { b.resize(cut); });
        expect_input_error([&] { read_volume(dir.path()); }, "brain_010.dcm", "PixelData");
    }
    // A DICOM file without an image (no Rows, no pixel data, nothing cut) is still skipped.
    TempDir dir;
    const std::vector<std::string> files = copy_series(dir);
    patch_file(files[0], [&](std::vector<uint8_t>& b) {
        b.resize(find_element(b, 0x0002, 0x0013, "SH"));  // the meta group's first elements
    });
    EXPECT_EQ(read_volume(dir.path()).dims().z, 19);
}

TEST(IoDicomBadInput, LyingLengthsAreRefusedBeforeGdcmReads) {
    REQUIRE_DICOM_DATA();
    TempDir dir;
    const std::vector<uint8_t> orig = read_binary(slice_path(2));
    // FileMetaInformationVersion (0002,0001) OB claiming 4 GB (GDCM alone aborts on it).
    std::vector<uint8_t> b = orig;
    const size_t at = find_element(b, 0x0002, 0x0001, "OB");
    b[at + 8] = 0x00;
    b[at + 9] = 0x00;
    b[at + 10] = 0x00;
    b[at + 11] = 0xF0;
    write_binary(dir.file("meta.dcm"), b.data(), b.size());
    expect_input_error([&] { read_volume(dir.file("meta.dcm")); }, "meta.dcm",
                       "FileMetaInformationVersion");
    // PixelData claiming more than the file holds.
    b = orig;
    const size_t px = find_element(b, 0x7FE0, 0x0010, "OW");
    b[px + 11] = 0x40;
    write_binary(dir.file("pixels.dcm"), b.data(), b.size());
    expect_input_error([&] { read_volume(dir.file("pixels.dcm")); }, "pixels.dcm", "PixelData");
    // Rows and Columns far beyond the pixel data.
    b = orig;
    set_us(b, 0x0028, 0x0010, 65535);
    set_us(b, 0x0028, 0x0011, 65535);
    write_binary(dir.file("rows.dcm"), b.data(), b.size());
    expect_input_error([&] { read_volume(dir.file("rows.dcm")); }, "rows.dcm", "PixelData");
    // A text element's 2-byte length running past the end of the file.
    b = orig;
    const size_t desc = find_element(b, 0x0008, 0x103E, "LO");
    b.resize(desc + 12);
    write_binary(dir.file("short.dcm"), b.data(), b.size());
    expect_input_error([&] { read_volume(dir.file("short.dcm")); }, "short.dcm",
                       "SeriesDescription");
}

TEST(IoDicomBadInput, UnsupportedOrMissingTags) {
    REQUIRE_DICOM_DATA();
    TempDir dir;
    const std::vector<uint8_t> orig = read_binary(slice_path(2));
    std::vector<uint8_t> b = orig;
    set_us(b, 0x0028, 0x0100, 32);
    write_binary(dir.file("bits.dcm"), b.data(), b.size());
    expect_input_error([&] { read_volume(dir.file("bits.dcm")); }, "bits.dcm", "BitsAllocated");
    b = orig;
    set_us(b, 0x0028, 0x0002, 3);
    write_binary(dir.file("rgb.dcm"), b.data(), b.size());
    expect_input_error([&] { read_volume(dir.file("rgb.dcm")); }, "rgb.dcm", "SamplesPerPixel");
    b = orig;
    set_text(b, 0x0020, 0x0032, "DS", "1\\2");
    write_binary(dir.file("ipp.dcm"), b.data(), b.size());
    expect_input_error([&] { read_volume(dir.file("ipp.dcm")); }, "ipp.dcm",
                       "ImagePositionPatient");
    b = orig;
    b[128] = 'X';
    write_binary(dir.file("nopreamble.dcm"), b.data(), b.size());
    expect_input_error([&] { read_volume(dir.file("nopreamble.dcm")); }, "nopreamble.dcm",
                       "preamble");
}

TEST(IoDicomBadInput, SlicesThatDoNotFormOneVolume) {
    REQUIRE_DICOM_DATA();
    {
        // Two images at one position.
        TempDir dir;
        copy_series(dir);
        const std::vector<uint8_t> b = read_binary(slice_path(7));
        write_binary(dir.file("copy_of_7.dcm"), b.data(), b.size());
        expect_input_error([&] { read_volume(dir.path()); }, dir.path(), "ImagePositionPatient");
    }
    {
        // A slice of another size.
        TempDir dir;
        const std::vector<std::string> files = copy_series(dir);
        patch_file(files[4], [](std::vector<uint8_t>& b) { set_us(b, 0x0028, 0x0011, 128); });
        expect_input_error([&] { read_volume(dir.path()); }, "brain_005.dcm", "Columns");
    }
    {
        // A tilted slice.
        TempDir dir;
        const std::vector<std::string> files = copy_series(dir);
        patch_file(files[9], [](std::vector<uint8_t>& b) {
            set_text(b, 0x0020, 0x0037, "DS", "0\\1\\0\\1\\0\\0");
        });
        expect_input_error([&] { read_volume(dir.path()); }, "brain_010.dcm",
                           "ImageOrientationPatient");
    }
    {
        // No DICOM images in a folder.
        TempDir dir;
        test::write_text(dir.file("notes.txt"), "not an image\n");
        expect_input_error([&] { read_volume(dir.path()); }, dir.path(), "path");
    }
}

// Random damage to a slice's header (and to the whole of an RLE-compressed slice) must give
// an InputError or a volume, never a crash.
TEST(IoDicomBadInput, RandomDamageNeverCrashes) {
    REQUIRE_DICOM_DATA();
    TempDir dir;
    const std::vector<uint8_t> native = read_binary(slice_path(3));
    const std::vector<uint8_t> rle = reencode(Syntax::Rle);
    std::mt19937 rng(42);
    int errors = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const bool compressed = trial % 2 == 1;
        std::vector<uint8_t> b = compressed ? rle : native;
        const size_t end = compressed ? b.size() : pixel_offset(b);
        const int hits = 1 + int(rng() % 4);
        for (int h = 0; h < hits; ++h) {
            const size_t at = 128 + rng() % (end - 128);
            b[at] = uint8_t(rng() % 4 == 0 ? 0xFF : rng());
        }
        if (trial % 10 == 0) b.resize(128 + rng() % (b.size() - 128));
        const std::string path = dir.file("damaged.dcm");
        write_binary(path, b.data(), b.size());
        try {
            const Volume v = read_volume(path);
            EXPECT_LE(v.voxel_count(), 256 * 256 * 4);
        } catch (const InputError& e) {
            ++errors;
            EXPECT_NE(std::string(e.what()).find("damaged.dcm"), std::string::npos) << e.what();
        }
    }
    EXPECT_GT(errors, 0);
}

TEST(CliDicom, InfoAndConvertTheSharedSeries) {
    REQUIRE_DICOM_DATA();
    const test::RunResult r = run_vvis("info " + quoted(series_dir()));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("dimensions:    256 x 256 x 20"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("voxel type:    int16"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("spacing:       0.859375 0.859375 7.00052"), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("value range:   0 .. 1059"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("uneven"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("oblique"), std::string::npos) << r.output;

    TempDir dir;
    const std::string out = dir.file("brain.nrrd");
    const test::RunResult c = run_vvis("convert " + quoted(series_dir()) + " -o " + quoted(out));
    ASSERT_EQ(c.status, 0) << c.output;
    EXPECT_NE(c.output.find("uneven"), std::string::npos) << c.output;  // the warning
    test::expect_same_volume(read_volume(out), read_volume(series_dir()));
}

TEST(CliDicom, TwoSeriesAreListedAndBadFilesExitTwo) {
    REQUIRE_DICOM_DATA();
    TempDir dir;
    const std::string folder = dir.file("two");
    fs::create_directory(folder);
    std::vector<std::string> files;
    for (int i = 1; i <= 20; ++i) {
        const std::string dst = folder + "/s" + std::to_string(i) + ".dcm";
        std::vector<uint8_t> b = read_binary(slice_path(i));
        if (i > 12) set_text(b, 0x0020, 0x000E, "UI", "1.2.3.4.5");
        write_binary(dst, b.data(), b.size());
    }
    const test::RunResult info = run_vvis("info " + quoted(folder));
    EXPECT_EQ(info.status, 0) << info.output;
    EXPECT_NE(info.output.find("2 DICOM series"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find(kUid), std::string::npos) << info.output;
    EXPECT_NE(info.output.find("1.2.3.4.5"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find("dimensions:    256 x 256 x 12"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find("dimensions:    256 x 256 x 8"), std::string::npos) << info.output;

    const std::string out = dir.file("out.nii");
    const test::RunResult none = run_vvis("convert " + quoted(folder) + " -o " + quoted(out));
    EXPECT_EQ(none.status, 2) << none.output;
    EXPECT_NE(none.output.find("--series"), std::string::npos) << none.output;
    EXPECT_NE(none.output.find("1.2.3.4.5"), std::string::npos) << none.output;
    const test::RunResult picked =
        run_vvis("convert " + quoted(folder) + " --series 1.2.3.4.5 -o " + quoted(out));
    EXPECT_EQ(picked.status, 0) << picked.output;
    EXPECT_EQ(read_volume(out).dims(), (Dims{256, 256, 8}));

    std::vector<uint8_t> b = read_binary(slice_path(2));
    set_us(b, 0x0028, 0x0010, 4000);
    write_binary(dir.file("bad.dcm"), b.data(), b.size());
    const test::RunResult bad = run_vvis("info " + quoted(dir.file("bad.dcm")));
    EXPECT_EQ(bad.status, 2) << bad.output;
    EXPECT_NE(bad.output.find("bad.dcm: PixelData"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace vvis
