// DICOM structure walk, every length checked before GDCM reads a file, and one file's header
// (overview: dicom.cpp).
#include <gdcmDict.h>
#include <gdcmDicts.h>
#include <gdcmGlobal.h>
#include <gdcmReader.h>
#include <gdcmTrace.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <vector>

#include "core/error.h"
#include "core/io/dicom_internal.h"
#include "core/io/io_util.h"

namespace vvis::io::detail {

namespace {

constexpr int kMaxSequenceDepth = 32;

// ---- the structure walk: every length checked before GDCM reads the file ----

struct StructureInfo {
    std::string transfer_syntax;
    bool has_pixels = false;
    bool encapsulated = false;
    uint64_t pixel_bytes = 0;  // native: the value length; encapsulated: fragment bytes
    // An image's attributes at the top level (Rows), and the bytes left over after the last
    // whole data element: with no Pixel Data, the two tell a truncated image from a file
    // that holds none (a DICOMDIR, a report).
    bool has_rows = false;
    uint64_t stray_bytes = 0;
    bool float_pixels = false;  // Float or Double Float Pixel Data (7FE0,0008/0009): not read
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
                if (top && !delimited) {  // a few stray bytes after the last element
                    info_.stray_bytes = end - pos;
                    return pos;
                }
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
        if (top && g == kRows.group && e == kRows.element) info_.has_rows = true;
        if (top && g == 0x7FE0 && (e == 0x0008 || e == 0x0009)) info_.float_pixels = true;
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

int64_t int_value(const gdcm::DataSet& ds, TagId t, const std::string& path, int64_t fallback) {
    const std::string s = text_value(ds, t);
    if (s.empty()) return fallback;
    int64_t v;
    if (!parse_int64(trim(s), &v))
        throw InputError(path, tag_name(t), "expected an integer, got " + quoted(s));
    return v;
}

}  // namespace

std::string tag_text(uint16_t g, uint16_t e) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "(%04X,%04X)", unsigned(g), unsigned(e));
    return buf;
}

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

// ---- one file's header ----

bool has_preamble(const std::string& path) {
    const std::vector<uint8_t> head = read_file_prefix(path, 132);
    return head.size() == 132 && std::memcmp(head.data() + 128, "DICM", 4) == 0;
}

bool read_slice_header(const std::string& path, SliceHeader* out) {
    silence_gdcm();
    const uint64_t size = file_size(path);
    const StructureInfo info = StructureWalker(path, size).walk();
    // An image whose pixels are missing is truncated; one with float pixels (a parametric
    // map) is an image this reader does not read, skipped in a folder as before.
    if (!info.has_pixels && !info.float_pixels && (info.has_rows || info.stray_bytes > 0))
        throw InputError(path, tag_name(kPixelData),
                         "missing: the file " +
                             std::string(info.has_rows ? "describes an image (Rows)"
                                                       : "ends inside a data element") +
                             " but holds no pixel data; is it truncated (" +
                             std::to_string(size) + " bytes)?");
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

}  // namespace vvis::io::detail
