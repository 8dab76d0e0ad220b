// The run-length-encoded classified volume of the shear-warp renderer, one per principal
// axis and reconstruction (shearwarp.h). Slice w along axis c holds rows along v, each a
// list of runs along u of samples that classify calls possibly visible; only the samples
// of the runs are stored, contiguously in run order, so compositing streams them.
//
//   linear:  a sample is the in-slice bilinear cell (u0, v0) with corners (u0..u0+1,
//            v0..v0+1) (the grid is padded by one clamped voxel at the far borders). The
//            cell is kept iff some material-table cell in its density-bin range x
//            gradient-bin range [0, max corner] is relevant: every density and gradient
//            length interpolated inside the cell falls in those bins, so a dropped cell can
//            never produce opacity or emission (exact, not merely conservative per bin).
//            A run [a, a+len) stores the columns a..a+len, each as the pair (row v0, row
//            v0+1), so the four taps of a cell are 32 contiguous bytes: one cache line
//            where the rows one after the other took two (the composite is bound by these
//            loads once early termination leaves few, scattered samples per row).
//   nearest: a sample is the voxel; kept iff its own material is relevant. A run stores
//            its len voxels.
// Relevant material: not transparent, and, with min_opacity > 0, opacity over one X
// spacing >= min_opacity.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "classify/material_table.h"
#include "core/memory.h"
#include "cpu/renderer.h"

namespace vvis {

struct SwSample {
    uint16_t density;  // round(density * 65535); stored_materials: the material-table cell
    int16_t g[3];      // world gradient / max gradient length * 32767
};

// The material-table cell (gradient bin * density bins + density bin) of a sample with
// density in [0, 1] and gg its squared quantised gradient (g / max * 32767 per component),
// as the composite classifies it: one definition for the composite and for the nearest
// encodings' stored materials, so both give the same cell bit for bit.
inline int sw_material_index(const MaterialTable& table, bool by_gradient, float density,
                             float gg) {
    const int db = table.density_bin(density);
    const int gb = by_gradient ? table.gradient_bin(std::sqrt(gg) * (1.0f / 32767.0f)) : 0;
    return gb * table.density_bins() + db;
}

struct SwRun {
    int32_t start = 0, length = 0;
    int64_t data = 0;  // first sample in the encoding's samples
};

// A slice's arrays come from the encoding's arena (core/memory.h: ChunkArena).
struct SwSlice {
    ArenaVector<int32_t> row_begin;  // runs of row r: runs[row_begin[r] .. row_begin[r+1])
    ArenaVector<SwRun> runs;
    int64_t sample_count = 0;  // samples of this slice's runs
    // The rows that have runs lie in [first_row, last_row] (none: first_row > last_row), so
    // that the composite passes the rows above and below a compact object without a look.
    int32_t first_row = 0, last_row = -1;
};

// Relevance of the material-table cells as a summed-area table over (density bin x
// gradient bin), for range queries.
class SwRelevance {
  public:
    SwRelevance(const MaterialTable& table, double sx, double min_opacity);
    bool relevant(int density_bin, int gradient_bin) const {
        return cell_[size_t(gradient_bin) * size_t(nd_) + size_t(density_bin)] != 0;
    }
    // Any relevant cell in [d0, d1] x [0, g1] (bins, inclusive)? (The encodings query from
    // gradient bin 0: the SAT's row 0 is all zeros, so two loads from one row.)
    bool any_from_zero(int d0, int d1, int g1) const {
        const int32_t* row = sat_.data() + size_t(g1 + 1) * size_t(nd_ + 1);
        return row[d1 + 1] > row[d0];
    }

  private:
    int nd_, ng_;
    std::vector<uint8_t> cell_;
    std::vector<int32_t> sat_;  // (nd+1) x (ng+1)
};

// Move-only: the slices' arrays live in its arena.
struct ShearWarpEncoding {
    ShearWarpEncoding() = default;
    ShearWarpEncoding(ShearWarpEncoding&&) = default;
    ShearWarpEncoding& operator=(ShearWarpEncoding&&) = default;
    ShearWarpEncoding(const ShearWarpEncoding&) = delete;
    ShearWarpEncoding& operator=(const ShearWarpEncoding&) = delete;

    int axis = 2, axis_u = 0, axis_v = 1;  // principal axis; in-slice axes (u fastest)
    int nu = 0, nv = 0, nw = 0;            // voxels along u, v, w
    bool linear = true;
    bool gradients = false;  // g[] filled in
    // Declared before the slices, so that it goes after them.
    std::unique_ptr<ChunkArena> arena;
    std::vector<SwSlice> slices;  // nw
    // Every slice's samples, slice after slice, in one buffer on huge pages: as separate
    // vectors per slice, a build spent most of its time in page faults (4 KiB pages here
    // cost ~3 ms per MiB to touch), and compositing walked 4 KiB pages through the TLB.
    LargeVector<SwSample> samples;
    // Nearest, where the material table has at most 65536 cells: each sample's density
    // field holds its material-table cell instead (sw_material_index of its density and
    // gradient), so that the composite does not classify a voxel again in every frame and
    // reads nothing besides the sample (a second array cost the 256^3 sphere a cache miss
    // per walk). Never for linear, whose samples are interpolated.
    bool stored_materials = false;
    int64_t encoded = 0;  // cells or voxels in runs
    double build_ms = 0;
    size_t byte_count() const;
};

// The volume's voxels as quantised samples (x fastest), what the encodings' samples are
// copied from: it depends on the volume and its gradients only, so after a TF edit the
// encodings are rebuilt from it without decoding and quantising the gradients again
// (as VolPack classifies from the raw voxels that vpVolumeNormals makes once per volume).
// 8 bytes per voxel (+ 1 or 2 for x_major).
struct SwVoxels {
    LargeVector<SwSample> samples;
    // 8- and 16-bit data: the stored values again, slice after slice along axis 0 with rows
    // of y (index y + ny (z + nz x)), so that planning axis 0's runs reads rows as the other
    // axes do (in the volume's own order a slice of axis 0 takes a cache line per voxel).
    // Empty for other data.
    LargeVector<uint8_t> x_major;
    double build_ms = 0;  // both
};
SwVoxels build_shearwarp_voxels(const Volume& volume, const GradientField* gradients);

// Per voxel (x fastest) its density and gradient bins in a material table of
// density_bins x gradient_bins cells, side by side (bins[2 i], bins[2 i + 1]): what planning
// the runs under a TF with gradient bins reads (pass 1). The bins depend on the volume, its
// gradients and the table's size, not on the TF's materials, so after a TF edit the runs are
// planned from 4 bytes per voxel instead of each voxel's gradient length again (the bundled
// sample under two boxes over density x gradient: pass 1 was ~90 % of an encoding's build).
struct SwBins {
    int density_bins = 0, gradient_bins = 0;
    LargeVector<uint16_t> bins;
    double build_ms = 0;
};
// From the voxel field of the same volume (and gradients).
SwBins build_shearwarp_bins(const Volume& volume, const SwVoxels& field,
                            const MaterialTable& table);

// Builds the encoding for one axis (parallel over slices; the result does not depend on
// the thread count). 8- and 16-bit data go through a per-value table of quantised density
// and density bin; where the TF ignores the gradient length, gradients are quantised only
// for the samples stored in runs. Two passes over the slices: the runs and their sample
// counts, then (the samples buffer allocated once at its exact size) the samples.
// With voxel_field (built from scene's volume and gradients), the samples are copied from
// it (and gradient bins read from it); the encoding is the same either way. 8- and 16-bit
// data under a TF without gradient bins are planned straight from the stored values.
// With bins as well (built from that field for this table's size; ignored otherwise), pass 1
// reads the bins from them; the encoding is again the same.
ShearWarpEncoding build_shearwarp_encoding(const Scene& scene, int axis, bool linear,
                                           double min_opacity,
                                           const SwVoxels* voxel_field = nullptr,
                                           const SwBins* bins = nullptr);

// The in-slice axes of a principal axis: x -> (y, z), y -> (x, z), z -> (x, y).
inline void shearwarp_slice_axes(int axis, int* u, int* v) {
    *u = axis == 0 ? 1 : 0;
    *v = axis == 2 ? 1 : 2;
}

}  // namespace vvis
