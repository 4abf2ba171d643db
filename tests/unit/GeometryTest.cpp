// Grid, sampling and camera geometry against values worked out by hand.
#include <gtest/gtest.h>

#include "core/Volume.h"
#include "render/Camera.h"

namespace clearview {
namespace {

Grid obliqueGrid() {
    Grid g;
    g.dims = {10, 12, 7};
    g.spacing = {0.5, 0.75, 2.0};
    g.origin = {-10, 20, 300};
    const double c = std::cos(0.3), s = std::sin(0.3);
    g.direction = Mat3::fromColumns({c, s, 0}, {-s, c, 0}, {0, 0, 1});
    return g;
}

TEST(Grid, IndexToLpsFollowsItkConvention) {
    const Grid g = obliqueGrid();
    // LPS = origin + D diag(spacing) index
    const Vec3 p = g.indexToLps({2, 3, 4});
    const double c = std::cos(0.3), s = std::sin(0.3);
    EXPECT_NEAR(p.x, -10 + c * 1.0 - s * 2.25, 1e-12);
    EXPECT_NEAR(p.y, 20 + s * 1.0 + c * 2.25, 1e-12);
    EXPECT_NEAR(p.z, 300 + 8.0, 1e-12);
}

TEST(Grid, LpsToIndexInvertsIndexToLps) {
    const Grid g = obliqueGrid();
    const Vec3 idx{3.25, 7.5, 1.75};
    const Vec3 back = g.lpsToIndex(g.indexToLps(idx));
    EXPECT_NEAR(length(back - idx), 0, 1e-9);
}

TEST(Grid, SameAsComparesPhysicalPlacement) {
    Grid a = obliqueGrid(), b = obliqueGrid();
    EXPECT_TRUE(a.sameAs(b));
    b.origin.x += 0.01;
    EXPECT_FALSE(a.sameAs(b));
    b = a;
    b.dims[2] = 8;
    EXPECT_FALSE(a.sameAs(b));
}

TEST(Sampling, TrilinearIsExactForLinearFunctions) {
    Grid g;
    g.dims = {4, 5, 6};
    std::vector<int16_t> v(g.voxelCount());
    for (int k = 0; k < 6; ++k)
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 4; ++i)
                v[g.linearIndex(i, j, k)] = int16_t(10 * i - 20 * j + 30 * k);
    double out = 0;
    ASSERT_TRUE(sampleTrilinear(g, v, {1.5, 2.25, 3.75}, out));
    EXPECT_NEAR(out, 15 - 45 + 112.5, 1e-9);
    EXPECT_FALSE(sampleTrilinear(g, v, {-0.1, 0, 0}, out));
    EXPECT_FALSE(sampleTrilinear(g, v, {0, 0, 5.01}, out));
    ASSERT_TRUE(sampleTrilinear(g, v, {3, 4, 5}, out));
    EXPECT_EQ(out, 30 - 80 + 150);
}

TEST(Camera, AnteriorViewPutsPatientLeftOnScreenRight) {
    Grid g;
    g.dims = {100, 100, 50};
    const render::CameraFrame c = render::makeCamera({}, g, 800, 600);
    EXPECT_NEAR(length(c.forward - Vec3{0, 1, 0}), 0, 1e-12);  // looking posterior
    EXPECT_NEAR(length(c.up - Vec3{0, 0, 1}), 0, 1e-12);       // superior up
    EXPECT_NEAR(length(c.right - Vec3{1, 0, 0}), 0, 1e-12);    // patient's left on the right
    const auto centre = c.project(c.target, 800, 600);
    ASSERT_TRUE(centre.has_value());
    EXPECT_NEAR((*centre)[0], 400, 1e-9);
    EXPECT_NEAR((*centre)[1], 300, 1e-9);
    const auto left = c.project(c.target + Vec3{10, 0, 0}, 800, 600);
    EXPECT_GT((*left)[0], 400);
    const auto superior = c.project(c.target + Vec3{0, 0, 10}, 800, 600);
    EXPECT_LT((*superior)[1], 300) << "superior is up on screen (smaller y)";
}

TEST(Camera, StandardViewsLookFromTheirSide) {
    Grid g;
    g.dims = {64, 64, 64};
    const std::pair<render::ViewDirection, Vec3> views[] = {
        {render::ViewDirection::Anterior, {0, 1, 0}},
        {render::ViewDirection::Posterior, {0, -1, 0}},
        {render::ViewDirection::Left, {-1, 0, 0}},
        {render::ViewDirection::Right, {1, 0, 0}},
        {render::ViewDirection::Superior, {0, 0, -1}},
        {render::ViewDirection::Inferior, {0, 0, 1}}};
    for (const auto& [view, forward] : views) {
        render::CameraSettings s;
        s.view = view;
        const render::CameraFrame c = render::makeCamera(s, g, 400, 400);
        EXPECT_NEAR(length(c.forward - forward), 0, 1e-12) << render::toString(view);
        EXPECT_NEAR(dot(c.right, c.up), 0, 1e-12);
    }
}

TEST(Camera, AzimuthTurnsAboutTheLongAxis) {
    Grid g;
    g.dims = {64, 64, 64};
    render::CameraSettings s;
    s.azimuthDeg = 90;
    const render::CameraFrame c = render::makeCamera(s, g, 400, 300);
    EXPECT_NEAR(c.forward.z, 0, 1e-12);
    EXPECT_NEAR(std::abs(c.forward.x), 1, 1e-12);
    EXPECT_NEAR(length(c.up - Vec3{0, 0, 1}), 0, 1e-12);
}

TEST(Camera, APositiveElevationLooksDownOnThePatient) {
    // --rotate 0,30 from the front: the camera rises 30 degrees above the patient's front and
    // looks down, its up still towards the head.
    Grid g;
    g.dims = {80, 60, 40};
    g.spacing = {1, 1, 1};
    render::CameraSettings s;
    s.elevationDeg = 30;
    const render::CameraFrame c = render::makeCamera(s, g, 400, 300);
    EXPECT_NEAR(c.forward.z, -0.5, 1e-12) << "sin 30: downwards";
    EXPECT_NEAR(c.forward.y, std::cos(30 * 3.14159265358979 / 180), 1e-12) << "still looks back";
    EXPECT_GT(c.eye.z, g.centerLps().z) << "the eye above the centre";
    EXPECT_GT(c.up.z, 0.8);
}

TEST(Camera, RayThroughProjectedPointHitsIt) {
    Grid g;
    g.dims = {80, 60, 40};
    g.spacing = {0.8, 0.8, 2.5};
    render::CameraSettings s;
    s.azimuthDeg = 25;
    s.elevationDeg = -15;
    s.zoom = 1.7;
    const render::CameraFrame c = render::makeCamera(s, g, 640, 480);
    const Vec3 p = g.centerLps() + Vec3{12, -7, 20};
    const auto px = c.project(p, 640, 480);
    ASSERT_TRUE(px.has_value());
    const Vec3 dir = c.rayDirection((*px)[0], (*px)[1], 640, 480);
    EXPECT_GT(dot(dir, normalize(p - c.eye)), 1 - 1e-12);
}

TEST(Camera, WholeVolumeFitsAtZoomOne) {
    Grid g;
    g.dims = {512, 512, 28};
    g.spacing = {0.45, 0.45, 5};
    for (int az = 0; az < 360; az += 90) {
        render::CameraSettings s;
        s.azimuthDeg = az;
        const render::CameraFrame c = render::makeCamera(s, g, 800, 600);
        for (const Vec3& corner : g.cornersLps()) {
            const auto px = c.project(corner, 800, 600);
            ASSERT_TRUE(px.has_value());
            EXPECT_GE((*px)[0], 0);
            EXPECT_LE((*px)[0], 800);
            EXPECT_GE((*px)[1], 0);
            EXPECT_LE((*px)[1], 600);
        }
    }
}

}  // namespace
}  // namespace clearview
