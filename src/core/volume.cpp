#include "core/volume.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"

namespace vvis {

size_t voxel_bytes(VoxelType type) {
    switch (type) {
        case VoxelType::UInt8:
            return 1;
        case VoxelType::UInt16:
        case VoxelType::Int16:
            return 2;
        case VoxelType::Float32:
            return 4;
    }
    return 1;
}

const char* voxel_type_name(VoxelType type) {
    switch (type) {
        case VoxelType::UInt8:
            return "uint8";
        case VoxelType::UInt16:
            return "uint16";
        case VoxelType::Int16:
            return "int16";
        case VoxelType::Float32:
            return "float32";
    }
    return "?";
}

bool parse_voxel_type(const std::string& name, VoxelType* type) {
    for (VoxelType t :
         {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32}) {
        if (name == voxel_type_name(t)) {
            *type = t;
            return true;
        }
    }
    return false;
}

int64_t checked_voxel_count(const Dims& dims, VoxelType type, const std::string& file,
                            const std::string& field) {
    const int64_t d[3] = {dims.x, dims.y, dims.z};
    for (int64_t n : d) {
        if (n <= 0)
            throw InputError(file, field,
                             "dimensions must be positive, got " + std::to_string(dims.x) + " " +
                                 std::to_string(dims.y) + " " + std::to_string(dims.z));
    }
    int64_t count = 1;
    for (int64_t n : d) {
        if (count > kMaxVoxelCount / n)
            throw InputError(file, field,
                             "dimensions " + std::to_string(dims.x) + " x " +
                                 std::to_string(dims.y) + " x " + std::to_string(dims.z) +
                                 " exceed the limit of 2^36 voxels");
        count *= n;
    }
    (void)voxel_bytes(type);  // 2^36 * 4 bytes still fits in int64
    return count;
}

void check_spacing(const Spacing& s, const std::string& file, const std::string& field) {
    for (double v : {s.x, s.y, s.z}) {
        // Below 1e-12 (or above 1e12) world units the camera's and the ray casters' float
        // positions lose the voxels (a spacing of 1e-40 rendered an empty image).
        if (!std::isfinite(v) || !(v >= 1e-12) || v > 1e12) {
            char text[160];
            std::snprintf(text, sizeof text,
                          "spacing must be three numbers from 1e-12 to 1e12, got %.6g %.6g %.6g",
                          s.x, s.y, s.z);
            throw InputError(file, field, text);
        }
    }
}

Volume::Volume(Dims dims, VoxelType type, Spacing spacing)
    : dims_(dims), spacing_(spacing), type_(type) {
    VVIS_CHECK(dims.x > 0 && dims.y > 0 && dims.z > 0);
    bits_stored_ = int(8 * voxel_bytes(type));
    storage_.assign(size_t(dims.count()) * voxel_bytes(type), 0);
    update_density_map();
}

template <class T>
static constexpr VoxelType type_of();
template <>
constexpr VoxelType type_of<uint8_t>() {
    return VoxelType::UInt8;
}
template <>
constexpr VoxelType type_of<uint16_t>() {
    return VoxelType::UInt16;
}
template <>
constexpr VoxelType type_of<int16_t>() {
    return VoxelType::Int16;
}
template <>
constexpr VoxelType type_of<float>() {
    return VoxelType::Float32;
}

template <class T>
T* Volume::voxels() {
    VVIS_CHECK(type_ == type_of<T>());
    return reinterpret_cast<T*>(storage_.data());
}
template <class T>
const T* Volume::voxels() const {
    VVIS_CHECK(type_ == type_of<T>());
    return reinterpret_cast<const T*>(storage_.data());
}
template uint8_t* Volume::voxels<uint8_t>();
template uint16_t* Volume::voxels<uint16_t>();
template int16_t* Volume::voxels<int16_t>();
template float* Volume::voxels<float>();
template const uint8_t* Volume::voxels<uint8_t>() const;
template const uint16_t* Volume::voxels<uint16_t>() const;
template const int16_t* Volume::voxels<int16_t>() const;
template const float* Volume::voxels<float>() const;

void Volume::set_bits_stored(int bits) {
    const int max_bits = int(8 * voxel_bytes(type_));
    if (type_ == VoxelType::UInt16 && bits >= 1 && bits <= 16) {
        bits_stored_ = bits;
    } else {
        bits_stored_ = max_bits;
    }
    update_density_map();
}

void Volume::set_rescale(double slope, double intercept) {
    rescale_slope_ = (std::isfinite(slope) && slope != 0) ? slope : 1.0;
    rescale_intercept_ = std::isfinite(intercept) ? intercept : 0.0;
}

double Volume::stored_value(size_t idx) const {
    return visit_voxels(*this, [idx](const auto* p) { return double(p[idx]); });
}

void Volume::update_value_range() {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    int64_t nans = 0;
    const size_t n = size_t(voxel_count());
    visit_voxels(*this, [&](const auto* p) {
        using T = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
        if constexpr (std::is_floating_point_v<T>) {
            float l = std::numeric_limits<float>::infinity(), h = -l;
            for (size_t i = 0; i < n; ++i) {
                const float v = p[i];
                if (!std::isfinite(v)) {
                    ++nans;
                    continue;
                }
                l = v < l ? v : l;
                h = v > h ? v : h;
            }
            lo = l;
            hi = h;
        } else {
            T l = std::numeric_limits<T>::max(), h = std::numeric_limits<T>::lowest();
            for (size_t i = 0; i < n; ++i) {
                l = p[i] < l ? p[i] : l;
                h = p[i] > h ? p[i] : h;
            }
            lo = l;
            hi = h;
        }
    });
    if (!(lo <= hi)) lo = hi = 0;  // empty or all NaN
    value_min_ = lo;
    value_max_ = hi;
    nan_count_ = nans;
    update_density_map();
}

void Volume::update_density_map() {
    double low = 0, high = 255;
    switch (type_) {
        case VoxelType::UInt8:
            high = 255;
            break;
        case VoxelType::UInt16:
            high = double((uint32_t(1) << bits_stored_) - 1);
            break;
        case VoxelType::Int16:
        case VoxelType::Float32:
            low = value_min_;
            high = value_max_;
            break;
    }
    if (!(high > low)) high = low + 1;  // constant data: everything maps to density 0
    density_scale_ = 1.0 / (high - low);
    density_offset_ = -low * density_scale_;
}

float Volume::density(size_t idx) const {
    const double v = stored_value(idx);
    if (!std::isfinite(v)) return 0.0f;  // NaN and +-Inf, as density_of (core/gradient.h)
    const double d = v * density_scale_ + density_offset_;
    return float(d < 0 ? 0 : (d > 1 ? 1 : d));
}

}  // namespace vvis
