#include <chrono>
#include <cstdio>
#include <map>

#include "app/commands.h"
#include "core/error.h"
#include "core/io/io_util.h"

namespace vvis::app {

void add_input_options(CLI::App& cmd, InputOptions& options) {
    cmd.add_option("--raw", options.raw,
                   "read a headerless file laid out as WxHxD:type[:endian], type "
                   "uint8|uint16|int16|float32, endian little|big");
    cmd.add_option("--spacing", options.spacing,
                   "voxel spacing X,Y,Z in world units (overrides the file; TIFF series and "
                   ".fld files without extents default to 1,1,1)");
    cmd.add_option("--series", options.series,
                   "DICOM: the series to read from a folder holding several, by "
                   "SeriesInstanceUID or by its number in the list `vvis info` prints");
}

void print_volume_warnings(const Volume& v) {
    for (const VolumeNote& n : v.notes)
        if (n.warning)
            std::fprintf(stderr, "vvis: warning: %s: %s: %s\n", v.source.c_str(), n.key.c_str(),
                         n.text.c_str());
}

ReadOptions to_read_options(const InputOptions& options) {
    ReadOptions r;
    r.raw_description = options.raw;
    r.series = options.series;
    if (!options.spacing.empty()) r.spacing = parse_spacing(options.spacing, "--spacing");
    return r;
}

Spacing parse_spacing(const std::string& text, const std::string& field) {
    std::string spaced = text;
    for (char& c : spaced)
        if (c == ',' || c == 'x') c = ' ';
    const std::vector<double> v = io::parse_doubles(spaced, 3, "command line", field);
    const Spacing s{v[0], v[1], v[2]};
    check_spacing(s, "command line", field);
    return s;
}

void parse_image_size(const std::string& text, const std::string& field, int* width, int* height) {
    // Digits, 'x', digits: no signs, spaces or leading zeros' octal surprises; each side read
    // with a bound before it can overflow (sscanf's %d wrapped 4294967360 to 64).
    const auto side = [&](size_t* at, int* out) {
        long long v = 0;
        const size_t start = *at;
        while (*at < text.size() && text[*at] >= '0' && text[*at] <= '9') {
            v = v * 10 + (text[*at] - '0');
            if (v > 16384) return false;
            ++*at;
        }
        *out = int(v);
        return *at > start && v >= 1;
    };
    size_t at = 0;
    if (!side(&at, width) || at >= text.size() || text[at] != 'x' || !side(&++at, height) ||
        at != text.size())
        throw InputError("command line", field,
                         "needs WxH with 1 <= W, H <= 16384, got '" + text + "'");
}

GradientFilter parse_gradient_option(const std::string& name) {
    GradientFilter f = GradientFilter::Central;
    if (!parse_gradient_filter(name, &f))
        throw InputError(
            "command line", "--gradient",
            std::string("must be one of ") + gradient_filter_names() + ", got '" + name + "'");
    return f;
}

void check_outputs(const std::vector<std::string>& inputs, const std::vector<OutputFile>& outputs) {
    // Each path's identity once (a stat, or a canonical path), then lookups: a turntable of
    // 100000 frames costs 100000 of each, not their pairs.
    std::map<io::FileKey, std::string> in;
    for (const std::string& p : inputs) in.emplace(io::file_key(p), p);
    std::map<io::FileKey, const OutputFile*> out;
    for (const OutputFile& o : outputs) {
        if (o.path.empty()) continue;
        const io::FileKey k = io::file_key(o.path);
        if (const auto it = in.find(k); it != in.end())
            throw io::overwrite_error(o.path, o.field, it->second);
        const auto [it, added] = out.emplace(k, &o);
        if (!added)
            throw InputError(
                o.path, o.field,
                "is also where " + it->second->field + " goes; give each output its own file");
    }
}

void check_gzip_output(const std::string& out, bool gzip) {
    const FormatInfo* format = format_for_path(out);
    if (gzip && !(format && format->name == "nrrd"))
        throw InputError(out, "--gzip", "applies to NRRD output (.nrrd, .nhdr) only");
}

double write_volume_timed(const Volume& v, const std::string& out, bool gzip) {
    const auto t0 = std::chrono::steady_clock::now();
    WriteOptions w;
    w.gzip = gzip;
    write_volume(v, out, w);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string human_bytes(double bytes) {
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    int u = 0;
    while (bytes >= 1024 && u < 4) {
        bytes /= 1024;
        ++u;
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", bytes, units[u]);
    return buf;
}

}  // namespace vvis::app
