// Whole-frame image tests on real data against baselines in tests/baselines/ (tolerance per
// test; on failure the candidate and a diff image go to the build's test output).
#include <gtest/gtest.h>

#include "../gl/GlTestEnvironment.h"
#include "io/VolumeReaders.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "support/ImageCompare.h"

namespace cv {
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
    REQUIRE_GL();
    const Volume v = io::readVolumeFile(test::sharedData("volumes/headsq/quarter.nhdr"));
    render::ViewSettings s = render::skinBonePreset();
    s.layers[0].isoHu = 500;   // headsq holds raw scanner values, not HU
    s.layers[1].isoHu = 1150;
    s.camera.view = render::ViewDirection::Posterior;
    s.hasFocusPoint = true;
    s.focusPoint = v.grid.centerLps() + Vec3{0, 60, 0};
    s.radiusMm = 45;
    const std::string failure = test::matchesBaseline(renderVolume(v, s, 256, 256), "headsq-skin-bone", 3, 0.005);
    EXPECT_TRUE(failure.empty()) << failure;
}

TEST(ImageBaseline, HeadsqCurvatureDebugView) {
    REQUIRE_GL();
    const Volume v = io::readVolumeFile(test::sharedData("volumes/headsq/quarter.nhdr"));
    render::ViewSettings s = render::skinBonePreset();
    s.layers[0].isoHu = 500;
    s.layers[1].isoHu = 1150;
    s.debugView = render::DebugView::Curvature;
    const std::string failure = test::matchesBaseline(renderVolume(v, s, 200, 200), "headsq-curvature", 3, 0.005);
    EXPECT_TRUE(failure.empty()) << failure;
}

}  // namespace
}  // namespace cv
