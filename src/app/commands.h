// The vvis sub-commands (DESIGN.md section 8). Each add_* registers one sub-command with its
// options and a callback on the CLI11 application; main.cpp maps errors to exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "core/volume.h"
#include "core/volume_io.h"
#include "cpu/renderer.h"

namespace vvis::app {

void add_info_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_generate_command(CLI::App& app);
void add_histogram_command(CLI::App& app);
void add_tf_command(CLI::App& app);
void add_render_command(CLI::App& app);  // needs register_cpu_renderers() first
void add_compare_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_budget_command(CLI::App& app);  // GL builds only (VVIS_HAVE_GL)

// Options every command that reads a volume shares: --raw, --spacing and --series.
struct InputOptions {
    std::string raw;
    std::string spacing;  // "X,Y,Z"
    std::string series;   // DICOM SeriesInstanceUID or list number
};
void add_input_options(CLI::App& cmd, InputOptions& options);
ReadOptions to_read_options(const InputOptions& options);
// Prints the reader's warning notes (Volume::notes) on stderr: "vvis: warning: FILE: KEY: TEXT".
void print_volume_warnings(const Volume& v);

// Parses "X,Y,Z" (three finite positive numbers); throws InputError naming `field`.
Spacing parse_spacing(const std::string& text, const std::string& field);

std::string human_bytes(double bytes);

// An InputError naming --gzip unless out is NRRD (said before any volume is read or made).
void check_gzip_output(const std::string& out, bool gzip);
// Writes a volume in the format of out's extension and returns the milliseconds it took.
double write_volume_timed(const Volume& v, const std::string& out, bool gzip);

// An InputError naming an output and its option when it is one of the inputs (by name, or as
// the same file under another name: "./a.nrrd", a link; io::FileKey) or another output:
// writing it would replace a file the command read or just wrote. Empty paths are skipped.
// inputs: the volume's files (Volume::files: data files and slices included) and the TF.
struct OutputFile {
    std::string path, field;
};
void check_outputs(const std::vector<std::string>& inputs, const std::vector<OutputFile>& outputs);

// The renderer NAME from the registry for a --backend (cmd_render.cpp): "" = CPU renderers
// on the CPU and GL renderers through EGL; a GL back end with a CPU renderer uploads and
// draws its image. Unknown names and back ends are InputErrors listing the valid ones.
std::unique_ptr<Renderer> create_renderer_for_backend(const std::string& name,
                                                      const std::string& backend, int device);

// Parses an image size "WxH" with 1 <= W, H <= 16384; throws InputError naming `field`.
void parse_image_size(const std::string& text, const std::string& field, int* width, int* height);
// --gradient NAME (core/gradient.h); an InputError listing the filters for any other name.
GradientFilter parse_gradient_option(const std::string& name);

}  // namespace vvis::app
