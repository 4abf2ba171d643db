// The slice views' geometry: radiological convention, patient axes whatever the volume's
// orientation, pixels and LPS points in both directions.
#include <gtest/gtest.h>

#include "app/common/Annotations.h"
#include "app/common/SlicePlane.h"

namespace clearview::app {
namespace {

Grid headGrid() {
    Grid g;
    g.dims = {512, 512, 28};
    g.spacing = {0.45, 0.45, 5};
    g.origin = {-115.5, -1.85, 696.21};
    return g;
}

TEST(SlicePlane, AxialIsRadiological) {
    const Grid g = headGrid();
    const Vec3 c = g.centerLps();
    const SlicePlane p = makeSlicePlane(SliceOrientation::Axial, c, g, 400, 400);
    // The patient's right (smaller L) on the viewer's left, anterior (smaller P) at the top.
    EXPECT_LT(p.lpsAt(10, 200).x, p.lpsAt(390, 200).x);
    EXPECT_LT(p.lpsAt(200, 10).y, p.lpsAt(200, 390).y);
    EXPECT_EQ(std::string(p.edgeLetters()[0]), "R");
    EXPECT_EQ(std::string(p.edgeLetters()[2]), "A");
    EXPECT_NEAR(p.lpsAt(0, 0).z, c.z, 1e-9) << "one axial plane through the point";
    // The whole volume's width fits.
    EXPECT_GE(p.mmPerPixel * 400, 511 * 0.45);
}

TEST(SlicePlane, CoronalAndSagittal) {
    const Grid g = headGrid();
    const Vec3 c = g.centerLps() + Vec3{3, 4, 5};
    const SlicePlane cor = makeSlicePlane(SliceOrientation::Coronal, c, g, 300, 200);
    EXPECT_GT(cor.lpsAt(150, 10).z, cor.lpsAt(150, 190).z) << "superior at the top";
    EXPECT_NEAR(cor.lpsAt(7, 9).y, c.y, 1e-9);
    const SlicePlane sag = makeSlicePlane(SliceOrientation::Sagittal, c, g, 300, 200);
    EXPECT_LT(sag.lpsAt(10, 100).y, sag.lpsAt(290, 100).y) << "anterior on the left";
    EXPECT_NEAR(sag.lpsAt(7, 9).x, c.x, 1e-9);
    EXPECT_EQ(std::string(sag.edgeLetters()[0]), "A");
}

TEST(SlicePlane, PixelsAndPointsRoundTrip) {
    const Grid g = headGrid();
    for (auto o :
         {SliceOrientation::Axial, SliceOrientation::Coronal, SliceOrientation::Sagittal}) {
        const SlicePlane p = makeSlicePlane(o, g.centerLps(), g, 320, 240);
        const Vec3 q = p.lpsAt(37.25, 101.5);
        const auto px = p.pixelOf(q);
        EXPECT_NEAR(px[0], 37.25, 1e-9);
        EXPECT_NEAR(px[1], 101.5, 1e-9);
    }
}

TEST(SlicePlane, WindowLevel) {
    EXPECT_EQ(windowed(40, 400, 40), 128);
    EXPECT_EQ(windowed(-160, 400, 40), 0);
    EXPECT_EQ(windowed(240, 400, 40), 255);
    EXPECT_EQ(windowLevelPresets()[2].level, -600);
}

TEST(Annotations, EdgeLettersFollowTheCamera) {
    Grid g;
    g.dims = {100, 100, 100};
    auto letters = [&](render::ViewDirection v) {
        render::CameraSettings c;
        c.view = v;
        const auto l = edgeLetters(render::makeCamera(c, g, 400, 300));
        return l[0] + l[1] + l[2] + l[3];
    };
    EXPECT_EQ(letters(render::ViewDirection::Anterior), "RLSI");
    EXPECT_EQ(letters(render::ViewDirection::Posterior), "LRSI");
    EXPECT_EQ(letters(render::ViewDirection::Left), "APSI");
    EXPECT_EQ(letters(render::ViewDirection::Superior), "LRAP");  // from above, the nose at the top
}

TEST(Annotations, ScaleBarIsARoundNumber) {
    EXPECT_EQ(scaleBarMm(0.3, 800), 50);  // a fifth of 240 mm
    EXPECT_EQ(scaleBarMm(1.0, 1000), 200);
    EXPECT_EQ(scaleBarMm(0.01, 500), 1);
}

}  // namespace
}  // namespace clearview::app
