// The levels a study starts with (app/common/StudyDefaults.h): bone at 200 HU where at least
// 0.05 % of the voxels reach 300 HU, else the 99.5th percentile; both fitted to values that are not
// HU.
#include <gtest/gtest.h>

#include "app/common/Presets.h"
#include "app/common/StudyDefaults.h"
#include "render/ViewSettings.h"

namespace clearview {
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

TEST(StudyDefaults, BoneIsoIs200WhereAtLeastOneVoxelIn2000Reaches300) {
    EXPECT_EQ(app::defaultBoneIso(rampWith(5, 300)), 200);  // 5 of 10000: 0.05 %
    EXPECT_EQ(app::defaultBoneIso(rampWith(5, 2000)), 200);
    // One voxel fewer, or the five at 299: no bone; the 99.5th percentile of the ramp.
    EXPECT_EQ(app::defaultBoneIso(rampWith(4, 300)), 99);
    EXPECT_EQ(app::defaultBoneIso(rampWith(5, 299)), 99);
    EXPECT_EQ(app::defaultBoneIso(Volume{}), 200);
}

TEST(StudyDefaults, LevelsFollowValuesThatAreNotHu) {
    // The ramp read as bytes of (HU + 1024) / 8: -500 HU at 65.5.
    Volume v = rampWith(5, 2000);
    v.values.hounsfield = false;
    v.values.huPerValue = 8;
    v.values.huAtZero = -1024;
    v.values.skinValue = 65.5;
    EXPECT_NEAR(v.values.fromHu(-500), 65.5, 0.01);
    EXPECT_NEAR(v.values.toHu(65.5), -500, 1e-9);
    EXPECT_EQ(app::defaultSkinIso(v), 66);
    // 300 HU is 165.5 here: the five voxels at 2000 are bone, so bone goes at 200 HU, 153.
    EXPECT_EQ(app::defaultBoneIso(v), 153);
    render::ViewSettings s = app::skinBonePreset();
    s.layers[1].isoHu = 250;  // the user's: kept
    app::fitDefaultLayersToStudy(s, v, {true, false});
    EXPECT_EQ(s.layers[0].isoHu, 66);
    EXPECT_EQ(s.layers[1].isoHu, 250);
    app::fitDefaultLayersToStudy(s, v);
    EXPECT_EQ(s.layers[1].isoHu, 153);
}

}  // namespace
}  // namespace clearview
