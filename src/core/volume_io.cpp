#include "core/volume_io.h"

#include <glob.h>
#include <sys/stat.h>

#include <algorithm>

#include "core/error.h"
#include "core/io/dicom.h"
#include "core/io/formats.h"
#include "core/io/io_util.h"

namespace vvis {

const std::vector<FormatInfo>& volume_formats() {
    static const std::vector<FormatInfo> formats = {
        {"dat", {".dat"}, true, true, "Erlangen/OpenQVis header + raw file"},
        {"fld", {".fld"}, true, true, "AVS field file (uniform, veclen 1)"},
        {"nrrd", {".nrrd", ".nhdr"}, true, true, "NRRD, attached or detached, raw or gzip"},
        {"nifti", {".nii", ".nii.gz"}, true, true, "NIfTI-1, optionally gzip-compressed"},
        {"metaimage", {".mhd", ".mha"}, true, true, "MetaImage header + raw, or attached"},
        {"den", {".den"}, true, true, "VolPack density file (uint8)"},
        {"raw", {".raw"}, true, true, "headerless voxels; reading needs --raw WxHxD:type:endian"},
        {"tiff", {".tif", ".tiff"}, true, false, "TIFF series or multi-page TIFF (import only)"},
        {"pvm", {".pvm"}, true, true, "Roettger's PVM/PVM2/PVM3, raw or DDS-compressed"},
        {"dicom",
         {".dcm", ".dicom", ".ima"},
         true,
         false,
         "DICOM series: a folder or slice files; --series picks one of several (import only)"},
    };
    return formats;
}

const FormatInfo* format_for_path(const std::string& path) {
    const FormatInfo* best = nullptr;
    size_t best_len = 0;
    for (const FormatInfo& f : volume_formats()) {
        for (const std::string& ext : f.extensions) {
            if (io::iends_with(path, ext) && ext.size() > best_len) {
                best = &f;
                best_len = ext.size();
            }
        }
    }
    return best;
}

static std::string format_list(bool writable) {
    std::string s;
    for (const FormatInfo& f : volume_formats()) {
        if (writable ? !f.writable : !f.readable) continue;
        for (const std::string& ext : f.extensions) s += (s.empty() ? "" : ", ") + ext;
    }
    return s;
}

const FormatInfo& writable_format_for_path(const std::string& path) {
    const FormatInfo* format = format_for_path(path);
    if (!format || !format->writable)
        throw InputError(path, "format",
                         "cannot write this file type; writable formats are " + format_list(true));
    return *format;
}

static bool has_glob_chars(const std::string& s) {
    return s.find_first_of("*?[") != std::string::npos;
}

static std::vector<std::string> expand_glob(const std::string& pattern) {
    glob_t g{};
    std::vector<std::string> out;
    if (::glob(pattern.c_str(), 0, nullptr, &g) == 0) {
        for (size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
    }
    ::globfree(&g);
    if (out.empty()) throw InputError(pattern, "path", "no file matches this pattern");
    return out;
}

Volume read_volume(const std::string& path, const ReadOptions& options) {
    return read_volume(std::vector<std::string>{path}, options);
}

Volume read_volume(const std::vector<std::string>& paths_in, const ReadOptions& options) {
    if (paths_in.empty()) throw InputError("", "input", "no input file given");
    std::vector<std::string> paths;
    for (const std::string& p : paths_in) {
        struct stat st;
        if (has_glob_chars(p) && ::stat(p.c_str(), &st) != 0) {
            const std::vector<std::string> matches = expand_glob(p);
            paths.insert(paths.end(), matches.begin(), matches.end());
        } else {
            paths.push_back(p);
        }
    }
    const std::string& first = paths.front();
    if (!options.raw_description.empty()) {
        if (paths.size() != 1) throw InputError(first, "raw", "--raw reads exactly one file");
        Volume v = io::read_raw(first, options.raw_description);
        if (options.spacing) v.set_spacing(*options.spacing);
        return v;
    }
    const FormatInfo* format = format_for_path(first);
    // A folder, .dcm files or files with the DICOM preamble: a DICOM series.
    if ((format && format->name == "dicom") || (!format && io::is_dicom_path(first))) {
        Volume v = io::read_dicom(paths, options.series);
        if (options.spacing) {
            check_spacing(*options.spacing, first, "--spacing");
            v.set_spacing(*options.spacing);
        }
        return v;
    }
    if (!options.series.empty())
        throw InputError(first, "--series", "applies to DICOM input (a folder or .dcm files) only");
    if (paths.size() > 1 || (format && format->name == "tiff")) {
        for (const std::string& p : paths) {
            const FormatInfo* f = format_for_path(p);
            if (!f || f->name != "tiff")
                throw InputError(p, "path",
                                 "several inputs are read as a TIFF series, but this is not a "
                                 ".tif/.tiff file");
        }
        return io::read_tiff_series(paths, options.spacing.value_or(Spacing{}));
    }
    io::file_size(first);  // a clear error for a missing path or a directory
    if (!format)
        throw InputError(first, "format",
                         "unknown file extension; readable formats are " + format_list(false));
    Volume v;
    const std::string& name = format->name;
    if (name == "dat")
        v = io::read_dat(first);
    else if (name == "fld")
        v = io::read_fld(first);
    else if (name == "nrrd")
        v = io::read_nrrd(first);
    else if (name == "nifti")
        v = io::read_nifti(first);
    else if (name == "metaimage")
        v = io::read_metaimage(first);
    else if (name == "den")
        v = io::read_den(first);
    else if (name == "pvm")
        v = io::read_pvm(first);
    else if (name == "raw")
        throw InputError(first, "format",
                         "a headerless raw file needs its layout: --raw WxHxD:type[:endian]");
    else
        throw InternalError("format without reader: " + name);
    if (options.spacing) {
        check_spacing(*options.spacing, first, "--spacing");
        v.set_spacing(*options.spacing);
    }
    return v;
}

void write_volume(const Volume& vol, const std::string& path, const WriteOptions& options) {
    const std::string& name = writable_format_for_path(path).name;
    // Never onto a file the volume was read from (the writers check their data files too).
    io::check_not_an_input(path, "output", vol.files);
    if (name == "dat")
        io::write_dat(vol, path);
    else if (name == "fld")
        io::write_fld(vol, path);
    else if (name == "nrrd")
        io::write_nrrd(vol, path, options.gzip);
    else if (name == "nifti")
        io::write_nifti(vol, path);
    else if (name == "metaimage")
        io::write_metaimage(vol, path);
    else if (name == "den")
        io::write_den(vol, path);
    else if (name == "raw")
        io::write_raw(vol, path);
    else if (name == "pvm")
        io::write_pvm(vol, path);
    else
        throw InternalError("format without writer: " + name);
}

}  // namespace vvis
