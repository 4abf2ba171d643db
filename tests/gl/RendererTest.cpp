// The whole pipeline on an analytic phantom: hits on the true spheres in LPS, normals, proximity
// distances, which passes run after which change, and the hotspot's effect on the image.
#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include <array>
#include <optional>
#include <tuple>
#include <vector>

#include "GlTestEnvironment.h"
#include "Phantom.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "render/ScreenScale.h"
#include "render/Stages.h"
#include "support/Fixtures.h"

namespace clearview::test {
namespace {

constexpr int kW = 160, kH = 120;

render::ViewSettings phantomSettings() {
    render::ViewSettings s = test::skinAndBone();
    s.layers[1].isoHu = 350;  // the inner sphere of the phantom
    s.radiusMm = 10;
    return s;
}

class RendererTest : public ::testing::Test {
  protected:
    void SetUp() override {
        REQUIRE_GL();
        phantom = makeBallPhantom();
        renderer = std::make_unique<render::Renderer>();
        renderer->setVolume(phantom.volume);
        renderer->setViewport(kW, kH);
        renderer->setSettings(phantomSettings());
        target = std::make_unique<render::OffscreenTarget>(kW, kH);
    }
    render::RgbaImage draw(const render::ViewSettings& s) {
        renderer->setSettings(s);
        renderer->render(target->framebuffer());
        return target->read();
    }

    BallPhantom phantom;
    std::unique_ptr<render::Renderer> renderer;
    std::unique_ptr<render::OffscreenTarget> target;
};

TEST_F(RendererTest, AnteriorViewSeesAnteriorPole) {
    // The image centre looks along +y (posterior) through the centre of the volume.
    const render::PixelProbe p = renderer->probe(kW / 2, kH / 2);
    ASSERT_TRUE(p.layers[0].hit && p.layers[1].hit);
    const double voxel = 1.2;
    const Vec3 anteriorPole = phantom.centre - Vec3{0, phantom.outerRadius, 0};
    EXPECT_LT(length(p.layers[0].lps - anteriorPole), 0.5 * voxel);
    EXPECT_LT(length(p.layers[1].lps - (phantom.centre - Vec3{0, phantom.innerRadius, 0})),
              0.5 * voxel);
    EXPECT_GT(dot(p.layers[0].normal, Vec3{0, -1, 0}), 0.99) << "outward normal faces anterior";
}

TEST_F(RendererTest, HitsLieOnTheTrueSpheres) {
    int checked = 0;
    for (int y = 10; y < kH; y += 9)
        for (int x = 10; x < kW; x += 11) {
            const render::PixelProbe p = renderer->probe(x, y);
            if (p.layers[0].hit) {
                EXPECT_NEAR(length(p.layers[0].lps - phantom.centre), phantom.outerRadius, 0.5)
                    << x << "," << y;
                // The outward normal of a sphere is radial.
                EXPECT_GT(dot(p.layers[0].normal, normalize(p.layers[0].lps - phantom.centre)),
                          0.97);
                ++checked;
            }
            if (p.layers[1].hit) {
                EXPECT_NEAR(length(p.layers[1].lps - phantom.centre), phantom.innerRadius, 0.5)
                    << x << "," << y;
            }
        }
    EXPECT_GT(checked, 20);
}

TEST_F(RendererTest, ProximityEqualsTheGapBetweenSpheres) {
    render::ViewSettings s = phantomSettings();
    s.importance = render::ImportanceMode::Distance;
    renderer->setSettings(s);
    const double gap = phantom.outerRadius - phantom.innerRadius;
    const render::PixelProbe centre = renderer->probe(kW / 2, kH / 2);
    ASSERT_TRUE(centre.normalDistanceMm && centre.viewDistanceMm);
    EXPECT_NEAR(*centre.normalDistanceMm, gap, 0.6);
    EXPECT_NEAR(*centre.viewDistanceMm, gap, 0.6);
    // Off-centre the view ray runs obliquely, the normal radially: the normal distance stays the
    // gap.
    const render::PixelProbe off = renderer->probe(kW / 2 + 18, kH / 2 - 6);
    ASSERT_TRUE(off.normalDistanceMm.has_value());
    EXPECT_NEAR(*off.normalDistanceMm, gap, 0.6);
}

TEST_F(RendererTest, AProbeMarchesItsOwnPixelNotTheWholeView) {
    draw(phantomSettings());  // curvature importance: the frame needs no proximity
    const render::PassCounts before = renderer->passCounts();
    const std::array<std::array<int, 2>, 4> pixels{
        {{kW / 2, kH / 2}, {kW / 2 + 18, kH / 2 - 6}, {kW / 2 - 25, kH / 2 + 9}, {3, 4}}};
    std::vector<std::optional<double>> one;
    one.reserve(pixels.size());
    for (const auto& [x, y] : pixels)
        one.push_back(renderer->probe(x, y).normalDistanceMm);
    const render::PassCounts after = renderer->passCounts();
    EXPECT_EQ(after.proximity, before.proximity) << "no pass over the whole view";
    EXPECT_EQ(after.proximityPixels, before.proximityPixels + 3) << "the three on the body";
    ASSERT_TRUE(one[0] && one[1] && one[2]);
    EXPECT_FALSE(one[3]) << "a corner pixel meets nothing";
    // The whole view's pass gives each pixel the same march, bit for bit.
    renderer->prepareProbes();
    EXPECT_EQ(renderer->passCounts().proximity, before.proximity + 1);
    for (std::size_t i = 0; i < pixels.size(); ++i)
        EXPECT_EQ(renderer->probe(pixels[i][0], pixels[i][1]).normalDistanceMm, one[i]) << i;
    EXPECT_EQ(renderer->passCounts().proximityPixels, after.proximityPixels);
}

TEST_F(RendererTest, MissesOutsideTheVolume) {
    const render::PixelProbe corner = renderer->probe(0, 0);
    EXPECT_FALSE(corner.layers[0].hit);
    EXPECT_FALSE(renderer->focusHitAt(0, 0).has_value());
    EXPECT_TRUE(renderer->focusHitAt(kW / 2, kH / 2).has_value());
}

TEST_F(RendererTest, HotspotMovesCompositeOnly) {
    draw(phantomSettings());
    const render::PassCounts before = renderer->passCounts();
    render::ViewSettings s = phantomSettings();
    s.hasFocusPoint = true;
    s.focusPoint = phantom.centre;
    draw(s);
    s.radiusMm = 12;
    s.contextWeight = 0.3;
    s.border = 0.9;
    draw(s);
    EXPECT_EQ(renderer->passCounts().shading, before.shading) << "the hotspot alone only blends";
    s.layers[0].shader = render::SurfaceShader::Gooch;
    draw(s);
    s.importance = render::ImportanceMode::ViewDistance;
    draw(s);
    const render::PassCounts after = renderer->passCounts();
    EXPECT_EQ(after.extraction, before.extraction);
    EXPECT_EQ(after.curvature, before.curvature);
    EXPECT_EQ(after.shading, before.shading + 2) << "a shader or importance change re-shades";
    EXPECT_EQ(after.composite, before.composite + 4);
}

TEST_F(RendererTest, HotspotMovesRecompositeTheirFootprintAndMatchAWholeFrame) {
    // The renderer keeps its frame and re-composites only where the hotspot's sphere was and is;
    // the result must be the frame a fresh renderer composites whole.
    render::ViewSettings s = phantomSettings();
    s.hasFocusPoint = true;
    s.focusPoint = *renderer->focusHitAt(kW / 2, kH / 2);
    const render::RgbaImage first = draw(s);
    for (const auto& [x, y, radius] : {std::tuple{kW / 2 + 12, kH / 2, 10.0},
                                       {kW / 2 - 10, kH / 2 + 8, 14.0},
                                       {kW / 2 - 6, kH / 2 - 9, 8.0}}) {
        const auto hit = renderer->focusHitAt(x, y);
        ASSERT_TRUE(hit.has_value());
        s.focusPoint = *hit;
        s.radiusMm = radius;
        draw(s);
    }
    const render::RgbaImage kept = target->read();
    EXPECT_NE(kept.pixels, first.pixels) << "the hotspot moved";

    render::Renderer fresh;
    fresh.setVolume(phantom.volume);
    fresh.setViewport(kW, kH);
    fresh.setSettings(s);
    render::OffscreenTarget whole(kW, kH);
    fresh.render(whole.framebuffer());
    const render::RgbaImage expected = whole.read();
    int differing = 0;
    for (std::size_t i = 0; i < expected.pixels.size(); ++i)
        differing += expected.pixels[i] != kept.pixels[i];
    EXPECT_EQ(differing, 0) << "bytes that differ from a whole composite";
}

TEST_F(RendererTest, CameraAndIsoChangesReextract) {
    draw(phantomSettings());
    const render::PassCounts before = renderer->passCounts();
    render::ViewSettings s = phantomSettings();
    s.camera.azimuthDeg = 30;
    draw(s);
    s.layers[0].isoHu = -400;
    draw(s);
    renderer->setViewport(kW, kH + 2);
    draw(s);
    const render::PassCounts after = renderer->passCounts();
    EXPECT_EQ(after.extraction, before.extraction + 3);
    EXPECT_EQ(after.curvature, before.curvature + 3);
    renderer->setViewport(kW, kH);
}

TEST_F(RendererTest, DistanceImportanceRunsProximityOnce) {
    render::ViewSettings s = phantomSettings();
    s.hasFocusPoint = true;
    s.focusPoint = phantom.centre;
    draw(s);
    const int before = renderer->passCounts().proximity;
    s.importance = render::ImportanceMode::Distance;
    draw(s);
    s.focusPoint = s.focusPoint + Vec3{2, 0, 0};
    draw(s);
    EXPECT_EQ(renderer->passCounts().proximity, before + 1);
}

TEST_F(RendererTest, FarPixelsIgnoreTheHotspot) {
    render::ViewSettings far = phantomSettings();
    far.hasFocusPoint = true;
    far.focusPoint = phantom.centre + Vec3{1000, 0, 0};
    const render::RgbaImage farImage = draw(far);
    render::ViewSettings near = far;
    near.focusPoint = phantom.centre - Vec3{0, phantom.outerRadius, 0};
    const render::RgbaImage nearImage = draw(near);
    int identical = 0, changedInside = 0;
    for (int y = 0; y < kH; y += 2)
        for (int x = 0; x < kW; x += 2) {
            const render::PixelProbe p = renderer->probe(x, y);
            const bool same =
                std::equal(farImage.at(x, y), farImage.at(x, y) + 4, nearImage.at(x, y));
            // The border ring straddles the sphere: at most half its width (plus a pixel of
            // antialiasing) beyond, on a slope of at most four times a pixel's footprint.
            const double ringMm = p.layers[0].hit
                                      ? (0.5 * render::borderWidthPx(kH) + 0.5) * 4 *
                                            renderer->camera().mmPerPixelAt(p.layers[0].lps, kH)
                                      : 0;
            if (!p.layers[0].hit ||
                length(p.layers[0].lps - near.focusPoint) > near.radiusMm + ringMm) {
                ASSERT_TRUE(same) << "pixel " << x << "," << y
                                  << " lies outside the sphere and its ring";
                ++identical;
            } else if (length(p.layers[0].lps - near.focusPoint) < 0.5 * near.radiusMm && !same) {
                ++changedInside;
            }
        }
    EXPECT_GT(identical, kW * kH / 8);
    EXPECT_GT(changedInside, 20) << "inside the sphere the context clears";
}

TEST_F(RendererTest, ClearedContextShowsTheFocus) {
    render::ViewSettings s = phantomSettings();
    s.hasFocusPoint = true;
    s.focusPoint = phantom.centre - Vec3{0, phantom.outerRadius, 0};
    s.contextWeight = 0;  // only the distance to the focus point counts
    const render::RgbaImage cleared = draw(s);
    render::ViewSettings focusOnly = s;
    focusOnly.layers.erase(focusOnly.layers.begin());
    const render::RgbaImage bone = draw(focusOnly);
    // At the focus point alpha = 0: the pixel is exactly the focus layer's colour.
    const uint8_t* a = cleared.at(kW / 2, kH / 2);
    const uint8_t* b = bone.at(kW / 2, kH / 2);
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(a[c], b[c], 1);
}

TEST_F(RendererTest, EmptySpaceSkippingFindsTheSameSurfaces) {
    render::ViewSettings s = phantomSettings();
    s.camera.azimuthDeg = 20;
    s.camera.elevationDeg = 15;
    s.camera.zoom = 1.6;
    const render::RgbaImage skipped = draw(s);
    s.emptySpaceSkipping = false;
    const render::RgbaImage marched = draw(s);
    int differing = 0;
    for (std::size_t i = 0; i < skipped.pixels.size(); ++i)
        differing += std::abs(int(skipped.pixels[i]) - int(marched.pixels[i])) > 2 ? 1 : 0;
    EXPECT_LE(differing, 3) << "skipping may only change where a sample lands, not what is hit";
    // And the hits themselves agree to a small fraction of a voxel.
    const render::PixelProbe a = renderer->probe(kW / 2 + 7, kH / 2 + 5);
    s.emptySpaceSkipping = true;
    renderer->setSettings(s);
    const render::PixelProbe b = renderer->probe(kW / 2 + 7, kH / 2 + 5);
    ASSERT_TRUE(a.layers[0].hit && b.layers[0].hit);
    EXPECT_LT(length(a.layers[0].lps - b.layers[0].lps), 0.05);
}

// A body in air large enough for many coarse cells: a soft-tissue ellipsoid off the grid's centre
// with two bone balls in it, on an anisotropic grid, and a stretch of slices without data.
Volume proxyPhantom(bool withGap) {
    Volume v;
    Grid& g = v.grid;
    g.dims = {150, 130, 120};
    g.spacing = {0.8, 0.9, 1.1};
    g.origin = {-40.0, 20.0, 300.0};
    v.voxels.resize(g.voxelCount());
    const Vec3 body = g.indexToLps({70, 60, 62}), boneA = g.indexToLps({55, 52, 50}),
               boneB = g.indexToLps({95, 70, 75});
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const Vec3 p = g.indexToLps({double(i), double(j), double(k)});
                const Vec3 q = p - body;
                const double r = std::sqrt(q.x * q.x / 2500 + q.y * q.y / 1600 + q.z * q.z / 2000);
                double hu = r < 1 ? 40 + 30 * std::sin(0.3 * p.x) * std::cos(0.2 * p.z) : -1000;
                if (length(p - boneA) < 12 || length(p - boneB) < 8)
                    hu = 900;
                v.voxels[g.linearIndex(i, j, k)] = int16_t(std::lround(hu));
            }
    if (withGap)
        v.gaps.push_back({0, 0, false, 60, 63});  // planes 60..63 hold no data, not filled
    v.study.modality = "CT";
    return v;
}

TEST_F(RendererTest, OccupancyProxiesLeaveEveryHitTheSameBits) {
    // The march started and ended by the occupancy proxies takes the same samples from the first
    // one that can meet a surface: every layer's hit is the same float, every pixel the same.
    constexpr int kProxyW = 96, kProxyH = 72;
    for (bool gap : {false, true}) {
        render::Renderer r;
        r.setVolume(proxyPhantom(gap));
        r.setViewport(kProxyW, kProxyH);
        render::OffscreenTarget out(kProxyW, kProxyH);
        render::ViewSettings s = test::skinAndBone();
        s.layers[1].isoHu = 500;
        struct View {
            double azimuth, elevation, zoom;
            bool crop;
        };
        for (const View& view : {View{0, 0, 1, false}, View{37, 21, 1.7, false},
                                 View{-120, -35, 2.5, false}, View{200, 60, 0.6, true}}) {
            s.camera.azimuthDeg = view.azimuth;
            s.camera.elevationDeg = view.elevation;
            s.camera.zoom = view.zoom;
            s.cropLps.reset();
            if (view.crop) {
                const Grid& g = r.grid();
                s.cropLps =
                    render::CropBox{g.indexToLps({20, 10, 10}), g.indexToLps({120, 110, 90})};
            }
            std::vector<render::PixelProbe> probes[2];
            render::RgbaImage images[2];
            for (int on : {0, 1}) {
                r.setProxiesEnabled(on == 1);
                r.setSettings(s);
                const int proxyRuns = r.passCounts().proxy;
                r.render(out.framebuffer());
                EXPECT_EQ(r.passCounts().proxy, proxyRuns + on) << "the eye lies outside the CT";
                images[on] = out.read();
                for (int y = 0; y < kProxyH; ++y)
                    for (int x = 0; x < kProxyW; ++x)
                        probes[on].push_back(r.probe(x, y));
            }
            int hits = 0, differing = 0;
            for (std::size_t n = 0; n < probes[0].size(); ++n)
                for (std::size_t l = 0; l < s.layers.size(); ++l) {
                    const auto &a = probes[0][n].layers[l], &b = probes[1][n].layers[l];
                    hits += a.hit ? 1 : 0;
                    differing += (a.hit != b.hit || a.t != b.t || !(a.lps == b.lps)) ? 1 : 0;
                }
            EXPECT_GT(hits, 300) << "the view must see the body";
            EXPECT_EQ(differing, 0) << "azimuth " << view.azimuth << (gap ? ", with a gap" : "");
            EXPECT_EQ(images[0].pixels, images[1].pixels) << "azimuth " << view.azimuth;
        }
    }
}

TEST_F(RendererTest, TinyFieldsUploadWithTheirSkippingLevels) {
    // A segment of a few voxels has a cropped indicator smaller than one coarse cell: its brick
    // grid must still carry every skipping level (GL refuses more mip levels than a size has).
    for (const std::array<int, 3>& dims : {std::array<int, 3>{1, 1, 1}, std::array<int, 3>{5, 3, 2},
                                           std::array<int, 3>{12, 12, 12}}) {
        Volume tiny;
        tiny.grid.dims = dims;
        tiny.grid.origin = phantom.centre;
        tiny.voxels.assign(tiny.grid.voxelCount(), 32767);
        EXPECT_NO_THROW(renderer->setField(render::DataKey::segment({9}), tiny))
            << dims[0] << "x" << dims[1] << "x" << dims[2];
    }
}

TEST_F(RendererTest, ReservedVolumeStorageDrawsTheSamePixels) {
    // The storage allocated in advance (while the volume is read) is filled by setVolume: the same
    // pixels as a texture made there. A reservation of other dims, or beyond the GPU's limits, is
    // discarded and changes nothing.
    const render::RgbaImage plain = draw(phantomSettings());
    const std::array<int, 3> dims = phantom.volume.grid.dims;
    Volume air = phantom.volume;
    std::fill(air.voxels.begin(), air.voxels.end(), int16_t(-1000));
    for (const std::array<int, 3>& reserved :
         {dims, std::array<int, 3>{dims[0], dims[1], dims[2] + 1},
          std::array<int, 3>{render::Renderer::maxVolumeTextureSize() + 1, 4, 4}}) {
        renderer->setVolume(air);  // another volume in between
        renderer->reserveVolume(reserved);
        renderer->setVolume(phantom.volume);
        const render::RgbaImage again = draw(phantomSettings());
        EXPECT_EQ(again.pixels, plain.pixels)
            << "reserved " << reserved[0] << "x" << reserved[1] << "x" << reserved[2];
    }
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

TEST_F(RendererTest, TransparentBackgroundHasZeroAlpha) {
    render::ViewSettings s = phantomSettings();
    s.transparentBackground = true;
    const render::RgbaImage img = draw(s);
    EXPECT_EQ(img.at(0, 0)[3], 0);
    EXPECT_EQ(img.at(kW / 2, kH / 2)[3], 255);
}

TEST_F(RendererTest, DebugViewShowsNormals) {
    render::ViewSettings s = phantomSettings();
    s.debugView = render::DebugView::Normals;
    const render::RgbaImage img = draw(s);
    // The anterior pole's normal (0,-1,0) shows as (0.5, 0, 0.5).
    const uint8_t* c = img.at(kW / 2, kH / 2);
    EXPECT_NEAR(c[0], 128, 6);
    EXPECT_NEAR(c[1], 0, 6);
    EXPECT_NEAR(c[2], 128, 6);
}

}  // namespace
}  // namespace clearview::test
