// Exports made tile by tile (app/common/Export.h renderTiled, Renderer::renderRegion) against the
// same image rendered whole: every pixel equal, seams included, where the screen-space passes
// (curvature neighbours, the border ring's slope) reach across tiles; and a cancelled export.
#include <gtest/gtest.h>

#include <cstdlib>
#include <tuple>

#include "../gl/GlTestEnvironment.h"
#include "app/common/Export.h"
#include "app/common/LayerData.h"
#include "app/common/PngFile.h"
#include "app/common/Study.h"
#include "core/Error.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "render/ScreenScale.h"
#include "support/ImageCompare.h"

namespace clearview {
namespace {

struct Scene {
    app::Study study;
    render::ViewSettings view;
};

// The abdomen sample with skin and bone, the hotspot on the bone under pixel (hx, hy) of a
// w x h image, as the CLI places it.
void prepare(render::Renderer& r, const Scene& scene, render::ViewSettings& s, int w, int h, int hx,
             int hy) {
    r.setVolume(scene.study.volume);
    r.setViewport(w, h);
    app::provideLayerData(r, s, scene.study);
    r.setSettings(s);
    const auto hit = r.focusHitAt(hx, hy);
    ASSERT_TRUE(hit.has_value());
    s.hasFocusPoint = true;
    s.focusPoint = *hit;
    r.setSettings(s);
}

render::RgbaImage whole(render::Renderer& r, int w, int h) {
    r.setViewport(w, h);
    render::OffscreenTarget target(w, h);
    r.render(target.framebuffer());
    return target.read();
}

// Pixels that differ in any channel, and the largest difference.
std::pair<long, int> difference(const render::RgbaImage& a, const render::RgbaImage& b) {
    long n = 0;
    int most = 0;
    for (std::size_t i = 0; i < a.pixels.size(); i += 4) {
        int d = 0;
        for (std::size_t c = 0; c < 4; ++c)
            d = std::max(d, std::abs(int(a.pixels[i + c]) - int(b.pixels[i + c])));
        n += d > 0;
        most = std::max(most, d);
    }
    return {n, most};
}

Scene abdomen() {
    Scene scene{app::loadStudy(app::StudyRequest{"", "", "", "", "", "abdomen"}),
                render::skinBonePreset()};
    scene.view.radiusMm = 60;
    scene.view.border = 1;  // a strong ring: its slope comes from 2x2 quads across tile seams
    return scene;
}

TEST(TiledExport, TilesCoverTheImageOnceWithEvenRegionStarts) {
    // Both 256-pixel tiles and the default (about four tiles across, at least 512 pixels).
    EXPECT_EQ(app::exportTiles(2000, 1500).size(), 12u);
    EXPECT_EQ(app::exportTiles(4000, 3000).size(), 12u);
    for (const auto& [w, h, tile] : {std::tuple{1201, 901, 256},
                                     {4000, 3000, 256},
                                     {7, 5, 256},
                                     {512, 512, 256},
                                     {4000, 3000, 0},
                                     {2001, 1501, 0}}) {
        std::vector<int> covered(std::size_t(w) * h, 0);
        const std::vector<app::ExportTile> tiles = app::exportTiles(w, h, tile);
        for (const app::ExportTile& t : tiles) {
            const auto [rx, ry, rw, rh] = t.rendered;
            // One size for all: the layer images are made once.
            EXPECT_EQ(rw, tiles.front().rendered[2]);
            EXPECT_EQ(rh, tiles.front().rendered[3]);
            const auto [kx, ky, kw, kh] = t.kept;
            EXPECT_EQ(rx % 2, 0);
            EXPECT_EQ((h - ry - rh) % 2, 0) << "GL row of the region's bottom edge";
            EXPECT_LE(rx, kx);
            EXPECT_LE(ry, ky);
            EXPECT_GE(rx + rw, kx + kw);
            EXPECT_GE(ry + rh, ky + kh);
            EXPECT_LE(rx + rw, w);
            EXPECT_LE(ry + rh, h);
            // The margin: at least the screen reach inside the region, except at the image's edge.
            const int reach = render::screenReachPx(h);
            EXPECT_TRUE(kx == 0 || kx - rx >= reach);
            EXPECT_TRUE(ky == 0 || ky - ry >= reach);
            EXPECT_TRUE(kx + kw == w || rx + rw - kx - kw >= reach);
            EXPECT_TRUE(ky + kh == h || ry + rh - ky - kh >= reach);
            for (int y = ky; y < ky + kh; ++y)
                for (int x = kx; x < kx + kw; ++x)
                    ++covered[std::size_t(y) * w + x];
        }
        EXPECT_EQ(std::count(covered.begin(), covered.end(), 1), long(covered.size()))
            << w << "x" << h;
    }
}

// Odd sizes (the GL rows of the tiles shift by one) and 901 rows: curvature neighbours 2 pixels
// apart, the ring 3 pixels wide. The shaded view, and the curvature itself (the debug view).
class TiledExportEquals : public testing::TestWithParam<render::DebugView> {};

TEST_P(TiledExportEquals, TheImageRenderedWhole) {
    REQUIRE_GL();
    const Scene scene = abdomen();
    const int w = 1201, h = 901;
    render::ViewSettings s = scene.view;
    s.debugView = GetParam();
    render::Renderer r;
    prepare(r, scene, s, w, h, 600, 420);
    const render::RgbaImage reference = whole(r, w, h);
    int calls = 0;
    const render::RgbaImage tiled = app::renderTiled(
        r, w, h,
        [&](double) {
            ++calls;
            return true;
        },
        256);
    EXPECT_EQ(calls, 5 * 4 + 1);
    ASSERT_EQ(tiled.width, w);
    ASSERT_EQ(tiled.height, h);
    const auto [pixels, most] = difference(reference, tiled);
    if (pixels > 0) {
        const std::string name = "/tiled-export-" + std::to_string(int(GetParam()));
        app::writePng(test::outputDir() + name + ".png", tiled);
        app::writePng(test::outputDir() + name + "-whole.png", reference);
    }
    EXPECT_EQ(pixels, 0) << "largest difference " << most;
    // And the renderer draws the whole view again afterwards.
    const auto [after, afterMost] = difference(reference, whole(r, w, h));
    EXPECT_EQ(after, 0) << afterMost;
}

INSTANTIATE_TEST_SUITE_P(Views, TiledExportEquals,
                         testing::Values(render::DebugView::Off, render::DebugView::Curvature));

TEST(TiledExport, WithoutTheMarginTheSeamsShow) {
    // The test can fail: regions rendered edge to edge, without the margin, differ along seams.
    REQUIRE_GL();
    const Scene scene = abdomen();
    const int w = 640, h = 480;
    render::ViewSettings s = scene.view;
    s.debugView = render::DebugView::Curvature;
    render::Renderer r;
    prepare(r, scene, s, w, h, 320, 220);
    const render::RgbaImage reference = whole(r, w, h);
    render::RgbaImage seamed = reference;
    for (int y = 0; y < h; y += 160)
        for (int x = 0; x < w; x += 160) {
            const render::RgbaImage part = r.renderRegion(x, y, 160, 160);
            for (int j = 0; j < 160; ++j)
                std::copy_n(part.at(0, j), 160 * 4, seamed.at(x, y + j));
        }
    EXPECT_GT(difference(reference, seamed).first, 100);
}

TEST(TiledExport, RegionsStartOnEvenQuads) {
    REQUIRE_GL();
    const Scene scene = abdomen();
    render::ViewSettings s = scene.view;
    render::Renderer r;
    prepare(r, scene, s, 200, 150, 100, 75);
    EXPECT_THROW(r.renderRegion(1, 0, 10, 10), UsageError);
    EXPECT_THROW(r.renderRegion(0, 0, 10, 11), UsageError);  // GL row 150 - 11 = 139
    EXPECT_THROW(r.renderRegion(0, 0, 202, 10), UsageError);
    EXPECT_NO_THROW(r.renderRegion(0, 0, 10, 10));
}

TEST(TiledExport, CancelStopsBetweenTiles) {
    REQUIRE_GL();
    const Scene scene = abdomen();
    render::ViewSettings s = scene.view;
    render::Renderer r;
    prepare(r, scene, s, 800, 600, 400, 300);
    int calls = 0;
    EXPECT_THROW(app::renderTiled(
                     r, 800, 600, [&](double) { return ++calls < 3; }, 256),
                 Cancelled);
    EXPECT_EQ(calls, 3);
}

}  // namespace
}  // namespace clearview
