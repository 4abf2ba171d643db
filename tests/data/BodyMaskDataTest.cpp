// Table removal on the shared real data (tests/unit/BodyMaskTest.cpp has the phantoms with exact
// truth): how much goes, measured once and written down here, and where it was.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "app/common/Study.h"
#include "segmentation/BodyMask.h"
#include "support/ImageCompare.h"

namespace clearview {
namespace {

using test::sharedData;

// The removed tissue (at or above the threshold, not in the body) and how much of it lies where
// `where(lps)` holds.
struct Removed {
    std::size_t voxels = 0, there = 0;
};
template <typename Where>
Removed removedTissue(const Volume& v, const seg::BodyMask& m, Where&& where) {
    Removed r;
    const Grid& g = v.grid;
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const std::size_t n = g.linearIndex(i, j, k);
                if (v.voxels[n] < -500 || m.labels[n] == seg::kBody)
                    continue;
                ++r.voxels;
                r.there += where(g.indexToLps({double(i), double(j), double(k)}));
            }
    return r;
}

// LPS extent of the grid along axis a.
std::pair<double, double> extent(const Grid& g, int a) {
    double lo = 1e300, hi = -1e300;
    for (const Vec3& c : g.cornersLps()) {
        lo = std::min(lo, c[a]);
        hi = std::max(hi, c[a]);
    }
    return {lo, hi};
}

TEST(BodyMaskData, AbdomenLosesItsTableBehindTheBack) {
    REQUIRE_SHARED_DATA();
    // The 3 mm TotalSegmentator abdomen lies on a table seen in its posterior slices: 7331 of its
    // 884964 voxels at or above -500 HU (0.83 %) go, all of them in the posterior 40 mm of its
    // field of view.
    app::StudyRequest r;
    r.volumeFile = sharedData("labels/totalseg-abdomen-ct.nii.gz");
    const app::Study s = app::loadStudy(r);
    const seg::BodyMask m = seg::findBody(s.volume);
    EXPECT_NEAR(double(m.tissueOutside) / double(m.tissueVoxels), 0.0083, 0.0015);
    const auto [lo, hi] = extent(s.volume.grid, 1);
    const Removed removed = removedTissue(s.volume, m, [hi = hi](Vec3 p) { return p.y > hi - 40; });
    EXPECT_GT(double(removed.there), 0.99 * double(removed.voxels))
        << "the table is behind the back";

    r.removeTable = true;
    const app::Study cleaned = app::loadStudy(r);
    ASSERT_TRUE(cleaned.tableRemoval);
    EXPECT_EQ(cleaned.tableRemoval->removedTissue, m.tissueOutside);
    EXPECT_NE(
        std::find(cleaned.notices.begin(), cleaned.notices.end(), cleaned.tableRemoval->notice),
        cleaned.notices.end());
    EXPECT_NE(cleaned.tableRemoval->notice.find("removed 0.8 % of the voxels at or above -500 HU"),
              std::string::npos)
        << cleaned.tableRemoval->notice;
    // In memory only, and once is enough: a second pass finds nothing more.
    Volume again = cleaned.volume;
    EXPECT_EQ(seg::removeOutsideBody(again).removedTissue, 0u);
    EXPECT_EQ(again.voxels, cleaned.volume.voxels);
}

TEST(BodyMaskData, TiltedHeadLosesTheHolderWallsAgainstItsEars) {
    REQUIRE_SHARED_DATA();
    // The GE head rests in a holder whose walls touch the ears: without the opening nothing comes
    // off (89 voxels); with it the walls go, 304687 of 13334362 voxels (2.3 %), all of them in the
    // outer quarters left and right; the head within 60 mm of its mid-plane loses nothing.
    app::StudyRequest r;
    r.dicomFolder = sharedData("ct/ge-head-tilt-gaps");
    const app::Study s = app::loadStudy(r);
    const seg::BodyMask m = seg::findBody(s.volume);
    EXPECT_NEAR(double(m.tissueOutside) / double(m.tissueVoxels), 0.0229, 0.004);
    const auto [lo, hi] = extent(s.volume.grid, 0);
    const double mid = (lo + hi) / 2, quarter = (hi - lo) / 4;
    const Removed removed =
        removedTissue(s.volume, m, [&](Vec3 p) { return std::abs(p.x - mid) > quarter; });
    EXPECT_GT(double(removed.there), 0.99 * double(removed.voxels))
        << "the holder's walls are at the sides";
    const Removed central =
        removedTissue(s.volume, m, [&](Vec3 p) { return std::abs(p.x - mid) < 60; });
    EXPECT_EQ(central.there, 0u);

    seg::BodyMaskOptions noOpening;
    noOpening.openingRadiusMm = 0;
    EXPECT_LT(seg::findBody(s.volume, noOpening).tissueOutside, 1000u)
        << "the holder touches the head";
}

TEST(BodyMaskData, SkullPhantomKeepsAllItsBone) {
    // The bundled head sample is a dry skull in a holder that does not touch it: the holder goes
    // (201557 of 908380 voxels, 22.2 %), and the opening, which splits the thin vault into pieces,
    // takes none of the skull: they touch the rest broadly and return. Exactly the body found
    // without any opening.
    const app::Study s = app::loadStudy(app::StudyRequest{"", "", "", "", "", "head"});
    const seg::BodyMask m = seg::findBody(s.volume);
    EXPECT_NEAR(double(m.tissueOutside) / double(m.tissueVoxels), 0.2219, 0.005);
    EXPECT_GT(m.returnedParts, 0);
    seg::BodyMaskOptions noOpening;
    noOpening.openingRadiusMm = 0;
    EXPECT_EQ(seg::findBody(s.volume, noOpening).labels, m.labels);
}

}  // namespace
}  // namespace clearview
