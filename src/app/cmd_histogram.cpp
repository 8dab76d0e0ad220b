// vvis histogram FILE -o OUT.png|OUT.csv: the 1D density histogram or, with --2d, density
// against sqrt gradient length (vvis manual 4.2); pictures as PNG, numbers as CSV.
#include <cstdio>
#include <string>

#include "app/commands.h"
#include "core/error.h"
#include "core/gradient.h"
#include "core/histogram.h"
#include "core/io/io_util.h"

namespace vvis::app {

void add_histogram_command(CLI::App& app) {
    auto* cmd =
        app.add_subcommand("histogram",
                           "write the density histogram (or --2d: density x sqrt gradient length, "
                           "log count) as a PNG picture or CSV numbers, by OUT's extension");
    auto files = std::make_shared<std::vector<std::string>>();
    auto input = std::make_shared<InputOptions>();
    auto out = std::make_shared<std::string>();
    auto csv = std::make_shared<std::string>();
    auto two_d = std::make_shared<bool>(false);
    auto linear = std::make_shared<bool>(false);
    auto bins = std::make_shared<int>(256);
    auto gradient = std::make_shared<std::string>("central");
    auto range = std::make_shared<std::string>("data");
    cmd->add_option("FILE", *files, "volume file")->required();
    cmd->add_option("-o,--output", *out, "output .png (picture) or .csv (numbers)")->required();
    cmd->add_option("--csv", *csv, "also write the numbers to this .csv file");
    cmd->add_flag("--2d", *two_d, "density against sqrt(gradient length / maximum)");
    cmd->add_flag("--linear", *linear, "1D picture: bar height linear in the count (default log)");
    cmd->add_option("--gradient", *gradient,
                    "--2d: voxel gradient estimate, central (default) or fourth-order");
    cmd->add_option("--bins", *bins, "bins per axis (default 256)")->check(CLI::Range(2, 4096));
    cmd->add_option("--range", *range,
                    "densities the bins span: data (default; the values the volume holds, which "
                    "for 16-bit data can be a small part of the type's range) or full (0..1)")
        ->check(CLI::IsMember({"data", "full"}));
    add_input_options(*cmd, *input);
    cmd->callback([=]() {
        const auto kind = [](const std::string& path) {
            if (io::iends_with(path, ".png")) return 'p';
            if (io::iends_with(path, ".csv")) return 'c';
            throw InputError(path, "--output", "needs a .png or .csv file name");
        };
        const char out_kind = kind(*out);
        if (!csv->empty() && !io::iends_with(*csv, ".csv"))
            throw InputError(*csv, "--csv", "needs a .csv file name");
        // Options the chosen histogram does not use: said, not silently dropped.
        if (!*two_d && *gradient != "central")
            std::fprintf(stderr, "vvis: warning: --gradient applies to --2d only: ignored\n");
        if (*linear && (*two_d || out_kind == 'c'))
            std::fprintf(stderr,
                         "vvis: warning: --linear applies to the 1D picture only: ignored\n");
        const GradientFilter filter = parse_gradient_option(*gradient);
        const Volume v = read_volume(*files, to_read_options(*input));
        const DensityRange r = *range == "full" ? DensityRange{} : data_density_range(v, *bins);
        const auto span = [&] {
            char text[160];
            std::snprintf(
                text, sizeof text, "densities %.6g..%.6g (data %.6g..%.6g)", r.lo, r.hi,
                v.to_data_units(v.density_low() + r.lo * (v.density_high() - v.density_low())),
                v.to_data_units(v.density_low() + r.hi * (v.density_high() - v.density_low())));
            return std::string(text);
        };
        std::vector<std::string> inputs = v.files;
        inputs.insert(inputs.end(), files->begin(), files->end());
        check_outputs(inputs, {{*out, "--output"}, {*csv, "--csv"}});
        if (*two_d) {
            const GradientField g = compute_gradients(v, filter);
            const Histogram2D h = compute_histogram_2d(v, g, *bins, *bins, r);
            if (out_kind == 'p')
                write_histogram_2d_png(h, *out);
            else
                write_histogram_2d_csv(h, *out);
            if (!csv->empty()) write_histogram_2d_csv(h, *csv);
            std::printf(
                "%s: 2D histogram %d x %d of %lld voxels, %s, max gradient length %g -> %s\n",
                v.source.c_str(), *bins, *bins, (long long)h.total, span().c_str(),
                double(h.gradient_max), out->c_str());
        } else {
            const Histogram1D h = compute_histogram(v, *bins, r);
            if (out_kind == 'p')
                write_histogram_png(h, *out, !*linear);
            else
                write_histogram_csv(h, *out);
            if (!csv->empty()) write_histogram_csv(h, *csv);
            std::printf("%s: histogram of %lld voxels in %d bins over %s -> %s\n", v.source.c_str(),
                        (long long)h.total, *bins, span().c_str(), out->c_str());
        }
    });
}

}  // namespace vvis::app
