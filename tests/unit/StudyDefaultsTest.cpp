// The bone iso-value a study starts with (app/common/StudyDefaults.h): 300 HU where at least
// 0.05 % of the voxels reach it, else the 99.5th percentile.
#include <gtest/gtest.h>

#include "app/common/StudyDefaults.h"

namespace cv {
namespace {

// 10000 voxels (two whole counting blocks and a part): 100 each of 0..99 HU, and `count` voxels
// past the first blocks set to `hu`.
Volume rampWith(int count, int16_t hu) {
    Volume v;
    v.grid.dims = {100, 10, 10};
    v.voxels.resize(v.grid.voxelCount());
    for (std::size_t i = 0; i < v.voxels.size(); ++i)
        v.voxels[i] = int16_t(i / 100);
    for (int n = 0; n < count; ++n)
        v.voxels[9000 + std::size_t(n)] = hu;
    return v;
}

TEST(StudyDefaults, BoneIsoIs300WhereAtLeastOneVoxelIn2000ReachesIt) {
    EXPECT_EQ(app::defaultBoneIsoHu(rampWith(5, 300)), 300);  // 5 of 10000: 0.05 %
    EXPECT_EQ(app::defaultBoneIsoHu(rampWith(5, 2000)), 300);
    // One voxel fewer, or the five at 299: no bone; the 99.5th percentile of the ramp.
    EXPECT_EQ(app::defaultBoneIsoHu(rampWith(4, 300)), 99);
    EXPECT_EQ(app::defaultBoneIsoHu(rampWith(5, 299)), 99);
    EXPECT_EQ(app::defaultBoneIsoHu(Volume{}), 300);
}

}  // namespace
}  // namespace cv
