// Segment statistics and resampling of label maps by physical position.
#include <gtest/gtest.h>

#include <cmath>

#include "core/Error.h"
#include "segmentation/LabelOps.h"
#include "segmentation/SignedDistance.h"

namespace clearview {
namespace {

LabelMap boxMap() {
    LabelMap m;
    m.grid.dims = {10, 8, 6};
    m.grid.spacing = {2, 2, 3};
    m.grid.origin = {-10, 5, 40};
    m.labels.assign(m.grid.voxelCount(), 0);
    // Label 3: the block i 2..4, j 1..2, k 0..1; label 7: the single voxel (9, 7, 5).
    for (int k = 0; k <= 1; ++k)
        for (int j = 1; j <= 2; ++j)
            for (int i = 2; i <= 4; ++i)
                m.labels[m.grid.linearIndex(i, j, k)] = 3;
    m.labels[m.grid.linearIndex(9, 7, 5)] = 7;
    m.segments = {{3, "three", {1, 2, 3}}, {7, "seven", {4, 5, 6}}};
    return m;
}

TEST(LabelOps, CountsAndCentroidsInLps) {
    const auto stats = seg::segmentStats(boxMap());
    ASSERT_EQ(stats.size(), 2u);
    EXPECT_EQ(stats[0].value, 3);
    EXPECT_EQ(stats[0].voxels, 12u);
    // index centroid (3, 1.5, 0.5) -> LPS origin + (6, 3, 1.5)
    EXPECT_NEAR(stats[0].centroidLps.x, -4, 1e-12);
    EXPECT_NEAR(stats[0].centroidLps.y, 8, 1e-12);
    EXPECT_NEAR(stats[0].centroidLps.z, 41.5, 1e-12);
    EXPECT_EQ(stats[1].voxels, 1u);
    EXPECT_NEAR(stats[1].centroidLps.x, 8, 1e-12);
}

TEST(LabelOps, ResampleOntoSameGridIsIdentity) {
    const LabelMap m = boxMap();
    const LabelMap r = seg::resampleNearest(m, m.grid);
    EXPECT_EQ(r.labels, m.labels);
    EXPECT_EQ(r.segments.size(), m.segments.size());
}

TEST(LabelOps, ResampleFollowsPhysicalPosition) {
    const LabelMap m = boxMap();
    // A finer grid (1 mm) over the same space, stored with a flipped i axis.
    Grid t;
    t.dims = {20, 16, 12};
    t.spacing = {1, 1, 1.5};
    t.direction = Mat3::diagonal({-1, 1, 1});
    t.origin = m.grid.indexToLps({9.25, -0.25, -0.25});
    const LabelMap r = seg::resampleNearest(m, t);
    for (int k = 0; k < t.dims[2]; ++k)
        for (int j = 0; j < t.dims[1]; ++j)
            for (int i = 0; i < t.dims[0]; ++i) {
                const Vec3 src = m.grid.lpsToIndex(t.indexToLps({double(i), double(j), double(k)}));
                const long si = std::lround(src.x), sj = std::lround(src.y),
                           sk = std::lround(src.z);
                const bool inside = si >= 0 && sj >= 0 && sk >= 0 && si < 10 && sj < 8 && sk < 6;
                const int expected =
                    inside ? m.labels[m.grid.linearIndex(int(si), int(sj), int(sk))] : 0;
                ASSERT_EQ(r.labels[t.linearIndex(i, j, k)], expected) << i << "," << j << "," << k;
            }
    EXPECT_GT(seg::overlapVoxels(m, t), 0u);
}

TEST(LabelOps, DisjointGridsDoNotOverlap) {
    const LabelMap m = boxMap();
    Grid far = m.grid;
    far.origin = far.origin + Vec3{0, 0, 500};
    EXPECT_EQ(seg::overlapVoxels(m, far), 0u);
}

// A ball of radius 12 mm on an anisotropic, rotated grid: the signed distance at any point within
// the margin is |p - c| - 12 to within the voxel discretisation (half the coarsest spacing).
TEST(SignedDistance, BallOnAnAnisotropicGrid) {
    LabelMap m;
    m.grid.dims = {60, 50, 30};
    m.grid.spacing = {1.0, 1.2, 2.0};
    const double c = std::cos(0.4), sn = std::sin(0.4);
    m.grid.direction = Mat3::fromColumns({c, sn, 0}, {-sn, c, 0}, {0, 0, 1});
    m.grid.origin = {-20, 10, 100};
    const Vec3 centre = m.grid.indexToLps({30, 25, 15});
    m.labels.assign(m.grid.voxelCount(), 0);
    for (int k = 0; k < 30; ++k)
        for (int j = 0; j < 50; ++j)
            for (int i = 0; i < 60; ++i)
                if (length(m.grid.indexToLps({double(i), double(j), double(k)}) - centre) <= 12)
                    m.labels[m.grid.linearIndex(i, j, k)] = 4;
    m.segments = {Segment{4, "ball", {255, 0, 0}}};
    const seg::SignedDistanceField f = seg::signedDistance(m, {4}, 15);
    for (const Vec3 dir :
         {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}, normalize(Vec3{1, -1, 0.5})})
        for (double r : {0.0, 5.0, 11.0, 12.0, 13.0, 20.0, 26.0}) {
            const auto d = f.at(centre + dir * r);
            ASSERT_TRUE(d.has_value()) << r;
            EXPECT_NEAR(*d, r - 12, 1.2) << "at " << r << " mm from the centre";
        }
    EXPECT_FALSE(f.at(centre + Vec3{0, 0, 60}).has_value()) << "beyond the margin";
    EXPECT_THROW(seg::signedDistance(m, {9}), InputError);
}

}  // namespace
}  // namespace clearview
