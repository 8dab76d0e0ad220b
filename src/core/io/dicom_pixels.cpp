// DICOM pixel data: layout checks, the RLE decoder, decode_pixels (overview: dicom.cpp).
#include <gdcmImage.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfFragments.h>
#include <gdcmTransferSyntax.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "core/io/dicom_internal.h"

namespace vvis::io::detail {

namespace {

// Decoded pixel data may be at most this many times as large as its compressed fragments
// (JPEG, JPEG-LS, RLE, JPEG 2000 of real images stay far below it).
constexpr uint64_t kMaxCompressionRatio = 4096;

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

}  // namespace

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

}  // namespace vvis::io::detail
