// vvis info FILE: dimensions, voxel type, spacing, value range, bytes, format.
#include <cstdio>
#include <string>

#include "app/commands.h"
#include "core/io/dicom.h"
#include "core/io/io_util.h"

namespace vvis::app {

static std::string fmt_num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

static void print_info(const Volume& v) {
    const Dims& d = v.dims();
    const Spacing& s = v.spacing();
    const FormatInfo* f = nullptr;  // by the reader's name: a DICOM folder has no extension
    for (const FormatInfo& info : volume_formats())
        if (info.name == v.format) f = &info;
    std::printf("file:          %s\n", v.source.c_str());
    std::printf("format:        %s%s%s\n", v.format.c_str(), f ? " - " : "",
                f ? f->description.c_str() : "");
    std::printf("dimensions:    %lld x %lld x %lld\n", (long long)d.x, (long long)d.y,
                (long long)d.z);
    std::printf("voxel type:    %s", voxel_type_name(v.type()));
    if (v.type() == VoxelType::UInt16) std::printf(" (%d bits stored)", v.bits_stored());
    std::printf("\n");
    std::printf("spacing:       %s %s %s\n", fmt_num(s.x).c_str(), fmt_num(s.y).c_str(),
                fmt_num(s.z).c_str());
    std::printf("extent:        %s x %s x %s\n", fmt_num(double(d.x) * s.x).c_str(),
                fmt_num(double(d.y) * s.y).c_str(), fmt_num(double(d.z) * s.z).c_str());
    std::printf("value range:   %s .. %s", fmt_num(v.value_min()).c_str(),
                fmt_num(v.value_max()).c_str());
    if (v.rescale_slope() != 1 || v.rescale_intercept() != 0)
        std::printf(" stored, %s .. %s in data units (x %s + %s)",
                    fmt_num(v.to_data_units(v.value_min())).c_str(),
                    fmt_num(v.to_data_units(v.value_max())).c_str(),
                    fmt_num(v.rescale_slope()).c_str(), fmt_num(v.rescale_intercept()).c_str());
    std::printf("\n");
    std::printf("density map:   %s .. %s -> 0 .. 1\n", fmt_num(v.density_low()).c_str(),
                fmt_num(v.density_high()).c_str());
    if (v.nan_count() > 0)
        std::printf("non-finite:    %lld voxels (treated as density 0)\n",
                    (long long)v.nan_count());
    std::printf("voxels:        %lld\n", (long long)v.voxel_count());
    std::printf("bytes:         %zu (%s)\n", v.byte_count(),
                human_bytes(double(v.byte_count())).c_str());
    for (const VolumeNote& n : v.notes)
        std::printf("%-14s %s%s\n", (n.key + ":").c_str(), n.warning ? "warning: " : "",
                    n.text.c_str());
}

void add_info_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("info", "print dimensions, voxel type, spacing, value range");
    auto files = std::make_shared<std::vector<std::string>>();
    auto input = std::make_shared<InputOptions>();
    cmd->add_option("FILE", *files, "volume file (several .tif files: one TIFF series)")
        ->required();
    add_input_options(*cmd, *input);
    cmd->callback([files, input]() {
        // A DICOM folder holding several series: list them, then describe each.
        if (input->series.empty() && files->size() == 1 && io::is_dicom_path(files->front()) &&
            !io::iends_with(files->front(), ".dcm")) {
            const std::vector<io::DicomSeries> series = io::scan_dicom_series(*files);
            if (series.size() > 1) {
                std::printf("%s: %zu DICOM series (pick one with --series NUMBER or UID)\n%s",
                            files->front().c_str(), series.size(),
                            io::dicom_series_list(series).c_str());
                ReadOptions options = to_read_options(*input);
                for (size_t i = 0; i < series.size(); ++i) {
                    options.series = std::to_string(i + 1);
                    std::printf("\nseries %zu:\n", i + 1);
                    print_info(read_volume(*files, options));
                }
                return;
            }
        }
        const Volume v = read_volume(*files, to_read_options(*input));
        print_info(v);
    });
}

}  // namespace vvis::app
