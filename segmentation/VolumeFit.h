// Fitting a volume to what the GPU can hold: the per-axis integer reduction a grid needs to stay
// within the 3D texture limit and a memory budget, decided from the grid alone (before anything is
// allocated), and the box-filtered reduction itself. No I/O, no GL.
#pragma once

#include <array>
#include <cstddef>
#include <string>

#include "core/Volume.h"

namespace clearview::seg {

struct VolumeLimits {
    int maxTextureSize = 0;       // GL_MAX_3D_TEXTURE_SIZE; 0 = not known, not checked
    std::size_t budgetBytes = 0;  // for the 16-bit volume texture; 0 = no budget
    // The GL keeps textures in main memory (a software renderer such as Mesa's llvmpipe): the
    // texture is a second copy beside the volume the program holds (on thick slices the
    // renderer's smoothed copy a third), so the budget holds them all.
    bool textureInMainMemory = false;
};

struct VolumeFit {
    std::array<int, 3> factors{1, 1, 1};  // voxels averaged along i, j, k
    std::array<int, 3> dims{0, 0, 0};     // the reduced grid's size
    bool reduced() const { return factors != std::array<int, 3>{1, 1, 1}; }
};

// The smallest reduction within `limits`: each axis over the texture limit is divided first; then,
// while the 16-bit texture exceeds the budget, the axis whose reduced spacing is finest is divided
// further, among equally fine axes the longest (keeping voxels as near to cubes as possible). With
// textureInMainMemory the volume and its textures together stay within the budget.
VolumeFit planVolumeFit(const Grid& grid, const VolumeLimits& limits);

// The volume averaged over blocks of factors[0] x factors[1] x factors[2] voxels. Voxel centres of
// the result sit at the centres of their blocks in LPS, so the anatomy stays where it was; only a
// trailing partial block along an axis (which averages the voxels it has) is centred up to half a
// block from its voxel centre. The study and warnings are kept.
Volume downsample(const Volume& volume, std::array<int, 3> factors);

// The notice a user reads: what was reduced, to what, and why.
std::string fitNotice(const Grid& before, const VolumeFit& fit, const VolumeLimits& limits);

}  // namespace clearview::seg
