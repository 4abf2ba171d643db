#include "segmentation/VolumeFit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/BlockAverage.h"

namespace clearview::seg {

namespace {

std::size_t textureBytes(const std::array<int, 3>& dims) {
    return std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]) * sizeof(int16_t);
}

// How many volume-sized copies of `fitted` the budget has to hold: the texture; with textures in
// main memory the volume the program holds beside it, and on thick slices the renderer's
// smoothed copy of the CT, a second texture (docs/RENDERING.md, 4.2).
std::size_t copiesOf(const Grid& fitted, const VolumeLimits& limits) {
    if (!limits.textureInMainMemory)
        return 1;
    return fitted.hasThickSlices() ? 3 : 2;
}

}  // namespace

VolumeFit planVolumeFit(const Grid& grid, const VolumeLimits& limits) {
    VolumeFit fit;
    auto update = [&] {
        for (int a = 0; a < 3; ++a)
            fit.dims[a] = blockCount(grid.dims[a], fit.factors[a]);
    };
    if (limits.maxTextureSize > 0)
        for (int a = 0; a < 3; ++a)
            fit.factors[a] = std::max(1, blockCount(grid.dims[a], limits.maxTextureSize));
    update();
    while (limits.budgetBytes > 0 &&
           textureBytes(fit.dims) * copiesOf(blockAveragedGrid(grid, fit.factors), limits) >
               limits.budgetBytes) {
        int finest = -1;
        for (int a = 0; a < 3; ++a) {
            if (fit.dims[a] <= 1)
                continue;
            if (finest < 0) {
                finest = a;
                continue;
            }
            const double sa = grid.spacing[a] * fit.factors[a],
                         sf = grid.spacing[finest] * fit.factors[finest];
            if (sa < sf - 1e-9 || (std::abs(sa - sf) <= 1e-9 && fit.dims[a] > fit.dims[finest]))
                finest = a;
        }
        if (finest < 0)
            break;  // a single voxel: nothing left to reduce
        ++fit.factors[finest];
        update();
    }
    return fit;
}

Volume downsample(const Volume& volume, std::array<int, 3> factors) {
    const Grid& g = volume.grid;
    Volume out = volume.describedLike();
    out.grid = blockAveragedGrid(g, factors);
    // A reduced plane that averaged a plane of no data holds none either.
    for (SliceGap& gap : out.gaps)
        if (gap.firstPlane <= gap.lastPlane) {
            gap.firstPlane /= factors[2];
            gap.lastPlane /= factors[2];
        }
    if (factors != std::array<int, 3>{1, 1, 1})
        out.reconstructions.push_back(reductionLine(out.grid, factors));
    out.voxels.assign(out.grid.voxelCount(), 0);
    const std::size_t plane = std::size_t(g.dims[0]) * std::size_t(g.dims[1]);
    for (int k = 0; k < out.grid.dims[2]; ++k) {
        const int first = k * factors[2], planes = std::min(g.dims[2], first + factors[2]) - first;
        averageSlab(&volume.voxels[std::size_t(first) * plane], planes, g.dims[0], g.dims[1],
                    factors, &out.voxels[out.grid.linearIndex(0, 0, k)]);
    }
    return out;
}

std::string fitNotice(const Grid& before, const VolumeFit& fit, const VolumeLimits& limits) {
    char text[512];
    const bool overTexture = limits.maxTextureSize > 0 && (before.dims[0] > limits.maxTextureSize ||
                                                           before.dims[1] > limits.maxTextureSize ||
                                                           before.dims[2] > limits.maxTextureSize);
    std::string why;
    if (overTexture)
        why = "the GPU's 3D texture limit of " + std::to_string(limits.maxTextureSize) +
              " voxels a side";
    if (limits.budgetBytes > 0 &&
        textureBytes(before.dims) * copiesOf(before, limits) > limits.budgetBytes) {
        if (!why.empty())
            why += " and ";
        why += "the volume memory budget of " + std::to_string(limits.budgetBytes >> 20) + " MB";
        if (limits.textureInMainMemory)
            why += std::string(
                       " (this GPU keeps textures in main memory: the volume and its texture") +
                   (before.hasThickSlices() ? ", and the smoothed copy of its thick slices," : "") +
                   " share the budget)";
    }
    std::snprintf(text, sizeof text,
                  "the volume (%dx%dx%d voxels of %.2f x %.2f x %.2f mm) is shown averaged over "
                  "%dx%dx%d voxel "
                  "blocks (%dx%dx%d voxels of %.2f x %.2f x %.2f mm) to fit %s; segment surfaces "
                  "exported as STL keep the full resolution",
                  before.dims[0], before.dims[1], before.dims[2], before.spacing[0],
                  before.spacing[1], before.spacing[2], fit.factors[0], fit.factors[1],
                  fit.factors[2], fit.dims[0], fit.dims[1], fit.dims[2],
                  before.spacing[0] * fit.factors[0], before.spacing[1] * fit.factors[1],
                  before.spacing[2] * fit.factors[2], why.c_str());
    return text;
}

}  // namespace clearview::seg
