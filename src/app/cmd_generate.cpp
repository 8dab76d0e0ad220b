// vvis generate ml|sphere N -o OUT: the synthetic volumes the tests and benches use
// (core/generators.h), written in the format of OUT's extension, so that a benchmark can be
// repeated elsewhere without carrying its data (scripts/gpu-run makes its 512^3 volume so).
#include <chrono>
#include <cstdio>
#include <string>

#include "app/commands.h"
#include "core/error.h"
#include "core/generators.h"
#include "core/io/io_util.h"

namespace vvis::app {

void add_generate_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "generate",
        "write a synthetic test volume: ml (Marschner-Lobb 1994, f_M = 6, alpha = 0.25, on "
        "[-1, 1]^3) or sphere (the benches' ball of radius 0.35 (N - 1), its surface smoothed "
        "over 2 voxels), N^3 voxels");
    auto kind = std::make_shared<std::string>();
    auto n = std::make_shared<int64_t>(0);
    auto out = std::make_shared<std::string>();
    auto type = std::make_shared<std::string>("uint8");
    auto gzip = std::make_shared<bool>(false);
    cmd->add_option("KIND", *kind, "ml or sphere")->required();
    cmd->add_option("N", *n, "voxels along each axis, 2..4096")->required();
    cmd->add_option("-o,--output", *out,
                    "output file: .dat .fld .nrrd .nhdr .nii .nii.gz .mhd .mha .den .raw .pvm")
        ->required();
    cmd->add_option("--type", *type, "uint8 (default), uint16, int16 or float32");
    cmd->add_flag("--gzip", *gzip, "NRRD: gzip-compress the data");
    cmd->callback([=]() {
        if (*kind != "ml" && *kind != "sphere")
            throw InputError("command line", "KIND", "must be ml or sphere, got '" + *kind + "'");
        if (*n < 2 || *n > 4096)
            throw InputError("command line", "N", "must lie in 2..4096, got " + std::to_string(*n));
        VoxelType t;
        if (!parse_voxel_type(*type, &t))
            throw InputError("command line", "--type",
                             "must be uint8, uint16, int16 or float32, got '" + *type + "'");
        writable_format_for_path(*out);  // said before the volume is made
        check_gzip_output(*out, *gzip);
        const uint64_t bytes = uint64_t(*n) * uint64_t(*n) * uint64_t(*n) * voxel_bytes(t);
        io::check_memory(bytes, "command line", "N");
        const auto t0 = std::chrono::steady_clock::now();
        const Volume v = *kind == "ml" ? make_marschner_lobb(*n, t) : make_test_sphere(*n, t);
        const double made_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        const double wrote_ms = write_volume_timed(v, *out, *gzip);
        std::printf("%s %lld^3 %s -> %s (made %.0f ms, wrote %.0f ms)\n", kind->c_str(),
                    (long long)*n, voxel_type_name(t), out->c_str(), made_ms, wrote_ms);
    });
}

}  // namespace vvis::app
