// Volume: a regular 3D grid of scalar voxels stored once in their own type.
//
// Conventions (DESIGN.md section 3): voxel (i, j, k) lives at i + nx*(j + ny*k), x fastest;
// its world position is (i*sx, j*sy, k*sz). Density is the voxel value mapped linearly to
// [0, 1]: uint8 over 0..255, uint16 over 0..2^bits_stored-1, int16 and float32 over their
// actual minimum..maximum (NaN ignored). All index maths is 64-bit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/memory.h"

namespace vvis {

enum class VoxelType { UInt8, UInt16, Int16, Float32 };

size_t voxel_bytes(VoxelType type);
const char* voxel_type_name(VoxelType type);  // "uint8", "uint16", "int16", "float32"
bool parse_voxel_type(const std::string& name, VoxelType* type);

struct Dims {
    int64_t x = 0, y = 0, z = 0;
    int64_t count() const { return x * y * z; }
    bool operator==(const Dims& o) const { return x == o.x && y == o.y && z == o.z; }
    bool operator!=(const Dims& o) const { return !(*this == o); }
};

// One fact a reader reports about a volume: "orientation" -> "oblique, ...".
struct VolumeNote {
    std::string key;
    std::string text;
    bool warning = false;
};

struct Spacing {
    double x = 1, y = 1, z = 1;
    bool operator==(const Spacing& o) const { return x == o.x && y == o.y && z == o.z; }
};

// Largest voxel count any reader accepts before it even looks at the file (2^36, 64 Gi
// voxels): a header claiming more is refused before allocating.
constexpr int64_t kMaxVoxelCount = int64_t(1) << 36;

// Checks that dims are positive and their product (times bytes per voxel) neither
// overflows nor exceeds kMaxVoxelCount; throws InputError naming file and field.
int64_t checked_voxel_count(const Dims& dims, VoxelType type, const std::string& file,
                            const std::string& field);

// Throws InputError unless every axis' spacing lies in [1e-12, 1e12].
void check_spacing(const Spacing& spacing, const std::string& file, const std::string& field);

class Volume {
  public:
    Volume() = default;
    // Allocates zeroed voxels. dims must already be checked (checked_voxel_count).
    Volume(Dims dims, VoxelType type, Spacing spacing = {});

    const Dims& dims() const { return dims_; }
    const Spacing& spacing() const { return spacing_; }
    void set_spacing(const Spacing& s) { spacing_ = s; }
    VoxelType type() const { return type_; }
    int64_t voxel_count() const { return dims_.count(); }
    bool empty() const { return voxel_count() == 0; }

    // Significant bits of unsigned integer data (e.g. 12 for CT stored in uint16).
    int bits_stored() const { return bits_stored_; }
    void set_bits_stored(int bits);

    size_t index(int64_t i, int64_t j, int64_t k) const {
        return size_t(i + dims_.x * (j + dims_.y * k));
    }

    uint8_t* bytes() { return storage_.data(); }
    const uint8_t* bytes() const { return storage_.data(); }
    size_t byte_count() const { return storage_.size(); }

    template <class T>
    T* voxels();
    template <class T>
    const T* voxels() const;

    // The stored value of voxel idx, converted to double (no rescaling).
    double stored_value(size_t idx) const;

    // Recomputes value_min/value_max from the voxels (NaN ignored) and the density map.
    // Readers call it once after filling the voxels.
    void update_value_range();
    double value_min() const { return value_min_; }  // actual stored minimum
    double value_max() const { return value_max_; }  // actual stored maximum
    int64_t nan_count() const { return nan_count_; }

    // density = stored * density_scale + density_offset, clamped to [0, 1]; NaN and
    // +-Inf -> 0 (density_of, core/gradient.h).
    double density_scale() const { return density_scale_; }
    double density_offset() const { return density_offset_; }
    // The stored values mapped to density 0 and 1.
    double density_low() const { return -density_offset_ / density_scale_; }
    double density_high() const { return (1.0 - density_offset_) / density_scale_; }
    float density(size_t idx) const;

    // Data units (e.g. Hounsfield units): data = stored * rescale_slope + rescale_intercept,
    // from NIfTI scl_slope/scl_inter or DICOM RescaleSlope/RescaleIntercept.
    double rescale_slope() const { return rescale_slope_; }
    double rescale_intercept() const { return rescale_intercept_; }
    void set_rescale(double slope, double intercept);
    double to_data_units(double stored) const {
        return stored * rescale_slope_ + rescale_intercept_;
    }

    // Where the volume came from: the format name ("dat", "nrrd", ...) and the path; files:
    // every file the reader read, the header's data files and a series' slices included
    // (empty for generated volumes), so that no output replaces one of them.
    std::string format;
    std::string source;
    std::vector<std::string> files;
    // What a reader found worth telling (`vvis info` prints it), in order: DICOM series,
    // orientation and slice spacing, PVM3 description strings. Warnings (uneven DICOM slice
    // spacing) are printed by `vvis convert` too.
    std::vector<VolumeNote> notes;

  private:
    void update_density_map();

    Dims dims_;
    Spacing spacing_;
    VoxelType type_ = VoxelType::UInt8;
    int bits_stored_ = 8;
    LargeVector<uint8_t> storage_;  // huge pages for big volumes (core/memory.h)
    double value_min_ = 0, value_max_ = 0;
    int64_t nan_count_ = 0;
    double density_scale_ = 1.0 / 255.0, density_offset_ = 0;
    double rescale_slope_ = 1, rescale_intercept_ = 0;
};

// Type dispatch: calls f(T* voxels) (const T* for a const Volume) with the volume's
// element type.
namespace detail {
template <class V, class F>
decltype(auto) visit_voxels(V& v, F&& f) {
    switch (v.type()) {
        case VoxelType::UInt8:
            return f(v.template voxels<uint8_t>());
        case VoxelType::UInt16:
            return f(v.template voxels<uint16_t>());
        case VoxelType::Int16:
            return f(v.template voxels<int16_t>());
        case VoxelType::Float32:
            break;
    }
    return f(v.template voxels<float>());
}
}  // namespace detail

template <class F>
decltype(auto) visit_voxels(const Volume& v, F&& f) {
    return detail::visit_voxels(v, std::forward<F>(f));
}
template <class F>
decltype(auto) visit_voxels(Volume& v, F&& f) {
    return detail::visit_voxels(v, std::forward<F>(f));
}

}  // namespace vvis
