// One reader (and writer, where the format has one) per file in src/core/io/. The registry
// in volume_io.cpp dispatches by file name; these are the per-format entry points.
#pragma once

#include <string>
#include <vector>

#include "core/volume.h"

namespace vvis::io {

// Erlangen / OpenQVis .dat header + raw file (dat.cpp).
Volume read_dat(const std::string& path);
void write_dat(const Volume& vol, const std::string& path);  // writes path and <stem>.raw

// AVS field file .fld (fld.cpp).
Volume read_fld(const std::string& path);
void write_fld(const Volume& vol, const std::string& path);

// NRRD, attached .nrrd or detached .nhdr (nrrd.cpp).
Volume read_nrrd(const std::string& path);
// gzip selects the gzip encoding; .nhdr writes a detached header and <stem>.raw(.gz).
void write_nrrd(const Volume& vol, const std::string& path, bool gzip);

// NIfTI-1 .nii / .nii.gz (nifti.cpp); gzip by extension.
Volume read_nifti(const std::string& path);
void write_nifti(const Volume& vol, const std::string& path);

// MetaImage .mhd + raw, or .mha with the data attached (metaimage.cpp).
Volume read_metaimage(const std::string& path);
void write_metaimage(const Volume& vol, const std::string& path);

// VolPack .den (den.cpp): 62-byte header, uint8 voxels.
Volume read_den(const std::string& path);
void write_den(const Volume& vol, const std::string& path);

// Headerless raw with an explicit description "WxHxD:type[:endian]", e.g.
// "256x256x128:uint16:big" (raw.cpp). type: uint8|uint16|int16|float32; endian little|big.
Volume read_raw(const std::string& path, const std::string& description);
void write_raw(const Volume& vol, const std::string& path);

// Roettger's PVM / PVM2 / PVM3, raw or DDS-compressed (pvm.cpp; the codec in pvm.h). 8-bit
// and 16-bit (most significant byte first) voxels; PVM3's four strings become vol.notes.
Volume read_pvm(const std::string& path);
// Writes PVM3 (spacing, and the notes "description", "courtesy", "parameter", "comment"),
// uncompressed or as a DDS stream; uint8 and uint16 only.
void write_pvm(const Volume& vol, const std::string& path, bool dds = false);

// DICOM series import (dicom.cpp): see dicom.h.

// TIFF import (tiff.cpp): several single-image files (sorted naturally) or one multi-page
// file, 8/16-bit greyscale, all slices of one size. progress gets (done, total) slices.
Volume read_tiff_series(const std::vector<std::string>& paths, const Spacing& spacing);
bool natural_less(const std::string& a, const std::string& b);

}  // namespace vvis::io
