// DICOM series import through GDCM (dicom.cpp): a folder of slice files, or the slice files
// themselves, one or several series; `vvis info` lists the series of a folder.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/volume.h"

namespace vvis::io {

// One series (SeriesInstanceUID) among the DICOM image files of an input.
struct DicomSeries {
    std::string uid;          // SeriesInstanceUID (0020,000E)
    std::string description;  // SeriesDescription (0008,103E)
    std::string modality;     // Modality (0008,0060)
    int64_t number = 0;       // SeriesNumber (0020,0011), 0 when absent
    int64_t rows = 0, columns = 0;
    std::vector<std::string> files;  // its image files, in the order found
};

// True for a folder, a .dcm / .dicom / .ima file, or a file with the DICOM preamble ('DICM' at
// byte 128): an input the DICOM reader takes.
bool is_dicom_path(const std::string& path);

// The series among paths (one folder, whose files are read but not its subfolders, or
// slice files), in SeriesNumber order. In a folder, files that are not DICOM images are
// skipped; named files must all be DICOM images. A damaged DICOM file is an InputError.
std::vector<DicomSeries> scan_dicom_series(const std::vector<std::string>& paths);

// Lines "  1: UID  'description'  20 slices, MR 256 x 256" for messages and `vvis info`.
std::string dicom_series_list(const std::vector<DicomSeries>& series);

// Reads one series as a volume. Where paths hold several, `series` picks one by
// SeriesInstanceUID or by its number in dicom_series_list; otherwise it may be empty.
Volume read_dicom(const std::vector<std::string>& paths, const std::string& series);

}  // namespace vvis::io
