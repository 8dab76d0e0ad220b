// Texture-memory budgeting (vvis manual 5.1; DESIGN section 5): the texture plans a volume
// can be drawn with, their exact bytes, and whether this GL can hold them.
//
// A plan: texture size T = 2^k, slices S = 2^m per stack, how many stacks are resident
// (1: only the one in view, rebuilt at every stack switch; 2: the two the blended mode
// shows; 3: all, so rotating never rebuilds), and the texel layout:
//   rgba8 / rgba4     pre-classified RGBA slices (`texture`), 4 / 2 bytes per texel;
//   lum16+table       16-bit density slices + the pre-integration table in a shader
//                     (`texture-preint`, 2 bytes per texel, 6 when the TF shades, plus
//                     three 256 x 256 RGBA32F tables per stack);
//   3d-rgba8          one T x T x S RGBA8 3D texture (listed for comparison; vvis has no
//                     3D-texture renderer, so it is never rendered).
// Reproduces the manual's example: 256 slices of 256 x 256 RGBA need 64 MiB per stack.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gl/context.h"

namespace vvis::gl {

struct TexturePlan {
    int texture_size = 0, slices = 0, stacks = 1;
    std::string layout;  // rgba8, rgba4, lum16+table, 3d-rgba8
    int64_t bytes = 0;
    // The renderer and settings that draw it ("" for 3d-rgba8).
    std::string renderer, format;
    bool fits_limits = true;  // within MAX_TEXTURE_SIZE / MAX_3D_TEXTURE_SIZE and proxies
    std::string limit_note;
};

// Bytes of one plan (lit: the TF shades, so density slices carry lighting terms too).
int64_t plan_bytes(int texture_size, int slices, int stacks, const std::string& layout, bool lit);

// Every plan with T and S powers of two from 32 up to the next power of two at or above
// the volume's largest dimension (and S up to twice that), for the given layouts.
std::vector<TexturePlan> enumerate_plans(int largest_dimension, bool lit,
                                         const std::vector<std::string>& layouts);

// Checks each plan against the current context's limits (MAX_TEXTURE_SIZE,
// MAX_3D_TEXTURE_SIZE, and proxy textures of the plan's size and format).
void check_plan_limits(const Context& context, std::vector<TexturePlan>& plans);

}  // namespace vvis::gl
