// The viewer's preferences (vvis manual chapter 5), kept in ~/.vis.conf as "key = value"
// lines. Saving writes a temporary file and renames it; a file that cannot be read or
// parsed gives warnings and the defaults for what it got wrong, never an error.
#pragma once

#include <string>
#include <vector>

#include "core/gradient.h"

namespace vvis::app {

struct Preferences {
    // Texture method (5.1): texture size and slices as powers of two, 2^exponent.
    int texture_size_exponent = 8;  // 256
    int slices_exponent = 8;        // 256
    // RenderSettings::textures: stacks shown (1, or 2 blended by weight as vvis showed two of
    // three, 6.1), the texel format, the relative change of the slab length (or the light
    // direction) after which the stacks are re-classified (0 = once; the viewer never
    // re-classifies while the mouse drags), and texture-preint's gradient-aware slabs
    // (6.1.1: vvis's GUI used them; slower, so off by default here as on the command line).
    int texture_stacks = 1;
    std::string texture_format = "rgba8";
    double texture_reclassify = 0.02;
    bool preint_gradient_aware = false;
    // Ray casting (5.2): the image the CPU renderers compute (0 = the window's size), the
    // longest side of the preview image while dragging, the integration step.
    int image_width = 0, image_height = 0;
    int preview_size = 160;
    double step = 1.0;
    // Voxel gradients (core/gradient.h), saved by name ("central", "fourth-order").
    GradientFilter gradient_filter = GradientFilter::Central;
    // Shear-warp (6.3; RenderSettings::shearwarp): VolPack's minimum voxel opacity (0 =
    // exact) and the intermediate image's pixels per voxel (1..8).
    double shearwarp_min_opacity = 0;
    int shearwarp_intermediate_scale = 1;
    // Display (5.3): brightness at start, 0..255, 128 neutral.
    int brightness = 128;
    std::string renderer = "raycast-1";

    int texture_size() const { return 1 << texture_size_exponent; }
    int slices() const { return 1 << slices_exponent; }
    // Bytes of one stack of RGBA8 slices at these settings (the manual's 64 MiB example).
    long long stack_bytes() const { return 4LL * texture_size() * texture_size() * slices(); }
};

// ~/.vis.conf ($HOME), or "" when HOME is unset.
std::string default_preferences_path();

// Reads path; a missing file gives the defaults silently, a bad line a warning (appended
// to *warnings) and the default for that key.
Preferences load_preferences(const std::string& path, std::vector<std::string>* warnings);
// Atomic: temporary file + rename. Throws InputError when the folder is not writable.
// An existing file keeps what p does not change (merge_preferences_text).
void save_preferences(const Preferences& p, const std::string& path,
                      const Preferences* loaded = nullptr);
std::string preferences_to_text(const Preferences& p);
// The file's text `existing` with p's values: comments, blank lines, keys this version does
// not know and lines it cannot parse stay as they are, and so do the lines of preferences
// that p has as `loaded` has them (the preferences read at start-up; a value the user
// mistyped, read as the default, stays as typed unless the session changed it). Changed
// preferences replace their lines; changed ones the file lacks are appended. Without
// `loaded` every known key is written.
std::string merge_preferences_text(const std::string& existing, const Preferences& p,
                                   const Preferences* loaded);

}  // namespace vvis::app
