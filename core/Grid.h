// A regular voxel grid placed in the patient frame: LPS = origin + direction * diag(spacing) *
// index, index (i, j, k) from 0 at voxel centres, exactly as ITK and DICOM define it.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

#include "core/Math.h"

namespace clearview {

struct Grid {
    std::array<int, 3> dims{0, 0, 0};
    Vec3 spacing{1, 1, 1};  // mm between voxel centres along i, j, k
    Vec3 origin{0, 0, 0};   // LPS mm of voxel (0, 0, 0)
    Mat3 direction;         // columns: the LPS unit directions of i, j, k

    std::size_t voxelCount() const {
        return std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]);
    }
    std::size_t linearIndex(int i, int j, int k) const {
        return (std::size_t(k) * std::size_t(dims[1]) + std::size_t(j)) * std::size_t(dims[0]) +
               std::size_t(i);
    }
    // Thick slices or coarse voxels, which show as terraces on an iso-surface: a spacing 1.5 times
    // the finest or more (a 5 mm head of 0.5 mm pixels), or of 2 mm or more (a 3 mm abdomen).
    bool hasThickSlices() const {
        const double lo = std::min({spacing.x, spacing.y, spacing.z}),
                     hi = std::max({spacing.x, spacing.y, spacing.z});
        return hi >= 1.5 * lo || hi >= 2.0;
    }
    // Index (continuous, voxel units) -> LPS mm.
    Mat3 indexToLpsMatrix() const { return direction * Mat3::diagonal(spacing); }
    Vec3 indexToLps(Vec3 index) const { return origin + indexToLpsMatrix() * index; }
    // LPS mm -> continuous index.
    Vec3 lpsToIndex(Vec3 lps) const { return inverse(indexToLpsMatrix()) * (lps - origin); }
    // The eight corners of the voxel-centre hull, in LPS mm.
    std::array<Vec3, 8> cornersLps() const {
        std::array<Vec3, 8> c;
        for (int n = 0; n < 8; ++n)
            c[n] = indexToLps({(n & 1) ? dims[0] - 1.0 : 0.0, (n & 2) ? dims[1] - 1.0 : 0.0,
                               (n & 4) ? dims[2] - 1.0 : 0.0});
        return c;
    }
    Vec3 centerLps() const {
        return indexToLps({(dims[0] - 1) / 2.0, (dims[1] - 1) / 2.0, (dims[2] - 1) / 2.0});
    }
    // Length of the hull's diagonal in mm.
    double diagonalMm() const {
        return length(indexToLpsMatrix() * Vec3{dims[0] - 1.0, dims[1] - 1.0, dims[2] - 1.0});
    }
    bool sameAs(const Grid& o, double tolMm = 1e-3) const;
};

inline bool Grid::sameAs(const Grid& o, double tolMm) const {
    if (dims != o.dims)
        return false;
    for (const Vec3& c :
         {Vec3{0, 0, 0}, Vec3{dims[0] - 1.0, dims[1] - 1.0, dims[2] - 1.0},
          Vec3{dims[0] - 1.0, 0, 0}, Vec3{0, dims[1] - 1.0, 0}, Vec3{0, 0, dims[2] - 1.0}})
        if (length(indexToLps(c) - o.indexToLps(c)) > tolMm)
            return false;
    return true;
}

}  // namespace clearview
