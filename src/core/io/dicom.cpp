// DICOM series import, read with GDCM (Debian's libgdcm-dev).
//
// Facts from the DICOM standard (https://www.dicomstandard.org/current):
// - PS3.10 7.1: a file is a 128-byte preamble, "DICM", the file meta information (group
//   0002, always explicit VR little endian) holding TransferSyntaxUID (0002,0010), then the
//   data set in that transfer syntax.
// - PS3.5 7.1: a data element is tag (group, element), in explicit VR a two-letter VR, and a
//   length: 4 bytes (after 2 reserved) for OB OD OF OL OV OW SQ SV UC UN UR UT UV, else 2;
//   implicit VR has no VR and a 4-byte length. 0xFFFFFFFF is an undefined length (sequences,
//   encapsulated pixel data, UN holding implicit VR little endian per CP-246).
//   PS3.5 7.5: sequence items (FFFE,E000), item and sequence delimiters (FFFE,E00D/E0DD).
//   PS3.5 A.4: encapsulated pixel data is a sequence of fragments, the first one the basic
//   offset table. Transfer syntaxes 1.2.840.10008.1.2 (implicit VR little endian),
//   .1.2.1 (explicit little endian), .1.2.2 (explicit big endian), .1.2.1.99 (deflated).
// - PS3.3 C.7.6.2.1.1: ImageOrientationPatient (0020,0037) holds the direction cosines of
//   the first row and of the first column; ImagePositionPatient (0020,0032) the position of
//   the first transmitted voxel, in mm. The slice normal is row x column; a slice's place
//   in the volume is its position projected on that normal (not InstanceNumber, not the
//   file name), and the slice spacing is the distance between those projections
//   (SliceThickness (0018,0050) is the thickness of the excited slab, not the spacing).
// - PS3.3 10.7.1.3: PixelSpacing (0028,0030) is "row spacing \ column spacing": the first
//   value is the distance between rows (y), the second between columns (x).
// - PS3.3 C.7.6.3.1: Rows, Columns, BitsAllocated, BitsStored, HighBit (bits stored occupy
//   HighBit-BitsStored+1 .. HighBit), PixelRepresentation (0 unsigned, 1 two's complement).
// - PS3.3 C.11.1.1.2: data units = stored value x RescaleSlope (0028,1053) +
//   RescaleIntercept (0028,1052); Hounsfield units for CT.
//
// GDCM reads the tags and decodes JPEG-family pixel data (RLE is decoded here). GDCM itself trusts
// the lengths in a file (a lying length makes it allocate gigabytes, or abort), so every file is
// first walked element by element here, each length checked against what is left of the file,
// before GDCM sees it; sizes from the tags are then checked against the pixel data.
#include "core/io/dicom.h"

#include <gdcmDict.h>
#include <gdcmDicts.h>
#include <gdcmGlobal.h>
#include <gdcmImage.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfFragments.h>
#include <gdcmTrace.h>
#include <gdcmTransferSyntax.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "core/error.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis::io {

namespace {

namespace fs = std::filesystem;

constexpr int kMaxSequenceDepth = 32;
constexpr double kPi = 3.14159265358979323846;
// Decoded pixel data may be at most this many times as large as its compressed fragments
// (JPEG, JPEG-LS, RLE, JPEG 2000 of real images stay far below it).
constexpr uint64_t kMaxCompressionRatio = 4096;

struct TagId {
    uint16_t group, element;
};
constexpr TagId kTransferSyntax{0x0002, 0x0010};
constexpr TagId kModality{0x0008, 0x0060};
constexpr TagId kSeriesDescription{0x0008, 0x103E};
constexpr TagId kSliceThickness{0x0018, 0x0050};
constexpr TagId kSpacingBetweenSlices{0x0018, 0x0088};
constexpr TagId kImagerPixelSpacing{0x0018, 0x1164};
constexpr TagId kSeriesInstanceUid{0x0020, 0x000E};
constexpr TagId kSeriesNumber{0x0020, 0x0011};
constexpr TagId kInstanceNumber{0x0020, 0x0013};
constexpr TagId kImagePosition{0x0020, 0x0032};
constexpr TagId kImageOrientation{0x0020, 0x0037};
constexpr TagId kSamplesPerPixel{0x0028, 0x0002};
constexpr TagId kPhotometric{0x0028, 0x0004};
constexpr TagId kNumberOfFrames{0x0028, 0x0008};
constexpr TagId kRows{0x0028, 0x0010};
constexpr TagId kColumns{0x0028, 0x0011};
constexpr TagId kPixelSpacing{0x0028, 0x0030};
constexpr TagId kBitsAllocated{0x0028, 0x0100};
constexpr TagId kBitsStored{0x0028, 0x0101};
constexpr TagId kHighBit{0x0028, 0x0102};
constexpr TagId kPixelRepresentation{0x0028, 0x0103};
constexpr TagId kRescaleIntercept{0x0028, 0x1052};
constexpr TagId kRescaleSlope{0x0028, 0x1053};
constexpr TagId kRescaleType{0x0028, 0x1054};
constexpr TagId kPixelData{0x7FE0, 0x0010};

std::string tag_text(uint16_t g, uint16_t e) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "(%04X,%04X)", unsigned(g), unsigned(e));
    return buf;
}

// The keyword of a tag from GDCM's dictionary ("Rows"), or "(0028,0010)" when it has none.
std::string tag_name(uint16_t g, uint16_t e) {
    const gdcm::Dicts& dicts = gdcm::Global::GetInstance().GetDicts();
    const gdcm::DictEntry& entry = dicts.GetDictEntry(gdcm::Tag(g, e));
    const char* kw = entry.GetKeyword();
    if (kw && *kw && (g & 1) == 0) return kw;
    return tag_text(g, e);
}
std::string tag_name(TagId t) {
    return tag_name(t.group, t.element);
}

void silence_gdcm() {
    static const bool once = [] {
        gdcm::Trace::SetDebug(false);
        gdcm::Trace::SetWarning(false);
        gdcm::Trace::SetError(false);
        return true;
    }();
    (void)once;
}

// ---- the structure walk: every length checked before GDCM reads the file ----

struct StructureInfo {
    std::string transfer_syntax;
    bool has_pixels = false;
    bool encapsulated = false;
    uint64_t pixel_bytes = 0;  // native: the value length; encapsulated: fragment bytes
};

bool is_long_vr(const char* vr) {
    static const char* const kLong[] = {"OB", "OD", "OF", "OL", "OV", "OW", "SQ",
                                        "SV", "UC", "UN", "UR", "UT", "UV"};
    for (const char* v : kLong)
        if (vr[0] == v[0] && vr[1] == v[1]) return true;
    return false;
}

bool is_known_vr(const char* vr) {
    static const char* const kAll[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FL", "FD",
                                       "IS", "LO", "LT", "OB", "OD", "OF", "OL", "OV", "OW",
                                       "PN", "SH", "SL", "SQ", "SS", "ST", "SV", "TM", "UC",
                                       "UI", "UL", "UN", "UR", "US", "UT", "UV"};
    for (const char* v : kAll)
        if (vr[0] == v[0] && vr[1] == v[1]) return true;
    return false;
}

class StructureWalker {
  public:
    StructureWalker(const std::string& path, uint64_t size)
        : path_(path), size_(size), in_(path, std::ios::binary) {
        if (!in_) throw InputError(path, "path", "cannot open the file");
    }

    StructureInfo walk() {
        uint8_t pre[4];
        if (size_ < 132) throw not_dicom();
        read_at(128, pre, 4);
        if (std::memcmp(pre, "DICM", 4) != 0) throw not_dicom();
        // File meta information: group 0002, explicit VR little endian.
        explicit_ = true;
        big_ = false;
        uint64_t pos = 132;
        while (pos + 8 <= size_) {
            uint8_t h[2];
            read_at(pos, h, 2);
            if (u16(h) != 0x0002) break;
            pos = element(pos, size_, 0, false, true);
        }
        const std::string& ts = info_.transfer_syntax;
        if (ts.empty())
            throw InputError(path_, tag_name(kTransferSyntax),
                             "missing: the file meta information names no transfer syntax "
                             "(0002,0010)");
        if (ts == "1.2.840.10008.1.2.1.99")
            throw InputError(path_, tag_name(kTransferSyntax),
                             "deflated explicit VR little endian (" + ts +
                                 ") is not supported; decompress the file, e.g. with gdcmconv "
                                 "--raw");
        explicit_ = ts != "1.2.840.10008.1.2";
        big_ = ts == "1.2.840.10008.1.2.2";
        dataset(pos, size_, false, 0, true);
        return info_;
    }

  private:
    InputError not_dicom() const {
        return InputError(path_, "preamble",
                          "not a DICOM file: no 'DICM' at byte 128 (DICOM PS3.10 7.1)");
    }
    InputError error(uint16_t g, uint16_t e, uint64_t pos, const std::string& what) const {
        return InputError(
            path_, tag_name(g, e),
            "data element " + tag_text(g, e) + " at byte " + std::to_string(pos) + ": " + what);
    }

    void read_at(uint64_t pos, void* out, size_t n) {
        if (pos > size_ || size_ - pos < n)
            throw InputError(
                path_, "structure",
                "the file ends inside a data element (byte " + std::to_string(pos) + ")");
        // A 64 KiB window serves the many small header reads.
        if (pos < window_start_ || pos + n > window_start_ + window_.size()) {
            window_start_ = pos;
            window_.resize(size_t(std::min<uint64_t>(size_ - pos, 1 << 16)));
            if (window_.size() < n) window_.resize(n);
            in_.clear();
            in_.seekg(std::streamoff(pos));
            in_.read(reinterpret_cast<char*>(window_.data()), std::streamsize(window_.size()));
            if (uint64_t(in_.gcount()) != window_.size())
                throw InputError(path_, "path", "cannot read the file");
        }
        std::memcpy(out, window_.data() + (pos - window_start_), n);
    }
    uint16_t u16(const uint8_t* p) const {
        return big_ ? uint16_t(p[0] << 8 | p[1]) : uint16_t(p[1] << 8 | p[0]);
    }
    uint32_t u32(const uint8_t* p) const {
        return big_ ? uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]
                    : uint32_t(p[3]) << 24 | uint32_t(p[2]) << 16 | uint32_t(p[1]) << 8 | p[0];
    }

    // Data elements from pos to end, or (delimited) to an item delimitation item.
    uint64_t dataset(uint64_t pos, uint64_t end, bool delimited, int depth, bool top) {
        while (!done_) {
            if (!delimited && pos == end) return pos;
            if (pos + 8 > end) {
                if (top && !delimited) return pos;  // a few stray bytes after the last element
                throw InputError(path_, "structure",
                                 "the " + std::string(delimited ? "file" : "item") +
                                     " ends inside a data element header (byte " +
                                     std::to_string(pos) + ")");
            }
            uint8_t h[4];
            read_at(pos, h, 4);
            const uint16_t g = u16(h), e = u16(h + 2);
            if (g == 0xFFFE) {
                if (delimited && e == 0xE00D) return pos + 8;
                throw error(g, e, pos, "an item tag where a data element belongs");
            }
            pos = element(pos, end, depth, top, false);
        }
        return pos;
    }

    // One data element at pos; returns the position after it.
    uint64_t element(uint64_t pos, uint64_t end, int depth, bool top, bool meta) {
        uint8_t h[12];
        read_at(pos, h, 8);
        const uint16_t g = u16(h), e = u16(h + 2);
        char vr[3] = {0, 0, 0};
        uint64_t length;
        uint64_t header = 8;
        if (explicit_) {
            vr[0] = char(h[4]);
            vr[1] = char(h[5]);
            if (!is_known_vr(vr))
                throw error(g, e, pos,
                            "no valid value representation (got bytes " +
                                std::to_string(unsigned(h[4])) + " " +
                                std::to_string(unsigned(h[5])) +
                                "), the transfer syntax says explicit VR");
            if (is_long_vr(vr)) {
                read_at(pos, h, 12);
                length = u32(h + 8);
                header = 12;
            } else {
                length = u16(h + 6);
            }
        } else {
            length = u32(h + 4);
        }
        const uint64_t value = pos + header;
        if (value > end) throw error(g, e, pos, "the data ends inside its header");
        const bool undefined = length == 0xFFFFFFFFu;
        if (top && g == kPixelData.group && e == kPixelData.element) {
            pixel_data(value, length, undefined, g, e, pos);
            done_ = true;
            return end;
        }
        if (undefined) {
            const bool sq = !explicit_ || std::strcmp(vr, "SQ") == 0;
            const bool un = explicit_ && std::strcmp(vr, "UN") == 0;
            if (!sq && !un)
                throw error(g, e, pos, std::string("an undefined length on a ") + vr + " element");
            if (depth >= kMaxSequenceDepth)
                throw error(g, e, pos, "sequences nested more than 32 deep");
            const bool saved_explicit = explicit_, saved_big = big_;
            if (un) explicit_ = big_ = false;  // CP-246: implicit VR little endian inside
            const uint64_t next = sequence(value, end, true, depth + 1, g, e);
            explicit_ = saved_explicit;
            big_ = saved_big;
            return next;
        }
        if (length > end - value)
            throw error(g, e, pos,
                        "its length says " + std::to_string(length) + " bytes, but only " +
                            std::to_string(end - value) + " remain in the " +
                            (end == size_ ? "file" : "enclosing item"));
        if (explicit_ && std::strcmp(vr, "SQ") == 0) {
            if (depth >= kMaxSequenceDepth)
                throw error(g, e, pos, "sequences nested more than 32 deep");
            sequence(value, value + length, false, depth + 1, g, e);
        }
        if (meta && g == kTransferSyntax.group && e == kTransferSyntax.element) {
            if (length > 64) throw error(g, e, pos, "a UID longer than 64 characters");
            std::string uid(size_t(length), '\0');
            read_at(value, uid.data(), size_t(length));
            while (!uid.empty() && (uid.back() == '\0' || uid.back() == ' ')) uid.pop_back();
            info_.transfer_syntax = uid;
        }
        return value + length;
    }

    // Items from pos to end, or (delimited) to a sequence delimitation item.
    uint64_t sequence(uint64_t pos, uint64_t end, bool delimited, int depth, uint16_t sg,
                      uint16_t se) {
        while (true) {
            if (!delimited && pos == end) return pos;
            if (pos + 8 > end)
                throw error(sg, se, pos,
                            "the " + std::string(end == size_ ? "file" : "sequence") +
                                " ends inside the sequence");
            uint8_t h[8];
            read_at(pos, h, 8);
            const uint16_t g = u16(h), e = u16(h + 2);
            const uint32_t length = u32(h + 4);
            if (g == 0xFFFE && e == 0xE0DD) {
                if (delimited) return pos + 8;
                throw error(sg, se, pos, "a sequence delimiter in a sequence of defined length");
            }
            if (g != 0xFFFE || e != 0xE000)
                throw error(sg, se, pos, "expected an item (FFFE,E000), got " + tag_text(g, e));
            const uint64_t item = pos + 8;
            if (length == 0xFFFFFFFFu) {
                pos = dataset(item, end, true, depth, false);
            } else {
                if (length > end - item)
                    throw error(sg, se, pos,
                                "an item of " + std::to_string(length) + " bytes, but only " +
                                    std::to_string(end - item) + " remain");
                dataset(item, item + length, false, depth, false);
                pos = item + length;
            }
        }
    }

    void pixel_data(uint64_t value, uint64_t length, bool undefined, uint16_t g, uint16_t e,
                    uint64_t pos) {
        info_.has_pixels = true;
        if (!undefined) {
            if (length > size_ - value)
                throw error(g, e, pos,
                            "its length says " + std::to_string(length) +
                                " bytes, but the file holds only " + std::to_string(size_ - value) +
                                " after it");
            info_.pixel_bytes = length;
            return;
        }
        // Encapsulated: fragments up to the sequence delimiter.
        info_.encapsulated = true;
        uint64_t p = value;
        bool first = true;
        while (true) {
            if (p + 8 > size_)
                throw error(g, e, pos, "the file ends inside the encapsulated pixel data");
            uint8_t h[8];
            read_at(p, h, 8);
            const uint16_t fg = u16(h), fe = u16(h + 2);
            const uint32_t flen = u32(h + 4);
            if (fg == 0xFFFE && fe == 0xE0DD) break;
            if (fg != 0xFFFE || fe != 0xE000)
                throw error(g, e, pos,
                            "expected a fragment (FFFE,E000) at byte " + std::to_string(p) +
                                ", got " + tag_text(fg, fe));
            if (flen == 0xFFFFFFFFu || flen > size_ - (p + 8))
                throw error(g, e, pos,
                            "a fragment at byte " + std::to_string(p) + " claims " +
                                std::to_string(flen) + " bytes, more than the file holds");
            if (!first) info_.pixel_bytes += flen;
            first = false;
            p += 8 + flen;
        }
    }

    std::string path_;
    uint64_t size_;
    std::ifstream in_;
    std::vector<uint8_t> window_;
    uint64_t window_start_ = 0;
    bool explicit_ = true, big_ = false, done_ = false;
    StructureInfo info_;
};

// ---- tag values ----

// A value for a message: quoted, bytes outside printable ASCII as \xNN, at most 80 shown.
std::string quoted(const std::string& s) {
    std::string out = "'";
    for (size_t i = 0; i < s.size() && i < 80; ++i) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        if (c >= 32 && c < 127) {
            out += char(c);
        } else {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02X", unsigned(c));
            out += buf;
        }
    }
    return out + (s.size() > 80 ? "...'" : "'");
}

const gdcm::ByteValue* byte_value(const gdcm::DataSet& ds, TagId t) {
    const gdcm::Tag tag(t.group, t.element);
    if (!ds.FindDataElement(tag)) return nullptr;
    return ds.GetDataElement(tag).GetByteValue();
}

std::string text_value(const gdcm::DataSet& ds, TagId t) {
    const gdcm::ByteValue* bv = byte_value(ds, t);
    if (!bv || !bv->GetPointer()) return "";
    std::string s(bv->GetPointer(), bv->GetLength());
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
    size_t b = 0;
    while (b < s.size() && s[b] == ' ') ++b;
    return s.substr(b);
}

// A US value (GDCM keeps values in host byte order); false when absent.
bool us_value(const gdcm::DataSet& ds, TagId t, const std::string& path, int* out) {
    const gdcm::ByteValue* bv = byte_value(ds, t);
    if (!bv) return false;
    if (bv->GetLength() != 2 || !bv->GetPointer())
        throw InputError(path, tag_name(t),
                         "expected one unsigned 16-bit value (2 bytes), got " +
                             std::to_string(bv->GetLength()) + " bytes");
    uint16_t v;
    std::memcpy(&v, bv->GetPointer(), 2);
    *out = v;
    return true;
}

int required_us(const gdcm::DataSet& ds, TagId t, const std::string& path) {
    int v = 0;
    if (!us_value(ds, t, path, &v))
        throw InputError(path, tag_name(t), "missing " + tag_text(t.group, t.element));
    return v;
}

// Decimal strings (DS / IS) separated by '\'; empty when the tag is absent.
std::vector<double> number_values(const gdcm::DataSet& ds, TagId t, size_t n,
                                  const std::string& path) {
    const std::string s = text_value(ds, t);
    if (s.empty()) return {};
    std::vector<double> out;
    size_t start = 0;
    while (true) {
        const size_t bs = s.find('\\', start);
        const std::string token = trim(s.substr(start, bs == std::string::npos ? bs : bs - start));
        double v;
        if (!parse_double(token, &v))
            throw InputError(path, tag_name(t),
                             "expected " + std::to_string(n) + " number(s), got " + quoted(s));
        out.push_back(v);
        if (bs == std::string::npos) break;
        start = bs + 1;
    }
    if (out.size() != n)
        throw InputError(path, tag_name(t),
                         "expected " + std::to_string(n) + " number(s), got " + quoted(s));
    return out;
}

// ---- one file's header ----

struct SliceHeader {
    std::string path;
    std::string transfer_syntax;
    bool encapsulated = false;
    uint64_t pixel_bytes = 0;
    std::string series_uid, description, modality, photometric, rescale_type;
    int64_t series_number = 0, instance = 0;
    int rows = 0, columns = 0, samples = 1, frames = 1;
    int bits_allocated = 0, bits_stored = 0, high_bit = 0, pixel_representation = 0;
    bool has_position = false, has_orientation = false;
    double position[3] = {0, 0, 0}, orientation[6] = {1, 0, 0, 0, 1, 0};
    std::string spacing_source;  // "PixelSpacing", "ImagerPixelSpacing" or ""
    double pixel_spacing[2] = {1, 1};
    double slope = 1, intercept = 0;
    double slice_thickness = 0, spacing_between = 0;

    uint64_t frame_bytes() const {
        return uint64_t(rows) * uint64_t(columns) * uint64_t(bits_allocated / 8);
    }
};

// Reads 132 bytes and checks for 'DICM'.
bool has_preamble(const std::string& path) {
    const std::vector<uint8_t> head = read_file_prefix(path, 132);
    return head.size() == 132 && std::memcmp(head.data() + 128, "DICM", 4) == 0;
}

int64_t int_value(const gdcm::DataSet& ds, TagId t, const std::string& path, int64_t fallback) {
    const std::string s = text_value(ds, t);
    if (s.empty()) return fallback;
    int64_t v;
    if (!parse_int64(trim(s), &v))
        throw InputError(path, tag_name(t), "expected an integer, got " + quoted(s));
    return v;
}

// Walks the file, then reads its header (not the pixel data) with GDCM. Returns false for a
// DICOM file without pixel data (DICOMDIR, reports...).
bool read_slice_header(const std::string& path, SliceHeader* out) {
    silence_gdcm();
    const uint64_t size = file_size(path);
    const StructureInfo info = StructureWalker(path, size).walk();
    if (!info.has_pixels) return false;
    gdcm::Reader reader;
    reader.SetFileName(path.c_str());
    const std::set<gdcm::Tag> skip = {gdcm::Tag(kPixelData.group, kPixelData.element)};
    if (!reader.ReadUpToTag(gdcm::Tag(kPixelData.group, kPixelData.element), skip))
        throw InputError(path, "structure", "GDCM cannot parse the file");
    const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
    SliceHeader& h = *out;
    h = SliceHeader();
    h.path = path;
    h.transfer_syntax = info.transfer_syntax;
    h.encapsulated = info.encapsulated;
    h.pixel_bytes = info.pixel_bytes;
    h.series_uid = text_value(ds, kSeriesInstanceUid);
    h.description = text_value(ds, kSeriesDescription);
    h.modality = text_value(ds, kModality);
    h.photometric = text_value(ds, kPhotometric);
    h.rescale_type = text_value(ds, kRescaleType);
    h.series_number = int_value(ds, kSeriesNumber, path, 0);
    h.instance = int_value(ds, kInstanceNumber, path, 0);
    h.rows = required_us(ds, kRows, path);
    h.columns = required_us(ds, kColumns, path);
    if (!us_value(ds, kSamplesPerPixel, path, &h.samples)) h.samples = 1;
    h.bits_allocated = required_us(ds, kBitsAllocated, path);
    if (!us_value(ds, kBitsStored, path, &h.bits_stored)) h.bits_stored = h.bits_allocated;
    if (!us_value(ds, kHighBit, path, &h.high_bit)) h.high_bit = h.bits_stored - 1;
    if (!us_value(ds, kPixelRepresentation, path, &h.pixel_representation))
        h.pixel_representation = 0;
    const int64_t frames = int_value(ds, kNumberOfFrames, path, 1);
    if (frames < 1 || frames > 65535)
        throw InputError(path, tag_name(kNumberOfFrames),
                         "expected 1 .. 65535 frames, got " + std::to_string(frames));
    h.frames = int(frames);
    const std::vector<double> ipp = number_values(ds, kImagePosition, 3, path);
    if (!ipp.empty()) {
        h.has_position = true;
        std::copy(ipp.begin(), ipp.end(), h.position);
    }
    const std::vector<double> iop = number_values(ds, kImageOrientation, 6, path);
    if (!iop.empty()) {
        h.has_orientation = true;
        std::copy(iop.begin(), iop.end(), h.orientation);
        const double* r = h.orientation;
        const double* c = h.orientation + 3;
        const double lr = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        const double lc = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        const double dot = r[0] * c[0] + r[1] * c[1] + r[2] * c[2];
        if (std::fabs(lr - 1) > 1e-2 || std::fabs(lc - 1) > 1e-2 || std::fabs(dot) > 1e-2)
            throw InputError(path, tag_name(kImageOrientation),
                             "the row and column direction cosines must be orthogonal unit "
                             "vectors, got " +
                                 quoted(text_value(ds, kImageOrientation)));
    }
    std::vector<double> ps = number_values(ds, kPixelSpacing, 2, path);
    h.spacing_source = tag_name(kPixelSpacing);
    if (ps.empty()) {
        ps = number_values(ds, kImagerPixelSpacing, 2, path);
        h.spacing_source = ps.empty() ? "" : tag_name(kImagerPixelSpacing);
    }
    if (!ps.empty()) {
        if (!(ps[0] > 0) || !(ps[1] > 0))
            throw InputError(
                path, h.spacing_source,
                "needs two positive numbers, got " + quoted(text_value(ds, kPixelSpacing)));
        h.pixel_spacing[0] = ps[0];
        h.pixel_spacing[1] = ps[1];
    }
    const std::vector<double> slope = number_values(ds, kRescaleSlope, 1, path);
    const std::vector<double> intercept = number_values(ds, kRescaleIntercept, 1, path);
    if (!slope.empty()) {
        if (slope[0] == 0) throw InputError(path, tag_name(kRescaleSlope), "must not be 0");
        h.slope = slope[0];
    }
    if (!intercept.empty()) h.intercept = intercept[0];
    const std::vector<double> thick = number_values(ds, kSliceThickness, 1, path);
    if (!thick.empty()) h.slice_thickness = thick[0];
    const std::vector<double> between = number_values(ds, kSpacingBetweenSlices, 1, path);
    if (!between.empty()) h.spacing_between = std::fabs(between[0]);
    return true;
}

// The pixel layout must be one vvis reads, and the pixel data must hold what the tags say
// (before anything is allocated from them).
void check_pixel_layout(const SliceHeader& h) {
    const std::string& p = h.path;
    if (h.rows < 1) throw InputError(p, tag_name(kRows), "must be at least 1");
    if (h.columns < 1) throw InputError(p, tag_name(kColumns), "must be at least 1");
    if (h.samples != 1)
        throw InputError(
            p, tag_name(kSamplesPerPixel),
            "vvis reads greyscale images (1 sample per pixel), got " + std::to_string(h.samples));
    if (h.photometric != "MONOCHROME1" && h.photometric != "MONOCHROME2" && !h.photometric.empty())
        throw InputError(
            p, tag_name(kPhotometric),
            "vvis reads MONOCHROME1 or MONOCHROME2 images, got " + quoted(h.photometric));
    if (h.bits_allocated != 8 && h.bits_allocated != 16)
        throw InputError(
            p, tag_name(kBitsAllocated),
            "vvis reads 8 or 16 bits allocated per pixel, got " + std::to_string(h.bits_allocated));
    if (h.bits_stored < 1 || h.bits_stored > h.bits_allocated)
        throw InputError(p, tag_name(kBitsStored),
                         "must lie in 1 .. BitsAllocated (" + std::to_string(h.bits_allocated) +
                             "), got " + std::to_string(h.bits_stored));
    if (h.high_bit < h.bits_stored - 1 || h.high_bit >= h.bits_allocated ||
        (h.encapsulated && h.high_bit != h.bits_stored - 1))
        throw InputError(p, tag_name(kHighBit),
                         "must lie in BitsStored-1 .. BitsAllocated-1 (BitsStored-1 for "
                         "compressed data), got " +
                             std::to_string(h.high_bit));
    if (h.pixel_representation != 0 && h.pixel_representation != 1)
        throw InputError(
            p, tag_name(kPixelRepresentation),
            "must be 0 (unsigned) or 1 (signed), got " + std::to_string(h.pixel_representation));
    const uint64_t need = h.frame_bytes() * uint64_t(h.frames);
    const std::string layout = std::to_string(h.columns) + " x " + std::to_string(h.rows) +
                               (h.frames > 1 ? " x " + std::to_string(h.frames) + " frames" : "") +
                               " x " + std::to_string(h.bits_allocated) + " bits";
    if (!h.encapsulated && h.pixel_bytes < need)
        throw InputError(p, tag_name(kPixelData),
                         "holds " + std::to_string(h.pixel_bytes) + " bytes, but " + layout +
                             " (Columns x Rows x BitsAllocated) needs " + std::to_string(need));
    if (h.encapsulated && need / kMaxCompressionRatio > h.pixel_bytes + 1024)
        throw InputError(p, tag_name(kPixelData),
                         "holds " + std::to_string(h.pixel_bytes) +
                             " compressed bytes, too few for " + layout +
                             " (Columns x Rows x BitsAllocated); the header does not match the "
                             "data");
    if (h.encapsulated &&
        gdcm::TransferSyntax::GetTSType(h.transfer_syntax.c_str()) == gdcm::TransferSyntax::TS_END)
        throw InputError(p, tag_name(kTransferSyntax),
                         "unknown compressed transfer syntax '" + h.transfer_syntax + "'");
}

const char* const kRleTransferSyntax = "1.2.840.10008.1.2.5";

uint32_t le32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// DICOM RLE Lossless (PS3.5 Annex G), decoded here rather than by GDCM, whose decoder
// trusts the segment table. One fragment per frame; a 64-byte header: the number of
// segments (one per byte of a pixel, the most significant byte's first) and their 15
// offsets; each segment PackBits-coded (G.3.1: n = 0..127 copies the next n+1 bytes,
// n = -1..-127 repeats the next byte 1-n times, -128 is skipped).
void decode_rle_frame(const SliceHeader& h, const uint8_t* f, size_t n, uint8_t* out) {
    const std::string field = tag_name(kPixelData);
    const int bytes = h.bits_allocated / 8;
    const size_t pixels = size_t(h.rows) * size_t(h.columns);
    if (n < 64) throw InputError(h.path, field, "an RLE fragment shorter than its 64-byte header");
    const uint32_t segments = le32(f);
    if (segments != uint32_t(bytes))
        throw InputError(h.path, field,
                         "the RLE header lists " + std::to_string(segments) + " segments, " +
                             std::to_string(h.bits_allocated) + " bits allocated need " +
                             std::to_string(bytes));
    std::vector<uint8_t> plane(pixels);
    for (int s = 0; s < bytes; ++s) {
        const size_t begin = le32(f + 4 + 4 * s);
        const size_t end = s + 1 < bytes ? le32(f + 8 + 4 * s) : n;
        if (begin < 64 || begin > end || end > n)
            throw InputError(h.path, field,
                             "RLE segment " + std::to_string(s + 1) + " lies at bytes " +
                                 std::to_string(begin) + " .. " + std::to_string(end) + " of a " +
                                 std::to_string(n) + "-byte fragment");
        size_t o = 0, p = begin;
        while (o < pixels && p < end) {
            const int c = int(int8_t(f[p++]));
            if (c >= 0) {
                const size_t count = std::min<size_t>(size_t(c) + 1, end - p);
                const size_t take = std::min(count, pixels - o);
                std::memcpy(plane.data() + o, f + p, take);
                o += take;
                p += count;
            } else if (c != -128 && p < end) {
                const size_t take = std::min<size_t>(size_t(1 - c), pixels - o);
                std::memset(plane.data() + o, f[p++], take);
                o += take;
            }
        }
        if (o < pixels)
            throw InputError(h.path, field,
                             "RLE segment " + std::to_string(s + 1) + " decodes to " +
                                 std::to_string(o) + " of " + std::to_string(pixels) + " bytes");
        for (size_t i = 0; i < pixels; ++i) {
            if (bytes == 1) {
                out[i] = plane[i];
            } else {
                uint16_t v;
                std::memcpy(&v, out + 2 * i, 2);
                v = s == 0 ? uint16_t(plane[i] << 8) : uint16_t(v | plane[i]);
                std::memcpy(out + 2 * i, &v, 2);
            }
        }
    }
}

// Decodes the pixel data of one file (all its frames) into out (frame_bytes * frames),
// native or compressed, in host byte order.
void decode_pixels(const SliceHeader& h, uint8_t* out) {
    silence_gdcm();
    const uint64_t need = h.frame_bytes() * uint64_t(h.frames);
    gdcm::Reader reader;
    reader.SetFileName(h.path.c_str());
    if (!reader.ReadUpToTag(gdcm::Tag(kPixelData.group, kPixelData.element)))
        throw InputError(h.path, "structure", "GDCM cannot parse the file");
    const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
    const gdcm::Tag pixel_tag(kPixelData.group, kPixelData.element);
    if (!ds.FindDataElement(pixel_tag)) throw InputError(h.path, tag_name(kPixelData), "missing");
    const gdcm::DataElement& de = ds.GetDataElement(pixel_tag);
    if (!h.encapsulated) {
        const gdcm::ByteValue* bv = de.GetByteValue();
        if (!bv || bv->GetLength() < need || !bv->GetPointer())
            throw InputError(h.path, tag_name(kPixelData),
                             "holds fewer than the " + std::to_string(need) + " bytes expected");
        std::memcpy(out, bv->GetPointer(), size_t(need));
        return;
    }
    if (h.transfer_syntax == kRleTransferSyntax) {
        const gdcm::SequenceOfFragments* sf = de.GetSequenceOfFragments();
        if (!sf || sf->GetNumberOfFragments() != size_t(h.frames))
            throw InputError(h.path, tag_name(kPixelData),
                             "RLE needs one fragment per frame (" + std::to_string(h.frames) +
                                 "), got " + std::to_string(sf ? sf->GetNumberOfFragments() : 0));
        for (int k = 0; k < h.frames; ++k) {
            const gdcm::ByteValue* bv = sf->GetFragment(size_t(k)).GetByteValue();
            if (!bv || !bv->GetPointer())
                throw InputError(h.path, tag_name(kPixelData), "an empty RLE fragment");
            decode_rle_frame(h, reinterpret_cast<const uint8_t*>(bv->GetPointer()), bv->GetLength(),
                             out + size_t(k) * size_t(h.frame_bytes()));
        }
        return;
    }
    gdcm::Image image;
    image.SetNumberOfDimensions(h.frames > 1 ? 3 : 2);
    image.SetDimension(0, unsigned(h.columns));
    image.SetDimension(1, unsigned(h.rows));
    if (h.frames > 1) image.SetDimension(2, unsigned(h.frames));
    image.SetPixelFormat(gdcm::PixelFormat(1, uint16_t(h.bits_allocated), uint16_t(h.bits_stored),
                                           uint16_t(h.high_bit), uint16_t(h.pixel_representation)));
    image.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::GetPIType(
        h.photometric.empty() ? "MONOCHROME2" : h.photometric.c_str()));
    image.SetTransferSyntax(gdcm::TransferSyntax::GetTSType(h.transfer_syntax.c_str()));
    image.SetDataElement(de);
    if (image.GetBufferLength() != need)
        throw InputError(h.path, tag_name(kPixelData),
                         "GDCM expects " + std::to_string(image.GetBufferLength()) +
                             " decoded bytes, the header " + std::to_string(need));
    if (!image.GetBuffer(reinterpret_cast<char*>(out)))
        throw InputError(h.path, tag_name(kPixelData),
                         "GDCM cannot decode the compressed pixel data (transfer syntax " +
                             h.transfer_syntax + ")");
}

// The stored value of a raw pixel: bits HighBit-BitsStored+1 .. HighBit, sign-extended
// for PixelRepresentation 1 (overlay bits in the rest are dropped).
struct BitLayout {
    int shift;
    uint32_t mask;
    int bits;
    bool is_signed;
    int32_t value(uint32_t raw) const {
        int32_t v = int32_t((raw >> shift) & mask);
        if (is_signed && (v >> (bits - 1)) & 1) v -= int32_t(1) << bits;
        return v;
    }
};

// ---- inputs, series ----

std::vector<std::string> input_files(const std::vector<std::string>& paths, bool* from_folder,
                                     std::string* source) {
    *from_folder = false;
    if (paths.empty()) throw InputError("", "input", "no input given");
    *source = paths.front();
    std::error_code ec;
    if (paths.size() == 1 && fs::is_directory(paths.front(), ec)) {
        *from_folder = true;
        std::vector<std::string> files;
        for (const fs::directory_entry& entry : fs::directory_iterator(paths.front(), ec)) {
            const std::string name = entry.path().filename().string();
            if (name.empty() || name[0] == '.') continue;
            std::error_code ec2;
            if (!entry.is_regular_file(ec2)) continue;
            files.push_back(entry.path().string());
        }
        if (ec) throw InputError(paths.front(), "path", "cannot list the folder: " + ec.message());
        std::sort(files.begin(), files.end(), natural_less);
        return files;
    }
    for (const std::string& p : paths) {
        if (fs::is_directory(p, ec))
            throw InputError(p, "path",
                             "a folder among several inputs; give one folder, or slice files");
    }
    return paths;
}

struct ScannedInput {
    std::string source;
    std::vector<DicomSeries> series;
    std::map<std::string, std::vector<SliceHeader>> headers;  // by SeriesInstanceUID
};

ScannedInput scan(const std::vector<std::string>& paths) {
    ScannedInput out;
    bool from_folder = false;
    const std::vector<std::string> files = input_files(paths, &from_folder, &out.source);
    size_t skipped = 0;
    for (const std::string& f : files) {
        if (from_folder && !has_preamble(f)) {
            ++skipped;
            continue;
        }
        SliceHeader h;
        if (!read_slice_header(f, &h)) {
            if (from_folder) {
                ++skipped;
                continue;
            }
            throw InputError(f, tag_name(kPixelData),
                             "missing: this DICOM file holds no image (a DICOMDIR, a report, "
                             "...)");
        }
        out.headers[h.series_uid].push_back(std::move(h));
    }
    if (out.headers.empty())
        throw InputError(out.source, "path",
                         from_folder
                             ? "is a directory without DICOM image files (a folder is read as a "
                               "DICOM series; looked at " +
                                   std::to_string(files.size()) +
                                   " files, DICOM files carry 'DICM' at byte 128)"
                             : std::string("holds no DICOM image"));
    for (const auto& [uid, slices] : out.headers) {
        DicomSeries s;
        s.uid = uid;
        const SliceHeader& first = slices.front();
        s.description = first.description;
        s.modality = first.modality;
        s.number = first.series_number;
        s.rows = first.rows;
        s.columns = first.columns;
        for (const SliceHeader& h : slices) s.files.push_back(h.path);
        out.series.push_back(std::move(s));
    }
    std::stable_sort(out.series.begin(), out.series.end(),
                     [](const DicomSeries& a, const DicomSeries& b) {
                         return a.number != b.number ? a.number < b.number : a.uid < b.uid;
                     });
    return out;
}

std::string fmt(double v, int digits = 6) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

std::string vec_text(const double* v) {
    return "(" + fmt(v[0]) + ", " + fmt(v[1]) + ", " + fmt(v[2]) + ")";
}

// Orientation words for the note: which patient plane the slices lie in, or how far they
// are from the nearest one.
std::string orientation_text(const double* row, const double* col, const double* n) {
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::fabs(n[a]) > std::fabs(n[axis])) axis = a;
    const double deg = std::acos(std::min(1.0, std::fabs(n[axis]))) * 180.0 / kPi;
    const char* plane = axis == 2 ? "axial" : axis == 1 ? "coronal" : "sagittal";
    std::string s =
        "row " + vec_text(row) + ", column " + vec_text(col) + ", normal " + vec_text(n) + ": ";
    if (deg < 0.01) return s + plane;
    return s + "oblique, " + fmt(deg, 3) + " degrees from " + plane +
           "; rendered in voxel space with the physical spacing";
}

}  // namespace

bool is_dicom_path(const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) return true;
    if (iends_with(path, ".dcm") || iends_with(path, ".dicom") || iends_with(path, ".ima"))
        return true;
    if (!fs::is_regular_file(path, ec)) return false;
    return has_preamble(path);
}

std::vector<DicomSeries> scan_dicom_series(const std::vector<std::string>& paths) {
    return scan(paths).series;
}

std::string dicom_series_list(const std::vector<DicomSeries>& series) {
    std::string s;
    for (size_t i = 0; i < series.size(); ++i) {
        const DicomSeries& d = series[i];
        s += "  " + std::to_string(i + 1) + ": " +
             (d.uid.empty() ? "(no SeriesInstanceUID)" : d.uid) + "  " + quoted(d.description) +
             "  " + std::to_string(d.files.size()) + (d.files.size() == 1 ? " slice" : " slices") +
             ", " + (d.modality.empty() ? "" : d.modality + " ") + std::to_string(d.columns) +
             " x " + std::to_string(d.rows);
        if (d.number) s += ", series number " + std::to_string(d.number);
        s += "\n";
    }
    return s;
}

Volume read_dicom(const std::vector<std::string>& paths, const std::string& series) {
    ScannedInput input = scan(paths);
    const std::vector<DicomSeries>& all = input.series;
    const DicomSeries* chosen = nullptr;
    if (!series.empty()) {
        for (const DicomSeries& s : all)
            if (s.uid == series) chosen = &s;
        int64_t number;
        if (!chosen && parse_int64(series, &number) && number >= 1 && number <= int64_t(all.size()))
            chosen = &all[size_t(number - 1)];
        if (!chosen)
            throw InputError(input.source, "--series",
                             "no series '" + series + "' here; the series are:\n" +
                                 dicom_series_list(all) +
                                 "pick one by its number or its SeriesInstanceUID");
    } else if (all.size() > 1) {
        throw InputError(input.source, "--series",
                         std::to_string(all.size()) +
                             " DICOM series here; pick one with --series NUMBER or --series "
                             "UID:\n" +
                             dicom_series_list(all));
    } else {
        chosen = &all.front();
    }
    std::vector<SliceHeader>& slices = input.headers[chosen->uid];
    const SliceHeader first = slices.front();  // a copy: the slices get sorted
    for (const SliceHeader& h : slices) check_pixel_layout(h);

    // Every slice must share the first one's layout.
    const auto same = [&](const SliceHeader& h, bool ok, TagId tag, const std::string& what) {
        if (!ok)
            throw InputError(h.path, tag_name(tag),
                             what + " differs from '" + basename(first.path) +
                                 "'; the slices of one volume must agree");
    };
    for (const SliceHeader& h : slices) {
        same(h, h.rows == first.rows, kRows, "Rows " + std::to_string(h.rows));
        same(h, h.columns == first.columns, kColumns, "Columns " + std::to_string(h.columns));
        same(h, h.bits_allocated == first.bits_allocated, kBitsAllocated, "BitsAllocated");
        same(h, h.bits_stored == first.bits_stored, kBitsStored, "BitsStored");
        same(h, h.high_bit == first.high_bit, kHighBit, "HighBit");
        same(h, h.pixel_representation == first.pixel_representation, kPixelRepresentation,
             "PixelRepresentation");
        for (int a = 0; a < 2; ++a)
            same(h,
                 std::fabs(h.pixel_spacing[a] - first.pixel_spacing[a]) <=
                     1e-4 * first.pixel_spacing[a],
                 kPixelSpacing, "PixelSpacing");
        if (h.has_orientation && first.has_orientation)
            for (int a = 0; a < 6; ++a)
                same(h, std::fabs(h.orientation[a] - first.orientation[a]) <= 1e-4,
                     kImageOrientation, "ImageOrientationPatient (slices must be parallel)");
    }
    const bool multi_frame = first.frames > 1;
    if (slices.size() > 1)
        for (const SliceHeader& h : slices)
            if (h.frames != 1)
                throw InputError(h.path, tag_name(kNumberOfFrames),
                                 std::to_string(h.frames) +
                                     " frames in one of several files; vvis reads a multi-frame "
                                     "file on its own");

    std::vector<VolumeNote> notes;
    notes.push_back(
        {"series",
         (chosen->uid.empty() ? "(no SeriesInstanceUID)" : chosen->uid) +
             (chosen->description.empty() ? std::string() : "  " + quoted(chosen->description)) +
             (chosen->modality.empty() ? "" : ", " + chosen->modality) +
             (all.size() > 1 ? ", 1 of " + std::to_string(all.size()) + " series here"
                             : std::string()),
         false});

    // Geometry: order along the slice normal, spacing from the slice positions.
    const double* row = first.orientation;
    const double* col = first.orientation + 3;
    double normal[3] = {row[1] * col[2] - row[2] * col[1], row[2] * col[0] - row[0] * col[2],
                        row[0] * col[1] - row[1] * col[0]};
    const double nlen =
        std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    for (double& v : normal) v /= nlen;
    const bool positioned = std::all_of(slices.begin(), slices.end(), [](const SliceHeader& h) {
        return h.has_position && h.has_orientation;
    });
    double z_spacing = 1;
    std::vector<double> where(slices.size(), 0);
    if (slices.size() > 1 && positioned) {
        std::vector<size_t> order(slices.size());
        for (size_t i = 0; i < order.size(); ++i) order[i] = i;
        const auto along = [&](const SliceHeader& h) {
            return h.position[0] * normal[0] + h.position[1] * normal[1] +
                   h.position[2] * normal[2];
        };
        std::stable_sort(order.begin(), order.end(),
                         [&](size_t a, size_t b) { return along(slices[a]) < along(slices[b]); });
        std::vector<SliceHeader> sorted;
        for (size_t i : order) sorted.push_back(std::move(slices[i]));
        slices = std::move(sorted);
        for (size_t i = 0; i < slices.size(); ++i) where[i] = along(slices[i]);
        double gmin = INFINITY, gmax = 0;
        for (size_t i = 1; i < slices.size(); ++i) {
            const double gap = where[i] - where[i - 1];
            if (gap < 1e-3)
                throw InputError(slices[i].path, tag_name(kImagePosition),
                                 "lies at the same place along the slice normal (" + fmt(where[i]) +
                                     " mm) as '" + basename(slices[i - 1].path) +
                                     "'; the series holds several images per position (echoes, "
                                     "phases, acquisitions?)");
            gmin = std::min(gmin, gap);
            gmax = std::max(gmax, gap);
        }
        z_spacing = (where.back() - where.front()) / double(slices.size() - 1);
        std::string text = fmt(z_spacing) + " mm, the mean distance between the " +
                           std::to_string(slices.size()) +
                           " ImagePositionPatient projected on the slice normal";
        const bool uneven = gmax - gmin > 1e-3 * z_spacing + 1e-4;
        if (uneven)
            text += "; uneven: the gaps range " + fmt(gmin) + " .. " + fmt(gmax) +
                    " mm, the volume places the slices evenly";
        else
            text += ", even";
        if (first.slice_thickness > 0 &&
            std::fabs(first.slice_thickness - z_spacing) > 1e-3 * z_spacing)
            text += " (SliceThickness " + fmt(first.slice_thickness) + " mm, not used)";
        notes.push_back({"slice spacing", text, uneven});
        // Slices whose positions do not step along the normal are sheared (CT gantry tilt).
        double step[3];
        double step_len = 0;
        for (int a = 0; a < 3; ++a) {
            step[a] = slices.back().position[a] - slices.front().position[a];
            step_len += step[a] * step[a];
        }
        step_len = std::sqrt(step_len);
        const double cosine = std::fabs(where.back() - where.front()) / step_len;
        const double shear = std::acos(std::min(1.0, cosine)) * 180.0 / kPi;
        if (shear > 0.05)
            notes.push_back({"shear",
                             "the slice positions step " + fmt(shear, 3) +
                                 " degrees off the slice normal (sheared, e.g. a CT gantry "
                                 "tilt); rendered unsheared",
                             true});
    } else if (slices.size() > 1 || multi_frame) {
        if (!multi_frame)
            std::stable_sort(
                slices.begin(), slices.end(),
                [](const SliceHeader& a, const SliceHeader& b) { return a.instance < b.instance; });
        if (first.spacing_between > 0)
            z_spacing = first.spacing_between;
        else if (first.slice_thickness > 0)
            z_spacing = first.slice_thickness;
        notes.push_back(
            {"slice spacing",
             fmt(z_spacing) + " mm from " +
                 (first.spacing_between > 0   ? "SpacingBetweenSlices"
                  : first.slice_thickness > 0 ? "SliceThickness"
                                              : "no tag (1 assumed)") +
                 (multi_frame ? ": a multi-frame file, its per-frame positions are not read"
                              : ": the slices lack ImagePositionPatient / "
                                "ImageOrientationPatient, ordered by InstanceNumber"),
             true});
    } else if (first.slice_thickness > 0) {
        z_spacing = first.slice_thickness;
    }
    if (first.has_orientation)
        notes.push_back({"orientation", orientation_text(row, col, normal), false});
    if (positioned)
        notes.push_back(
            {"origin",
             vec_text(slices.front().position) + " mm, ImagePositionPatient of the first slice",
             false});
    if (first.spacing_source.empty())
        notes.push_back({"pixel spacing", "no PixelSpacing: 1 x 1 assumed", true});

    // Voxel type and data units.
    const bool same_rescale = std::all_of(slices.begin(), slices.end(), [&](const SliceHeader& h) {
        return h.slope == first.slope && h.intercept == first.intercept;
    });
    const bool is_signed = first.pixel_representation == 1;
    VoxelType type;
    if (!same_rescale)
        type = VoxelType::Float32;
    else if (first.bits_allocated == 8 && !is_signed)
        type = VoxelType::UInt8;
    else if (is_signed)
        type = VoxelType::Int16;
    else
        type = VoxelType::UInt16;
    const Dims dims{first.columns, first.rows,
                    multi_frame ? int64_t(first.frames) : int64_t(slices.size())};
    checked_voxel_count(dims, type, first.path, tag_name(kRows));
    Spacing spacing{first.pixel_spacing[1], first.pixel_spacing[0], z_spacing};
    if (!(spacing.z > 0) || !std::isfinite(spacing.z)) spacing.z = 1;
    check_spacing(spacing, first.path,
                  first.spacing_source.empty() ? "PixelSpacing" : first.spacing_source);

    Volume vol(dims, type, spacing);
    const BitLayout layout{
        first.high_bit + 1 - first.bits_stored,
        first.bits_stored >= 32 ? 0xFFFFFFFFu : (uint32_t(1) << first.bits_stored) - 1,
        first.bits_stored, is_signed};
    const size_t frame_pixels = size_t(first.rows) * size_t(first.columns);
    std::vector<uint8_t> raw(size_t(first.frame_bytes()) * size_t(first.frames));
    size_t next = 0;  // the first voxel of the next slice
    for (const SliceHeader& h : slices) {
        decode_pixels(h, raw.data());
        const size_t n = frame_pixels * size_t(h.frames);
        visit_voxels(vol, [&](auto* v) {
            using T = std::remove_pointer_t<decltype(v)>;
            for (size_t i = 0; i < n; ++i) {
                uint32_t r;
                if (h.bits_allocated == 8) {
                    r = raw[i];
                } else {
                    uint16_t w;
                    std::memcpy(&w, raw.data() + 2 * i, 2);
                    r = w;
                }
                const int32_t s = layout.value(r);
                if constexpr (std::is_same_v<T, float>)
                    v[next + i] = float(double(s) * h.slope + h.intercept);
                else
                    v[next + i] = T(s);
            }
        });
        next += n;
    }
    if (type == VoxelType::UInt16) vol.set_bits_stored(first.bits_stored);
    if (same_rescale) {
        vol.set_rescale(first.slope, first.intercept);
    } else {
        notes.push_back({"data units",
                         "RescaleSlope / RescaleIntercept differ between slices: converted to "
                         "float32 in data units",
                         false});
    }
    if (same_rescale && (first.modality == "CT" || first.slope != 1 || first.intercept != 0))
        notes.push_back({"data units",
                         (first.rescale_type.empty() ? std::string("HU") : first.rescale_type) +
                             " = stored x RescaleSlope " + fmt(first.slope) +
                             " + RescaleIntercept " + fmt(first.intercept),
                         false});
    if (first.photometric == "MONOCHROME1")
        notes.push_back({"photometric",
                         "MONOCHROME1: low values display bright; vvis keeps the stored values",
                         false});
    vol.update_value_range();
    vol.format = "dicom";
    vol.source = input.source;
    vol.notes = std::move(notes);
    return vol;
}

}  // namespace vvis::io
