// Fitting volumes to the GPU: the reduction planned from the grid alone, and the reduced volume's
// geometry (every voxel where its block was in LPS).
#include <gtest/gtest.h>

#include <cmath>

#include "segmentation/VolumeFit.h"

namespace clearview::seg {
namespace {

Grid gridOf(int x, int y, int z, Vec3 spacing) {
    Grid g;
    g.dims = {x, y, z};
    g.spacing = spacing;
    return g;
}

TEST(VolumeFit, LargeCtWithinTheLimitsIsKept) {
    // 512 x 512 x 2000 at 16 bits is 1000 MiB: within GL's 2048 a side and a 2 GiB budget.
    const VolumeFit fit =
        planVolumeFit(gridOf(512, 512, 2000, {0.7, 0.7, 0.5}), {2048, std::size_t(2) << 30});
    EXPECT_FALSE(fit.reduced());
    EXPECT_EQ(fit.dims, (std::array<int, 3>{512, 512, 2000}));
}

TEST(VolumeFit, ThickSlicesInMainMemoryAlsoHoldTheSmoothedCopy) {
    // 512 x 512 x 300 slices of 3 mm (150 MiB): the volume, its texture and the renderer's
    // smoothed copy of the thick slices are three copies where textures live in main memory.
    const Grid g = gridOf(512, 512, 300, {0.7, 0.7, 3.0});
    ASSERT_TRUE(g.hasThickSlices());
    const VolumeLimits thrice{2048, std::size_t(400) << 20, true};
    const VolumeFit fit = planVolumeFit(g, thrice);
    const std::size_t bytes = std::size_t(fit.dims[0]) * fit.dims[1] * fit.dims[2] * 2;
    EXPECT_TRUE(fit.reduced()) << "3 x 150 MiB exceed 400 MiB";
    EXPECT_LE(3 * bytes, thrice.budgetBytes);
    EXPECT_LE(2 * (std::size_t(512) * 512 * 300 * 2), thrice.budgetBytes)
        << "two copies alone would fit: the smoothed copy is what reduces it";
    EXPECT_NE(fitNotice(g, fit, thrice).find("smoothed copy"), std::string::npos);
    EXPECT_FALSE(planVolumeFit(g, {2048, std::size_t(400) << 20, false}).reduced())
        << "a GPU of its own: the budget is the texture's";
}

TEST(VolumeFit, ATextureInMainMemorySharesTheBudgetWithTheVolume) {
    // llvmpipe: the texture is a second copy in main memory. 512 x 512 x 2000 (1000 MiB) twice
    // exceeds 1.5 GiB; once it does not.
    const Grid g = gridOf(512, 512, 2000, {0.7, 0.7, 0.5});
    const VolumeLimits once{2048, std::size_t(1536) << 20, false};
    const VolumeLimits twice{2048, std::size_t(1536) << 20, true};
    EXPECT_FALSE(planVolumeFit(g, once).reduced());
    const VolumeFit fit = planVolumeFit(g, twice);
    EXPECT_EQ(fit.factors, (std::array<int, 3>{1, 1, 2}));
    EXPECT_LE(2 * std::size_t(fit.dims[0]) * fit.dims[1] * fit.dims[2] * 2, twice.budgetBytes);
    EXPECT_NE(fitNotice(g, fit, twice).find("main memory"), std::string::npos);
    EXPECT_EQ(fitNotice(g, planVolumeFit(g, {2048, std::size_t(512) << 20, false}),
                        {2048, std::size_t(512) << 20, false})
                  .find("main memory"),
              std::string::npos);
}

TEST(VolumeFit, AxisBeyondTheTextureLimitIsHalved) {
    const VolumeFit fit = planVolumeFit(gridOf(512, 512, 3000, {0.7, 0.7, 0.5}), {2048, 0});
    EXPECT_EQ(fit.factors, (std::array<int, 3>{1, 1, 2}));
    EXPECT_EQ(fit.dims, (std::array<int, 3>{512, 512, 1500}));
}

TEST(VolumeFit, BudgetReducesTheFinestAxisFirst) {
    // 512^3 at 16 bits is 256 MiB. With 128 MiB the finest axis (i, 0.5 mm) is halved; with 64 MiB
    // j too (1 x 1 x 1 mm); with 32 MiB k, the longest of the three equally fine axes.
    const Grid g = gridOf(512, 512, 512, {0.5, 0.5, 1.0});
    EXPECT_FALSE(planVolumeFit(g, {2048, std::size_t(256) << 20}).reduced());
    EXPECT_EQ(planVolumeFit(g, {2048, std::size_t(128) << 20}).factors,
              (std::array<int, 3>{2, 1, 1}));
    EXPECT_EQ(planVolumeFit(g, {2048, std::size_t(64) << 20}).factors,
              (std::array<int, 3>{2, 2, 1}));
    EXPECT_EQ(planVolumeFit(g, {2048, std::size_t(32) << 20}).factors,
              (std::array<int, 3>{2, 2, 2}));
}

TEST(VolumeFit, ImpossibleBudgetEndsAtOneVoxel) {
    const VolumeFit fit = planVolumeFit(gridOf(7, 5, 3, {1, 1, 1}), {2048, 1});
    EXPECT_EQ(fit.dims, (std::array<int, 3>{1, 1, 1}));
}

TEST(Downsample, EveryVoxelSitsWhereItsBlockWas) {
    // A linear field of LPS on an oblique grid: the block average equals the field at the block's
    // centre, so each reduced voxel's value must match the field at its own LPS position.
    Volume v;
    v.grid = gridOf(10, 9, 8, {0.6, 0.8, 1.5});
    const double c = std::cos(0.3), s = std::sin(0.3);
    v.grid.direction = Mat3::fromColumns({c, s, 0}, {-s, c, 0}, {0, 0, 1});
    v.grid.origin = {-12.5, 30.25, 100};
    auto field = [](Vec3 p) { return 20 * p.x - 10 * p.y + 5 * p.z; };
    v.voxels.resize(v.grid.voxelCount());
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 10; ++i)
                v.voxels[v.grid.linearIndex(i, j, k)] = int16_t(
                    std::lround(field(v.grid.indexToLps({double(i), double(j), double(k)}))));
    v.study.seriesUid = "1.2.3";
    const Volume r = downsample(v, {2, 3, 2});
    EXPECT_EQ(r.grid.dims, (std::array<int, 3>{5, 3, 4}));
    EXPECT_NEAR(r.grid.spacing.x, 1.2, 1e-12);
    EXPECT_NEAR(r.grid.spacing.y, 2.4, 1e-12);
    EXPECT_NEAR(r.grid.spacing.z, 3.0, 1e-12);
    EXPECT_EQ(r.study.seriesUid, "1.2.3");
    for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 5; ++i)
                EXPECT_NEAR(r.at(i, j, k),
                            field(r.grid.indexToLps({double(i), double(j), double(k)})), 1.0)
                    << i << "," << j << "," << k;
}

TEST(Downsample, TrailingPartialBlockAveragesWhatItHas) {
    Volume v;
    v.grid = gridOf(5, 1, 1, {1, 1, 1});
    v.voxels = {0, 10, 20, 30, 100};
    const Volume r = downsample(v, {2, 1, 1});
    ASSERT_EQ(r.grid.dims[0], 3);
    EXPECT_EQ(r.at(0, 0, 0), 5);
    EXPECT_EQ(r.at(1, 0, 0), 25);
    EXPECT_EQ(r.at(2, 0, 0), 100);
    EXPECT_NEAR(r.grid.origin.x, 0.5, 1e-12);
}

TEST(VolumeFit, NoticeSaysWhatAndWhy) {
    const Grid g = gridOf(512, 512, 3000, {0.7, 0.7, 0.5});
    const VolumeLimits limits{2048, 0};
    const std::string n = fitNotice(g, planVolumeFit(g, limits), limits);
    EXPECT_NE(n.find("512x512x3000"), std::string::npos) << n;
    EXPECT_NE(n.find("512x512x1500"), std::string::npos) << n;
    EXPECT_NE(n.find("3D texture limit of 2048"), std::string::npos) << n;
}

}  // namespace
}  // namespace clearview::seg
