#include "app/preferences.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/gradient.h"
#include "core/io/io_util.h"

namespace vvis::app {

namespace {

std::string trim(const std::string& s) {
    const size_t a = s.find_first_not_of(" \t\r");
    if (a == std::string::npos) return "";
    const size_t b = s.find_last_not_of(" \t\r");
    return s.substr(a, b - a + 1);
}

bool parse_int(const std::string& v, int lo, int hi, int* out) {
    char* end = nullptr;
    errno = 0;
    const long x = std::strtol(v.c_str(), &end, 10);
    if (errno || end == v.c_str() || *end || x < lo || x > hi) return false;
    *out = int(x);
    return true;
}

bool parse_double(const std::string& v, double lo, double hi, double* out) {
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end || !std::isfinite(x) || x < lo || x > hi) return false;
    *out = x;
    return true;
}

// The shortest text that reads back as exactly x (an ostream's default 6 digits would
// round a step of 0.1234567 on every save).
std::string shortest(double x) {
    char buf[32];
    const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

}  // namespace

std::string default_preferences_path() {
    const char* home = std::getenv("HOME");
    return home && *home ? std::string(home) + "/.vis.conf" : "";
}

std::string preferences_to_text(const Preferences& p) {
    std::ostringstream o;
    o << "# vvis preferences (vvis manual chapter 5); written by the viewer\n"
      << "texture_size_exponent = " << p.texture_size_exponent << "\n"
      << "slices_exponent = " << p.slices_exponent << "\n"
      << "texture_stacks = " << p.texture_stacks << "\n"
      << "texture_format = " << p.texture_format << "\n"
      << "texture_reclassify = " << shortest(p.texture_reclassify) << "\n"
      << "preint_gradient_aware = " << (p.preint_gradient_aware ? 1 : 0) << "\n"
      << "image_width = " << p.image_width << "\n"
      << "image_height = " << p.image_height << "\n"
      << "preview_size = " << p.preview_size << "\n"
      << "step = " << shortest(p.step) << "\n"
      << "gradient_filter = " << gradient_filter_name(p.gradient_filter) << "\n"
      << "shearwarp_min_opacity = " << shortest(p.shearwarp_min_opacity) << "\n"
      << "shearwarp_intermediate_scale = " << p.shearwarp_intermediate_scale << "\n"
      << "brightness = " << p.brightness << "\n"
      << "renderer = " << p.renderer << "\n";
    return o.str();
}

Preferences load_preferences(const std::string& path, std::vector<std::string>* warnings) {
    Preferences p;
    if (path.empty()) return p;
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        if (errno != ENOENT && warnings)
            warnings->push_back(path + ": cannot be read (" + std::strerror(errno) +
                                "); using the defaults");
        return p;
    }
    const auto warn = [&](int line, const std::string& what) {
        if (warnings)
            warnings->push_back(path + ": line " + std::to_string(line) + ": " + what +
                                "; using the default");
    };
    std::string line;
    int number = 0;
    size_t total = 0;
    while (std::getline(f, line)) {
        ++number;
        total += line.size();
        if (total > (1u << 20)) {  // preferences are a few lines; this is not one
            warn(number, "file larger than 1 MiB, the rest ignored");
            break;
        }
        const std::string t = trim(line);
        if (t.empty() || t[0] == '#') continue;
        const size_t eq = t.find('=');
        if (eq == std::string::npos) {
            warn(number, "expected 'key = value'");
            continue;
        }
        const std::string key = trim(t.substr(0, eq)), value = trim(t.substr(eq + 1));
        bool ok = true;
        if (key == "texture_size_exponent")
            ok = parse_int(value, 1, 14, &p.texture_size_exponent);
        else if (key == "slices_exponent")
            ok = parse_int(value, 1, 14, &p.slices_exponent);
        else if (key == "texture_stacks")
            ok = parse_int(value, 1, 2, &p.texture_stacks);
        else if (key == "texture_format") {
            ok = value == "rgba8" || value == "rgba4" || value == "rgba16f";
            if (ok) p.texture_format = value;
        } else if (key == "texture_reclassify")
            ok = parse_double(value, 0, 1, &p.texture_reclassify);
        else if (key == "preint_gradient_aware") {
            int b = 0;
            ok = parse_int(value, 0, 1, &b);
            if (ok) p.preint_gradient_aware = b == 1;
        } else if (key == "image_width")
            ok = parse_int(value, 0, 16384, &p.image_width);
        else if (key == "image_height")
            ok = parse_int(value, 0, 16384, &p.image_height);
        else if (key == "preview_size")
            ok = parse_int(value, 16, 4096, &p.preview_size);
        else if (key == "step")
            ok = parse_double(value, 1e-3, 100, &p.step);
        else if (key == "gradient_filter")
            ok = parse_gradient_filter(value, &p.gradient_filter);
        else if (key == "shearwarp_min_opacity")
            ok = parse_double(value, 0, 1, &p.shearwarp_min_opacity);
        else if (key == "shearwarp_intermediate_scale")
            ok = parse_int(value, 1, 8, &p.shearwarp_intermediate_scale);
        else if (key == "brightness")
            ok = parse_int(value, 0, 255, &p.brightness);
        else if (key == "renderer") {
            ok = !value.empty() && value.size() < 64;
            if (ok) p.renderer = value;
        } else {
            warn(number, "unknown key '" + key + "'");
            continue;
        }
        if (!ok) warn(number, "bad value '" + value + "' for " + key);
    }
    return p;
}

namespace {

// The preferences as (key, value text) in the order preferences_to_text writes them.
std::vector<std::pair<std::string, std::string>> key_values(const Preferences& p) {
    std::vector<std::pair<std::string, std::string>> kv;
    std::istringstream in(preferences_to_text(p));
    std::string line;
    while (std::getline(in, line)) {
        const size_t eq = line.find('=');
        if (line.empty() || line[0] == '#' || eq == std::string::npos) continue;
        kv.emplace_back(trim(line.substr(0, eq)), trim(line.substr(eq + 1)));
    }
    return kv;
}

const std::string* value_of(const std::vector<std::pair<std::string, std::string>>& kv,
                            const std::string& key) {
    for (const auto& [k, v] : kv)
        if (k == key) return &v;
    return nullptr;
}

}  // namespace

std::string merge_preferences_text(const std::string& existing, const Preferences& p,
                                   const Preferences* loaded) {
    if (existing.empty()) return preferences_to_text(p);
    const auto now = key_values(p);
    const auto before = loaded ? key_values(*loaded) : decltype(now){};
    const auto changed = [&](const std::string& key) {
        return !loaded || *value_of(now, key) != *value_of(before, key);
    };
    std::vector<std::string> seen;
    std::string out;
    size_t at = 0;
    while (at < existing.size()) {
        size_t end = existing.find('\n', at);
        if (end == std::string::npos) end = existing.size();
        const std::string line = existing.substr(at, end - at);
        at = end + 1;
        const std::string t = trim(line);
        const size_t eq = t.find('=');
        const std::string key = eq == std::string::npos ? "" : trim(t.substr(0, eq));
        if (t.empty() || t[0] == '#' || !value_of(now, key)) {
            out += line + "\n";
            continue;
        }
        seen.push_back(key);
        out += changed(key) ? key + " = " + *value_of(now, key) + "\n" : line + "\n";
    }
    for (const auto& [k, v] : now)
        if (std::find(seen.begin(), seen.end(), k) == seen.end() && changed(k))
            out += k + " = " + v + "\n";
    return out;
}

void save_preferences(const Preferences& p, const std::string& path, const Preferences* loaded) {
    std::string existing;
    {
        std::ifstream f(path, std::ios::binary);
        if (f) {
            // At most what load_preferences reads, and one byte more to tell a larger file.
            existing.resize((size_t(1) << 20) + 1);
            f.read(existing.data(), std::streamsize(existing.size()));
            existing.resize(size_t(f.gcount()));
        }
    }
    // A file larger than preferences ever are is not the user's preferences (--prefs names
    // the wrong file): refused, not replaced.
    if (existing.size() > (size_t(1) << 20))
        throw InputError(path, "preferences",
                         "larger than 1 MiB, so not a preferences file: not replaced");
    const std::string text = merge_preferences_text(existing, p, loaded);
    io::write_file_atomic(
        path, [&](std::FILE* f) { io::write_bytes(f, text.data(), text.size(), path); });
}

}  // namespace vvis::app
