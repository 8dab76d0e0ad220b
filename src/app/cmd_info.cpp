// vvis info FILE: dimensions, voxel type, spacing, value range, bytes, format.
#include <cstdio>
#include <string>

#include "app/commands.h"

namespace vvis::app {

static std::string fmt_num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

static void print_info(const Volume& v) {
    const Dims& d = v.dims();
    const Spacing& s = v.spacing();
    const FormatInfo* f = format_for_path(v.source);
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
}

void add_info_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("info", "print dimensions, voxel type, spacing, value range");
    auto files = std::make_shared<std::vector<std::string>>();
    auto input = std::make_shared<InputOptions>();
    cmd->add_option("FILE", *files, "volume file (several .tif files: one TIFF series)")
        ->required();
    add_input_options(*cmd, *input);
    cmd->callback([files, input]() {
        const Volume v = read_volume(*files, to_read_options(*input));
        print_info(v);
    });
}

}  // namespace vvis::app
