// The empty-space skipping grids (render/VolumeTexture.h) against the definition, brute force:
// a brick's maximum covers its voxels and a one-voxel apron; each coarser level the 2x2x2 cells
// below it, with GL's mip sizes. A brick reported too low would hide a surface from the march.
// And the thick-slice prefilter the upload makes, against its definition voxel by voxel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "render/VolumeTexture.h"

namespace clearview {
namespace {

Volume randomVolume(std::array<int, 3> dims, unsigned seed) {
    Volume v;
    v.grid.dims = dims;
    v.voxels.resize(v.grid.voxelCount());
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> hu(-1024, 3000);
    for (int16_t& x : v.voxels)
        x = int16_t(hu(rng));
    return v;
}

TEST(BrickMaxima, EachBrickHoldsTheHighestVoxelOfItsCellAndApron) {
    for (const auto& dims :
         {std::array<int, 3>{9, 7, 5}, std::array<int, 3>{16, 4, 13}, std::array<int, 3>{1, 3, 2}})
        for (int brick : {2, 4, 8}) {
            const Volume v = randomVolume(dims, unsigned(dims[0] * 31 + brick));
            std::array<int, 3> b{};
            const std::vector<float> got = render::brickMaxima(v, brick, 32767.0, b);
            for (int a = 0; a < 3; ++a)
                ASSERT_EQ(b[a], (dims[a] + brick - 1) / brick);
            for (int bk = 0; bk < b[2]; ++bk)
                for (int bj = 0; bj < b[1]; ++bj)
                    for (int bi = 0; bi < b[0]; ++bi) {
                        int m = -32768;
                        for (int k = std::max(bk * brick - 1, 0);
                             k <= std::min(bk * brick + brick, dims[2] - 1); ++k)
                            for (int j = std::max(bj * brick - 1, 0);
                                 j <= std::min(bj * brick + brick, dims[1] - 1); ++j)
                                for (int i = std::max(bi * brick - 1, 0);
                                     i <= std::min(bi * brick + brick, dims[0] - 1); ++i)
                                    m = std::max(m, int(v.voxels[v.grid.linearIndex(i, j, k)]));
                        EXPECT_FLOAT_EQ(got[(std::size_t(bk) * b[1] + bj) * b[0] + bi], float(m))
                            << "brick " << bi << "," << bj << "," << bk << " of " << brick << "^3";
                    }
        }
}

TEST(BrickMaxima, CoarserLevelsCoverTheCellsBelowWithGlMipSizes) {
    const std::array<int, 3> fine{5, 4, 1};
    std::vector<float> level(static_cast<std::size_t>(fine[0] * fine[1] * fine[2]));
    for (std::size_t n = 0; n < level.size(); ++n)
        level[n] = float((n * 7) % 11);
    std::array<int, 3> dims = fine;
    const std::vector<float> coarse = render::coarserMaxima(level, dims);
    EXPECT_EQ(dims, (std::array<int, 3>{2, 2, 1}));
    // Every fine cell lies under the coarse cell its index maps to (clamped to the last).
    for (int j = 0; j < fine[1]; ++j)
        for (int i = 0; i < fine[0]; ++i) {
            const int ci = std::min(i / 2, dims[0] - 1), cj = std::min(j / 2, dims[1] - 1);
            EXPECT_GE(coarse[std::size_t(cj * dims[0] + ci)], level[std::size_t(j * fine[0] + i)])
                << i << "," << j;
        }
    // And each coarse cell is the highest of those, not more.
    EXPECT_FLOAT_EQ(coarse[1],
                    std::max({level[2], level[3], level[4], level[7], level[8], level[9]}));
}

}  // namespace
// The prefilter by its definition (docs/RENDERING.md, 4.2): one axis after another, each voxel
// the normalised Gaussian over the five voxels of its line around it (edge voxels continued),
// summed from the lowest index up in double, then std::lround and clamped to int16.
Volume prefilteredByDefinition(const Volume& v) {
    std::array<double, 2 * render::kSmoothingTaps + 1> w{};
    double sum = 0;
    for (int t = -render::kSmoothingTaps; t <= render::kSmoothingTaps; ++t) {
        const double x = t / render::kSmoothingSigmaVoxels;
        sum += w[std::size_t(t + render::kSmoothingTaps)] = std::exp(-0.5 * x * x);
    }
    for (double& x : w)
        x /= sum;
    Volume out = v;
    const std::array<int, 3> d = v.grid.dims;
    for (int axis = 0; axis < 3; ++axis) {
        const Volume in = out;
        for (int k = 0; k < d[2]; ++k)
            for (int j = 0; j < d[1]; ++j)
                for (int i = 0; i < d[0]; ++i) {
                    double r = 0;
                    for (int t = -render::kSmoothingTaps; t <= render::kSmoothingTaps; ++t) {
                        std::array<int, 3> at{i, j, k};
                        at[std::size_t(axis)] =
                            std::clamp(at[std::size_t(axis)] + t, 0, d[std::size_t(axis)] - 1);
                        r += w[std::size_t(t + render::kSmoothingTaps)] *
                             in.voxels[in.grid.linearIndex(at[0], at[1], at[2])];
                    }
                    out.voxels[out.grid.linearIndex(i, j, k)] =
                        int16_t(std::clamp(std::lround(r), -32768L, 32767L));
                }
    }
    return out;
}

TEST(SmoothingPrefilter, IsItsDefinitionBitForBit) {
    for (const auto& dims : {std::array<int, 3>{9, 7, 5}, std::array<int, 3>{1, 6, 3},
                             std::array<int, 3>{33, 2, 17}, std::array<int, 3>{4, 5, 1}}) {
        Volume v = randomVolume(dims, unsigned(dims[0] * 7 + dims[2]));
        // The extremes and exact halves: neighbours of +-32768/32767 and of odd pairs.
        for (std::size_t n = 0; n < v.voxels.size(); n += 3)
            v.voxels[n] = n % 2 ? int16_t(32767) : int16_t(-32768);
        const Volume got = render::smoothingPrefilter(v);
        const Volume want = prefilteredByDefinition(v);
        ASSERT_EQ(got.grid.dims, dims);
        for (std::size_t n = 0; n < want.voxels.size(); ++n)
            ASSERT_EQ(got.voxels[n], want.voxels[n])
                << "voxel " << n << " of " << dims[0] << "x" << dims[1] << "x" << dims[2];
    }
}

}  // namespace clearview
