// Whole-frame image tests on real data against baselines in tests/baselines/ (tolerance per
// test; on failure the candidate and a diff image go to the build's test output).
#include <gtest/gtest.h>

#include "../gl/GlTestEnvironment.h"
#include "app/common/LayerData.h"
#include "app/common/Study.h"
#include "io/VolumeReaders.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "support/ImageCompare.h"

namespace clearview {
namespace {

render::RgbaImage renderVolume(const Volume& v, const render::ViewSettings& s, int w, int h) {
    render::Renderer r;
    r.setVolume(v);
    r.setViewport(w, h);
    r.setSettings(s);
    render::OffscreenTarget target(w, h);
    r.render(target.framebuffer());
    return target.read();
}

TEST(ImageBaseline, HeadsqSkinAndBoneWithHotspot) {
    REQUIRE_SHARED_DATA();
    REQUIRE_GL();
    const Volume v = io::readVolumeFile(test::sharedData("volumes/headsq/quarter.nhdr"));
    render::ViewSettings s = render::skinBonePreset();
    s.layers[0].isoHu = 500;  // headsq holds raw scanner values, not HU
    s.layers[1].isoHu = 1150;
    s.camera.view = render::ViewDirection::Posterior;
    s.hasFocusPoint = true;
    s.focusPoint = v.grid.centerLps() + Vec3{0, 60, 0};
    s.radiusMm = 45;
    const std::string failure =
        test::matchesBaseline(renderVolume(v, s, 256, 256), "headsq-skin-bone", 3, 0.005);
    EXPECT_TRUE(failure.empty()) << failure;
}

TEST(ImageBaseline, HeadsqCurvatureDebugView) {
    REQUIRE_SHARED_DATA();
    REQUIRE_GL();
    const Volume v = io::readVolumeFile(test::sharedData("volumes/headsq/quarter.nhdr"));
    render::ViewSettings s = render::skinBonePreset();
    s.layers[0].isoHu = 500;
    s.layers[1].isoHu = 1150;
    s.debugView = render::DebugView::Curvature;
    const std::string failure =
        test::matchesBaseline(renderVolume(v, s, 200, 200), "headsq-curvature", 3, 0.005);
    EXPECT_TRUE(failure.empty()) << failure;
}

// A study rendered through the same path as the CLI and the window (segment names resolved,
// layer data provided), with the hotspot on the focus hit under pixel (hx, hy).
render::RgbaImage renderStudy(const app::Study& study, render::ViewSettings s, int w, int h, int hx,
                              int hy) {
    app::resolveSegmentLayers(s, study);
    render::Renderer r;
    r.setVolume(study.volume);
    r.setViewport(w, h);
    app::provideLayerData(r, s, study);
    r.setSettings(s);
    if (const auto hit = r.focusHitAt(hx, hy)) {
        s.hasFocusPoint = true;
        s.focusPoint = *hit;
    }
    r.setSettings(s);
    render::OffscreenTarget target(w, h);
    r.render(target.framebuffer());
    return target.read();
}

render::Layer layer(const std::string& spec, render::LayerRole role) {
    render::Layer l;
    l.role = role;
    if (spec.rfind("segment:", 0) == 0) {
        l.source = render::LayerSource::Segment;
        l.name = spec.substr(8);
        l.shader = render::SurfaceShader::Diffuse;
    } else if (spec.rfind("volume:", 0) == 0) {
        l.source = render::LayerSource::Volume;
        l.transferFunction = spec.substr(7);
    }
    return l;
}

TEST(ImageBaseline, HeadSampleSkinBonePreset) {
    REQUIRE_SHARED_DATA();
    REQUIRE_GL();
    const app::Study study = app::loadStudy(app::StudyRequest{});
    render::ViewSettings s = render::skinBonePreset();
    s.radiusMm = 0.15 * study.volume.grid.diagonalMm();
    const std::string failure = test::matchesBaseline(renderStudy(study, s, 320, 240, 160, 120),
                                                      "head-skin-bone", 3, 0.005);
    EXPECT_TRUE(failure.empty()) << failure;
}

TEST(ImageBaseline, AbdomenOrgansAsFocus) {
    REQUIRE_GL();
    const app::Study study = app::loadStudy(app::StudyRequest{"", "", "", "", "", "abdomen"});
    render::ViewSettings s = render::skinBonePreset();
    s.layers = {s.layers[0], layer("segment:liver", render::LayerRole::Focus),
                layer("segment:spleen", render::LayerRole::Focus),
                layer("segment:kidney_left+kidney_right", render::LayerRole::Focus)};
    s.radiusMm = 120;
    s.contextWeight = 0.3;
    const std::string failure =
        test::matchesBaseline(renderStudy(study, s, 320, 240, 110, 50), "abdomen-organs", 3, 0.005);
    EXPECT_TRUE(failure.empty()) << failure;
}

TEST(ImageBaseline, AbdomenSoftTissueVolumeOverBone) {
    REQUIRE_GL();
    const app::Study study = app::loadStudy(app::StudyRequest{"", "", "", "", "", "abdomen"});
    render::ViewSettings s = render::skinBonePreset();
    s.layers = {layer("volume:ct-soft-tissue", render::LayerRole::Context), s.layers[1]};
    s.layers[1].isoHu = 200;
    s.radiusMm = 150;
    s.contextWeight = 0.5;
    const std::string failure = test::matchesBaseline(renderStudy(study, s, 320, 240, 160, 140),
                                                      "abdomen-volume-bone", 3, 0.005);
    EXPECT_TRUE(failure.empty()) << failure;
}

}  // namespace
}  // namespace clearview
