// A volume made coarser by averaging blocks of voxels: the reduced grid and the average of one
// slab, shared by seg::downsample (a whole volume in memory) and the DICOM reader (which reduces
// slab by slab while it decodes, so a series beyond the volume budget is never held whole).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "core/Grid.h"

namespace clearview::io {

// How many blocks of `factor` voxels cover `size` voxels (a last, partial block included).
inline int blockCount(int size, int factor) {
    return (size + factor - 1) / factor;
}

// The grid of `grid` averaged over blocks of factors[0] x factors[1] x factors[2] voxels. Voxel
// centres of the result sit at the centres of their blocks in LPS, so the anatomy stays where it
// was; only a trailing partial block along an axis (which averages the voxels it has) is centred
// up to half a block from its voxel centre.
Grid blockAveragedGrid(const Grid& grid, const std::array<int, 3>& factors);

// One plane of the reduced grid from the slab of `planes` consecutive planes (1 to factors[2],
// fewer only for the last slab) of `columns` x `rows` voxels each, stored one after another:
// each output voxel the rounded mean of the voxels of its block.
void averageSlab(const int16_t* slab, int planes, int columns, int rows,
                 const std::array<int, 3>& factors, int16_t* out);

// "reduced to 256 x 256 x 300 voxels (averaged 2 x 2 x 2)": the reconstruction line of a
// Volume reduced onto `reduced`.
inline std::string reductionLine(const Grid& reduced, const std::array<int, 3>& factors) {
    auto n = [](int v) { return std::to_string(v); };
    return "reduced to " + n(reduced.dims[0]) + " x " + n(reduced.dims[1]) + " x " +
           n(reduced.dims[2]) + " voxels (averaged " + n(factors[0]) + " x " + n(factors[1]) +
           " x " + n(factors[2]) + ")";
}

}  // namespace clearview::io
