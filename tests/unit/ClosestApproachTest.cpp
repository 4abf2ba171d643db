// Closest approach on phantoms of known gap: two spheres 7.0 mm apart, a sphere 12 mm under a flat
// skin, with the scan's cut faces and air that opens onto them close by (neither may count).
#include <gtest/gtest.h>

#include <cmath>

#include "app/common/ClosestApproach.h"
#include "core/Error.h"

namespace clearview {
namespace {

constexpr double kRadius = 10;

app::Study emptyStudy(const Grid& g, int16_t hu) {
    app::Study s;
    s.volume.grid = g;
    s.volume.voxels.assign(g.voxelCount(), hu);
    LabelMap m;
    m.grid = g;
    m.labels.assign(g.voxelCount(), 0);
    m.segments = {{1, "tumour", {200, 60, 60}}, {2, "vessel", {60, 60, 200}}};
    m.sourcePath = "phantom-labels.nii.gz";
    s.labels = m;
    return s;
}

// Labels the voxels whose centres lie within `radius` of `centre` (LPS).
void addBall(app::Study& s, int label, Vec3 centre, double radius) {
    const Grid& g = s.labels->grid;
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i)
                if (length(g.indexToLps({double(i), double(j), double(k)}) - centre) <= radius)
                    s.labels->labels[g.linearIndex(i, j, k)] = uint16_t(label);
}

render::ViewSettings skinAndTumour() {
    render::ViewSettings v;
    render::Layer skin;
    skin.role = render::LayerRole::Context;
    skin.isoHu = -500;
    render::Layer tumour;
    tumour.role = render::LayerRole::Focus;
    tumour.source = render::LayerSource::Segment;
    tumour.name = "tumour";
    v.layers = {skin, tumour};
    return v;
}

struct SpherePair {
    app::Study study;
    Vec3 a, b;  // centres
};

// Two balls of radius 10 mm whose surfaces are 7.0 mm apart along `axis` (centres 27 mm apart).
SpherePair spheres(const Grid& g, Vec3 axis) {
    SpherePair p{emptyStudy(g, 0), {}, {}};
    const Vec3 mid = g.centerLps() + Vec3{0.31, -0.27, 0.17};  // off the voxel centres
    p.a = mid - normalize(axis) * (kRadius + 3.5);
    p.b = mid + normalize(axis) * (kRadius + 3.5);
    addBall(p.study, 1, p.a, kRadius);
    addBall(p.study, 2, p.b, kRadius);
    return p;
}

void expectSevenMillimetres(const SpherePair& p, double voxel) {
    const app::ClosestApproach c = app::closestApproach(p.study, {}, {"tumour", "vessel"});
    EXPECT_NEAR(c.distanceMm, 7.0, voxel) << "surface to surface; the centres are 27 mm apart";
    EXPECT_LT(c.distanceMm, 27.0 - 2 * kRadius + voxel);
    // Each point on its own sphere, on the side facing the other.
    EXPECT_NEAR(length(c.lpsA - p.a), kRadius, voxel);
    EXPECT_NEAR(length(c.lpsB - p.b), kRadius, voxel);
    const Vec3 u = normalize(p.b - p.a);
    EXPECT_GT(dot(normalize(c.lpsA - p.a), u), 0.95);
    EXPECT_GT(dot(normalize(c.lpsB - p.b), -u), 0.95);
    EXPECT_NEAR(length(c.lpsB - c.lpsA), c.distanceMm, 1e-9);
    EXPECT_EQ(c.nameA, "tumour");
    EXPECT_EQ(c.nameB, "vessel");
    // With two segments the hotspot sits between them.
    EXPECT_NEAR(length(c.hotspotLps - (c.lpsA + c.lpsB) * 0.5), 0, 1e-9);
}

TEST(ClosestApproach, TwoSpheresSevenMillimetresApart) {
    Grid g;
    g.dims = {72, 48, 48};
    expectSevenMillimetres(spheres(g, {1, 0, 0}), 1.0);
}

TEST(ClosestApproach, TwoSpheresOnAThickSliceObliqueGrid) {
    // The abdomen sample's orientation (i right to left, j anterior to posterior flipped), thick
    // slices, the spheres apart along a diagonal.
    Grid g;
    g.dims = {90, 90, 30};
    g.spacing = {0.7, 0.7, 2.5};
    g.direction = Mat3::diagonal({-1, -1, 1});
    g.origin = {150, 20, -300};
    expectSevenMillimetres(spheres(g, {1, 1, 1}), 2.5);
}

TEST(ClosestApproach, OverlappingSegmentsAreZeroApart) {
    Grid g;
    g.dims = {48, 40, 40};
    app::Study s = emptyStudy(g, 0);
    const Vec3 c = g.centerLps();
    addBall(s, 1, c - Vec3{6, 0, 0}, kRadius);
    addBall(s, 2, c + Vec3{6, 0, 0},
            kRadius);  // overwrites part of the first: they touch over a disc
    const app::ClosestApproach r = app::closestApproach(s, {}, {"tumour", "vessel"});
    EXPECT_EQ(r.distanceMm, 0);
    // Where they meet: on the vessel's cap that bounds the tumour (x from c.x - 4 to c.x), at the
    // middle of it.
    EXPECT_GT(r.lpsA.x, c.x - 4 - 1.0);
    EXPECT_LT(r.lpsA.x, c.x + 1.0);
    EXPECT_LT(std::hypot(r.lpsA.y - c.y, r.lpsA.z - c.z), 2.0);
    EXPECT_EQ(r.lpsA, r.lpsB);
}

// Air above y = skin, soft tissue (40 HU) below, down to the scan's end at j = dims - 1 and on
// every side; a 10 mm ball 12 mm beneath the skin, 3.5 mm from the scan's bottom face and 2 mm from
// its k = 0 face (cut faces: were they skin, the answer would be 2 mm).
struct SkinPhantom {
    app::Study study;
    double skinY = 0;
    Vec3 ball;
};

SkinPhantom skinPhantom() {
    Grid g;
    g.dims = {60, 56, 40};
    SkinPhantom p{emptyStudy(g, 40), 0, {}};
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < 20; ++j)
            for (int i = 0; i < g.dims[0]; ++i)
                p.study.volume.voxels[g.linearIndex(i, j, k)] = -1000;
    p.skinY = 19 + 500.0 / 1040.0;  // where the CT crosses -500 HU between j = 19 and 20
    p.ball = {30.2, p.skinY + 12 + kRadius, 12};
    addBall(p.study, 1, p.ball, kRadius);
    return p;
}

TEST(ClosestApproach, SphereTwelveMillimetresUnderFlatSkin) {
    const SkinPhantom p = skinPhantom();
    const app::ClosestApproach c = app::closestApproach(p.study, skinAndTumour(), {"tumour"});
    EXPECT_NEAR(c.distanceMm, 12.0, 1.0);
    EXPECT_NEAR(c.lpsB.y, p.skinY, 0.01) << "on the skin, not on a cut face";
    EXPECT_NEAR(c.lpsA.y, p.ball.y - kRadius, 1.0);
    EXPECT_NEAR(c.lpsA.x, p.ball.x, 2.0);
    EXPECT_NEAR(c.lpsB.x, p.ball.x, 2.0);
    EXPECT_EQ(c.nameB, "iso:-500");
    // With the context the hotspot goes on the skin, where it clears.
    EXPECT_EQ(c.hotspotLps, c.lpsB);
}

TEST(ClosestApproach, AirOpenOnlyToACutFaceIsNotSkin) {
    // A tube of air inside the body, 2 mm beside the ball, open only where the scan cuts it at
    // k = 0 (the lungs or the bowel at the scan's end): its wall is not skin.
    SkinPhantom p = skinPhantom();
    const Grid& g = p.study.volume.grid;
    const Vec3 axis{p.ball.x + kRadius + 2 + 4, p.ball.y, 0};
    for (int k = 0; k < 25; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i)
                if (std::hypot(i - axis.x, j - axis.y) <= 4)
                    p.study.volume.voxels[g.linearIndex(i, j, k)] = -1000;
    const app::ClosestApproach c = app::closestApproach(p.study, skinAndTumour(), {"tumour"});
    EXPECT_NEAR(c.distanceMm, 12.0, 1.0);
    EXPECT_NEAR(c.lpsB.y, p.skinY, 0.01);
}

TEST(ClosestApproach, ToAContextSegment) {
    Grid g;
    g.dims = {72, 48, 48};
    const SpherePair p = spheres(g, {0, 1, 1});
    render::ViewSettings v;
    render::Layer vessel;
    vessel.role = render::LayerRole::Context;
    vessel.source = render::LayerSource::Segment;
    vessel.name = "vessel";
    v.layers = {vessel};
    const app::ClosestApproach c = app::closestApproach(p.study, v, {"tumour"});
    EXPECT_NEAR(c.distanceMm, 7.0, 1.0);
    EXPECT_EQ(c.nameB, "segment:vessel");
    EXPECT_EQ(c.hotspotLps, c.lpsB);
    EXPECT_THROW(app::closestApproach(p.study, v, {"vessel"}), UsageError) << "the context itself";
}

TEST(ClosestApproach, RefusesWhatItCannotMeasure) {
    const SkinPhantom p = skinPhantom();
    EXPECT_THROW(app::closestApproach(p.study, {}, {"tumour"}), UsageError) << "no context layer";
    EXPECT_THROW(app::closestApproach(p.study, skinAndTumour(), {"unicorn"}), InputError);
    app::Study noLabels = p.study;
    noLabels.labels.reset();
    EXPECT_THROW(app::closestApproach(noLabels, skinAndTumour(), {"tumour"}), InputError);
    EXPECT_THROW(app::closestApproach(p.study, skinAndTumour(), {"tumour", "vessel"}), InputError)
        << "no voxel is labelled vessel";
}

// Distances print as finely as the voxels allow: half the coarsest spacing, rounded down to 0.1,
// 0.2, 0.5, 1, 2 or 5 mm.
TEST(ClosestApproach, DistancesPrintAsFinelyAsTheVoxelsAllow) {
    Grid g;
    g.spacing = {3, 3, 3};
    EXPECT_EQ(app::distanceStepMm(g), 1.0);
    EXPECT_EQ(app::distanceText(20.57, 1.0), "21 mm");
    EXPECT_EQ(app::distanceText(19.49, 1.0), "19 mm");
    g.spacing = {1, 1, 1};
    EXPECT_EQ(app::distanceStepMm(g), 0.5);
    EXPECT_EQ(app::distanceText(17.6, 0.5), "17.5 mm");
    EXPECT_EQ(app::distanceText(17.8, 0.5), "18.0 mm");
    g.spacing = {0.7, 0.7, 2.5};
    EXPECT_EQ(app::distanceStepMm(g), 1.0) << "the thick slices decide";
    g.spacing = {0.5, 0.5, 0.5};
    EXPECT_EQ(app::distanceStepMm(g), 0.2);
    EXPECT_EQ(app::distanceText(3.33, 0.2), "3.4 mm");
    g.spacing = {0.1, 0.1, 0.1};
    EXPECT_EQ(app::distanceStepMm(g), 0.1);
    g.spacing = {12, 12, 12};
    EXPECT_EQ(app::distanceStepMm(g), 5.0);
    EXPECT_EQ(app::distanceText(-0.2, 1.0), "0 mm") << "never -0";
    EXPECT_EQ(app::roundedDistanceMm(20.57, 1.0), 21.0);
}

TEST(ClosestApproach, ParsesOneOrTwoNames) {
    EXPECT_EQ(app::parseClosestSegments("liver"), std::vector<std::string>{"liver"});
    EXPECT_EQ(app::parseClosestSegments("kidney_right,liver+spleen"),
              (std::vector<std::string>{"kidney_right", "liver+spleen"}));
    for (const char* bad : {"", ",", "liver,", ",liver", "a,b,c", "liver,liver"})
        EXPECT_THROW(app::parseClosestSegments(bad), UsageError) << bad;
}

}  // namespace
}  // namespace clearview
