// vvis convert IN... -o OUT: any readable input to any writable format, chosen by OUT's
// extension. The output is written to a temporary file and renamed.
#include <chrono>
#include <cstdio>
#include <string>

#include "app/commands.h"
#include "core/error.h"
#include "core/io/io_util.h"

namespace vvis::app {

void add_convert_command(CLI::App& app) {
    auto* cmd =
        app.add_subcommand("convert",
                           "convert a volume (or a TIFF series: several files, a glob, or one "
                           "multi-page TIFF) to the format of OUT's extension");
    auto files = std::make_shared<std::vector<std::string>>();
    auto input = std::make_shared<InputOptions>();
    auto out = std::make_shared<std::string>();
    auto gzip = std::make_shared<bool>(false);
    auto bits = std::make_shared<int>(0);
    cmd->add_option("IN", *files, "input volume file(s)")->required();
    cmd->add_option("-o,--output", *out,
                    "output file: .dat .fld .nrrd .nhdr .nii .nii.gz .mhd .mha .den .raw .pvm")
        ->required();
    cmd->add_flag("--gzip", *gzip, "NRRD: gzip-compress the data");
    cmd->add_option("--bits", *bits, "uint16 only: bits stored (e.g. 12 for CT)")
        ->check(CLI::Range(1, 16));
    add_input_options(*cmd, *input);
    cmd->callback([=]() {
        check_outputs(*files, {{*out, "--output"}});
        const FormatInfo* format = format_for_path(*out);
        const std::string out_format = format ? format->name : "";
        // The formats with a place for uint16's bits stored (12-bit CT): the others read back
        // as 16 bits, so the densities would change.
        const bool keeps_bits = out_format == "dat" || out_format == "fld" || out_format == "nrrd";
        check_gzip_output(*out, *gzip);
        const auto t0 = std::chrono::steady_clock::now();
        Volume v = read_volume(*files, to_read_options(*input));
        print_volume_warnings(v);
        if (*bits) {
            if (v.type() != VoxelType::UInt16)
                throw InputError(*out, "--bits", "applies to uint16 volumes only");
            if (v.value_max() >= double(uint32_t(1) << *bits))
                throw InputError(*out, "--bits",
                                 "the data holds values up to " +
                                     std::to_string(int64_t(v.value_max())) + ", more than " +
                                     std::to_string(*bits) + " bits");
            if (!keeps_bits && format)
                throw InputError(*out, "--bits",
                                 "this format has no place for the bits stored; use .nrrd, "
                                 ".nhdr, .dat or .fld");
            v.set_bits_stored(*bits);
        }
        if (v.type() == VoxelType::UInt16 && v.bits_stored() < 16 && !keeps_bits && format)
            std::fprintf(stderr,
                         "vvis: warning: %s has no place for the %d bits stored: it reads back "
                         "as 16 bits, its densities over 0..65535 instead of 0..%u (.nrrd, "
                         ".nhdr, .dat and .fld keep them)\n",
                         out->c_str(), v.bits_stored(), (1u << v.bits_stored()) - 1);
        // What the output format has no place for is said, not dropped silently.
        if ((v.rescale_slope() != 1 || v.rescale_intercept() != 0) && out_format != "nifti" &&
            format)
            std::fprintf(stderr,
                         "vvis: warning: %s has no place for the data units (stored * %g + %g): "
                         "it keeps the stored values, and reads back without the units (.nii "
                         "and .nii.gz keep them)\n",
                         out->c_str(), v.rescale_slope(), v.rescale_intercept());
        for (const VolumeNote& n : v.notes)
            if (!n.warning && (n.key == "orientation" || n.key == "origin"))  // DICOM's
                std::fprintf(stderr,
                             "vvis: warning: %s keeps the voxel grid and spacing, not the "
                             "input's %s (%s)\n",
                             out->c_str(), n.key.c_str(), n.text.c_str());
        const Spacing sp = v.spacing();
        if (out_format == "den" && !(sp.x == 1 && sp.y == 1 && sp.z == 1))
            std::fprintf(stderr,
                         "vvis: warning: %s (VolPack .den) has no place for the spacing %g, %g, "
                         "%g: it reads back as 1, 1, 1 (give --spacing when reading it)\n",
                         out->c_str(), sp.x, sp.y, sp.z);
        const double read_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        const double wrote_ms = write_volume_timed(v, *out, *gzip);
        std::printf("%s: %lld x %lld x %lld %s -> %s (read %.0f ms, wrote %.0f ms)\n",
                    v.source.c_str(), (long long)v.dims().x, (long long)v.dims().y,
                    (long long)v.dims().z, voxel_type_name(v.type()), out->c_str(), read_ms,
                    wrote_ms);
        if (out_format == "raw")  // headerless: how to read it back
            std::printf(
                "%s: headerless; read it with --raw %lldx%lldx%lld:%s:little "
                "--spacing %s,%s,%s\n",
                out->c_str(), (long long)v.dims().x, (long long)v.dims().y, (long long)v.dims().z,
                voxel_type_name(v.type()), io::format_exact(sp.x).c_str(),
                io::format_exact(sp.y).c_str(), io::format_exact(sp.z).c_str());
    });
}

}  // namespace vvis::app
