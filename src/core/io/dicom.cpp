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
//
// The reader is split in three files: this one (inputs, series, read_dicom),
// dicom_structure.cpp (the structure walk and one file's header) and dicom_pixels.cpp (pixel
// layout checks, the RLE decoder, decode_pixels); dicom_internal.h declares what they share.
#include "core/io/dicom.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/dicom_internal.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis::io {

using namespace detail;

namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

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

    // The volume plus one frame buffer of raw pixels (decompressed pixel data can be far
    // larger than the file).
    check_memory(uint64_t(dims.count()) * voxel_bytes(type) +
                     uint64_t(first.frame_bytes()) * uint64_t(first.frames),
                 first.path, tag_name(kRows));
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
    for (const SliceHeader& h : slices) vol.files.push_back(h.path);
    vol.notes = std::move(notes);
    return vol;
}

}  // namespace vvis::io
