// The exact Euclidean distance transform that the distance fields and the Segment Editor's
// margins share (Felzenszwalb and Huttenlocher's lower envelope, one axis at a time, anisotropic
// spacing, every core): segmentation/SignedDistance.cpp's, here for sites given as a mask.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/Math.h"

namespace clearview::seg {

// Squared distance (mm^2) between voxel centres, from every voxel of a box of `dims` voxels
// (`spacing` mm apart along i, j, k) to the nearest voxel where site[n] == siteValue, into `f`
// (as many values as `site`, all written; 1e20 where the box holds no such voxel).
void squaredDistance(const std::vector<uint8_t>& site, uint8_t siteValue,
                     const std::array<int, 3>& dims, const Vec3& spacing, std::vector<float>& f);

}  // namespace clearview::seg
