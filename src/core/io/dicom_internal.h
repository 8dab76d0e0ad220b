// What the three files of the DICOM reader share: dicom.cpp (inputs, series, read_dicom),
// dicom_structure.cpp (the structure walk, one file's header) and dicom_pixels.cpp (pixel
// layout checks and decoding). The overview and the DICOM facts are at the top of dicom.cpp.
#pragma once

#include <cstdint>
#include <string>

namespace vvis::io::detail {

struct TagId {
    uint16_t group, element;
};
inline constexpr TagId kTransferSyntax{0x0002, 0x0010};
inline constexpr TagId kModality{0x0008, 0x0060};
inline constexpr TagId kSeriesDescription{0x0008, 0x103E};
inline constexpr TagId kSliceThickness{0x0018, 0x0050};
inline constexpr TagId kSpacingBetweenSlices{0x0018, 0x0088};
inline constexpr TagId kImagerPixelSpacing{0x0018, 0x1164};
inline constexpr TagId kSeriesInstanceUid{0x0020, 0x000E};
inline constexpr TagId kSeriesNumber{0x0020, 0x0011};
inline constexpr TagId kInstanceNumber{0x0020, 0x0013};
inline constexpr TagId kImagePosition{0x0020, 0x0032};
inline constexpr TagId kImageOrientation{0x0020, 0x0037};
inline constexpr TagId kSamplesPerPixel{0x0028, 0x0002};
inline constexpr TagId kPhotometric{0x0028, 0x0004};
inline constexpr TagId kNumberOfFrames{0x0028, 0x0008};
inline constexpr TagId kRows{0x0028, 0x0010};
inline constexpr TagId kColumns{0x0028, 0x0011};
inline constexpr TagId kPixelSpacing{0x0028, 0x0030};
inline constexpr TagId kBitsAllocated{0x0028, 0x0100};
inline constexpr TagId kBitsStored{0x0028, 0x0101};
inline constexpr TagId kHighBit{0x0028, 0x0102};
inline constexpr TagId kPixelRepresentation{0x0028, 0x0103};
inline constexpr TagId kRescaleIntercept{0x0028, 0x1052};
inline constexpr TagId kRescaleSlope{0x0028, 0x1053};
inline constexpr TagId kRescaleType{0x0028, 0x1054};
inline constexpr TagId kPixelData{0x7FE0, 0x0010};

// ---- tags and messages (dicom_structure.cpp) ----

std::string tag_text(uint16_t g, uint16_t e);
// The keyword of a tag from GDCM's dictionary ("Rows"), or "(0028,0010)" when it has none.
std::string tag_name(uint16_t g, uint16_t e);
std::string tag_name(TagId t);
void silence_gdcm();
// A value for a message: quoted, bytes outside printable ASCII as \xNN, at most 80 shown.
std::string quoted(const std::string& s);

// ---- one file's header (dicom_structure.cpp) ----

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
bool has_preamble(const std::string& path);
// Walks the file, then reads its header (not the pixel data) with GDCM. Returns false for a
// DICOM file without pixel data (DICOMDIR, reports...).
bool read_slice_header(const std::string& path, SliceHeader* out);

// ---- pixel data (dicom_pixels.cpp) ----

// The pixel layout must be one vvis reads, and the pixel data must hold what the tags say
// (before anything is allocated from them).
void check_pixel_layout(const SliceHeader& h);
// Decodes the pixel data of one file (all its frames) into out (frame_bytes * frames),
// native or compressed, in host byte order.
void decode_pixels(const SliceHeader& h, uint8_t* out);

}  // namespace vvis::io::detail
