// The registry of volume file formats: read and write by file name.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/volume.h"

namespace vvis {

struct ReadOptions {
    // Overrides the spacing from the file (also the spacing of TIFF series and .fld files
    // that store none).
    std::optional<Spacing> spacing;
    // "WxHxD:type[:endian]" for headerless raw files; when set, the input is read as raw.
    std::string raw_description;
    // DICOM: the series to read from a folder holding several, by SeriesInstanceUID or by its
    // number in the list the error (and `vvis info`) shows.
    std::string series;
};

struct WriteOptions {
    bool gzip = false;  // NRRD: gzip encoding (NIfTI chooses by .nii.gz)
};

struct FormatInfo {
    std::string name;                     // "dat", "nrrd", ...
    std::vector<std::string> extensions;  // ".dat", ".nrrd", ".nhdr" ...
    bool readable = false;
    bool writable = false;
    std::string description;
};

const std::vector<FormatInfo>& volume_formats();
// The format a file name selects by extension, or nullptr.
const FormatInfo* format_for_path(const std::string& path);
// The writable format path selects; an InputError listing the writable extensions if none
// (write_volume's own check, for commands that want it before making a volume).
const FormatInfo& writable_format_for_path(const std::string& path);

// Reads one volume. Several paths, a glob pattern, or a .tif/.tiff path are a TIFF series.
Volume read_volume(const std::string& path, const ReadOptions& options = {});
Volume read_volume(const std::vector<std::string>& paths, const ReadOptions& options = {});

// Writes by the extension of path; every writer writes temporary files and renames them.
void write_volume(const Volume& vol, const std::string& path, const WriteOptions& options = {});

}  // namespace vvis
