// Our parser of NIfTI-1 headers (.nii, .nii.gz): io/ImageHeaders.h says what the parsers share.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/Math.h"
#include "io/VoxelData.h"

namespace clearview::io {

inline constexpr std::size_t kNiftiHeaderBytes = 348;
inline constexpr std::uint64_t kMaxNiftiExtensionBytes = std::uint64_t(64) << 20;

struct NiftiPlacement {
    int code = 0;  // NIFTI_XFORM_*: 0 = none
    Mat3 matrix;   // index -> LPS mm (spacing included)
    Vec3 offset;   // LPS mm of voxel (0, 0, 0)
};

struct NiftiHeader {
    VoxelData data;  // one part: `path` from vox_offset (compressed for .nii.gz)
    std::array<double, 3> pixdim{1, 1, 1};
    NiftiPlacement qform, sform;
    double unitMm = 1;  // the file's spatial unit in mm (xyzt_units)
};

// `bytes`: at least the first 348 bytes of the (decompressed) file. `compressed`: a .nii.gz.
// Refuses: not NIfTI-1 (or NIfTI-2, a header/image pair), dimensions that are not positive, 4-D
// and larger images with more than one volume, RGB, complex and other voxel types that are not
// one scalar, a voxel size that is zero or not a number, a data offset that is not a byte offset
// (or, compressed, leaves more than 64 MB of header extensions).
NiftiHeader parseNiftiHeader(const std::string& bytes, const std::string& path, bool compressed);

// The largest distance (mm) between where the sform and the qform put the grid's corner voxels;
// 0 when the file does not give both.
double niftiPlacementDisagreementMm(const NiftiHeader& h);

}  // namespace clearview::io
