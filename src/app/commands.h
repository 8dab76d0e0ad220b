// The vvis sub-commands (DESIGN.md section 8). Each add_* registers one sub-command with its
// options and a callback on the CLI11 application; main.cpp maps errors to exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "core/volume.h"
#include "core/volume_io.h"

namespace vvis::app {

void add_info_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_histogram_command(CLI::App& app);
void add_tf_command(CLI::App& app);
void add_render_command(CLI::App& app);  // needs register_cpu_renderers() first
void add_compare_command(CLI::App& app);
void add_bench_command(CLI::App& app);

// Options every command that reads a volume shares: --raw and --spacing.
struct InputOptions {
    std::string raw;
    std::string spacing;  // "X,Y,Z"
};
void add_input_options(CLI::App& cmd, InputOptions& options);
ReadOptions to_read_options(const InputOptions& options);

// Parses "X,Y,Z" (three finite positive numbers); throws InputError naming `field`.
Spacing parse_spacing(const std::string& text, const std::string& field);

std::string human_bytes(double bytes);

// Parses an image size "WxH" with 1 <= W, H <= 16384; throws InputError naming `field`.
void parse_image_size(const std::string& text, const std::string& field, int* width, int* height);

}  // namespace vvis::app
