// Where the hotspot goes on real bodies, and pictures that do not depend on the resolution. The
// figures are printed as well as checked.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "../gl/GlTestEnvironment.h"
#include "app/common/LayerData.h"
#include "app/common/PngFile.h"
#include "app/common/Presets.h"
#include "app/common/Study.h"
#include "app/common/StudyDefaults.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "support/ImageCompare.h"

namespace clearview {
namespace {

// The shared 3 mm abdomen (TotalSegmentator's CT) as a volume file.
app::StudyRequest abdomenSample() {
    app::StudyRequest r;
    r.volumeFile = test::sharedData("labels/totalseg-abdomen-ct.nii.gz");
    return r;
}

struct Frame {
    render::Renderer renderer;
    render::OffscreenTarget target;
    Frame(const app::Study& study, const render::ViewSettings& s, int w, int h) : target(w, h) {
        renderer.setVolume(study.volume);
        renderer.setViewport(w, h);
        renderer.setSettings(s);
    }
    render::RgbaImage draw(const render::ViewSettings& s) {
        renderer.setSettings(s);
        renderer.render(target.framebuffer());
        return target.read();
    }
};

// Of an 11x11 grid of cursor positions over the body (pixels whose ray meets the context), the
// share where the hotspot placed under the cursor clears the context there: at least 30 % of what
// lies behind shows through. Measured exactly, whatever the colours: the frame is drawn twice with
// the focus and the background flat black and then flat white, and their difference at the
// pixel is the context's transparency there.
double clearedShare(const app::Study& study, const render::ViewSettings& s,
                    int* positions = nullptr) {
    constexpr int kSize = 400;
    Frame f(study, s, kSize, kSize);
    auto flat = [&](render::ViewSettings v, float grey) {
        v.ambient = 1;  // the diffuse shader then draws the albedo itself
        v.background = {grey, grey, grey};
        for (render::Layer& l : v.layers)
            if (l.role == render::LayerRole::Focus) {
                l.shader = render::SurfaceShader::Diffuse;
                l.color = {grey, grey, grey};
            }
        return v;
    };
    int onBody = 0, cleared = 0;
    for (int gy = 0; gy < 11; ++gy)
        for (int gx = 0; gx < 11; ++gx) {
            const int x = (2 * gx + 1) * kSize / 22, y = (2 * gy + 1) * kSize / 22;
            f.renderer.setSettings(s);
            if (!f.renderer.probe(x, y).layers[0].hit)
                continue;
            ++onBody;
            const auto c = f.renderer.hotspotAt(x, y);
            if (!c)
                continue;
            render::ViewSettings h = s;
            h.hasFocusPoint = true;
            h.focusPoint = *c;
            const int black = f.draw(flat(h, 0)).at(x, y)[0],
                      white = f.draw(flat(h, 1)).at(x, y)[0];
            const double transparency = (white - black) / 255.0;
            cleared += transparency >= 0.3;
            if (transparency < 0.3 && std::getenv("CLEARVIEW_TEST_VERBOSE"))
                std::printf("  not cleared at %d,%d (transparency %.2f)\n", x, y, transparency);
        }
    if (positions)
        *positions = onBody;
    return onBody ? double(cleared) / onBody : 0;
}

struct Body {
    const char* name;
    app::StudyRequest request;
    render::ViewDirection view;
    double atLeast;  // the share of positions that must clear
};

TEST(HotspotOnRealBodies, FollowsTheCursorWithTheDefaults) {
    REQUIRE_SHARED_DATA();
    REQUIRE_GL();
    const app::StudyRequest abdomen = abdomenSample();
    app::StudyRequest slab, head;
    slab.dicomFolder = test::sharedData("ct/totalseg-abdomen-j2k");
    head.dicomFolder = test::sharedData("ct/ge-head-tilt-gaps");
    // The GE head's slices lie up to 7 mm apart: its skin's terraces keep some curvature
    // importance even inside the hotspot, as the paper means silhouettes to.
    const Body bodies[] = {
        {"abdomen 3 mm, anterior", abdomen, render::ViewDirection::Anterior, 0.9},
        {"abdomen 3 mm, left", abdomen, render::ViewDirection::Left, 0.9},
        {"abdomen 3 mm, posterior", abdomen, render::ViewDirection::Posterior, 0.9},
        {"abdomen slab (j2k), superior", slab, render::ViewDirection::Superior, 0.9},
        {"GE head, anterior", head, render::ViewDirection::Anterior, 0.85},
        {"GE head, right", head, render::ViewDirection::Right, 0.85}};
    for (Body b : bodies) {
        b.request.removeTable = true;  // the table and the head holder are no context to clear
        const app::Study study = app::loadStudy(b.request);
        render::ViewSettings s = app::skinBonePreset();
        s.layers[1].isoHu = app::defaultBoneIso(study.volume);
        s.radiusMm = 40;
        s.camera.view = b.view;
        int positions = 0;
        const double followed = clearedShare(study, s, &positions);
        render::ViewSettings paper = s;
        paper.focusDepthMm.reset();
        const double paperRule = clearedShare(study, paper);
        render::ViewSettings lens = s;
        lens.hotspotShape = render::HotspotShape::Lens;
        std::printf(
            "%-30s %3d positions on the body: cleared at %3.0f %% (the paper's rule %3.0f %%, the "
            "lens %3.0f %%)\n",
            b.name, positions, 100 * followed, 100 * paperRule, 100 * clearedShare(study, lens));
        EXPECT_GE(positions, 10) << b.name;
        EXPECT_GE(followed, b.atLeast) << b.name << ": the context under the cursor must clear";
        EXPECT_GT(followed, paperRule) << b.name << ": better than the paper's rule on a body";
    }
}

// A frame box-filtered down by an integer factor.
render::RgbaImage downsample(const render::RgbaImage& in, int factor) {
    render::RgbaImage out;
    out.width = in.width / factor;
    out.height = in.height / factor;
    out.pixels.resize(std::size_t(out.width) * out.height * 4);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            for (int c = 0; c < 4; ++c) {
                int sum = 0;
                for (int dy = 0; dy < factor; ++dy)
                    for (int dx = 0; dx < factor; ++dx)
                        sum += in.at(x * factor + dx, y * factor + dy)[c];
                out.at(x, y)[c] = uint8_t((sum + factor * factor / 2) / (factor * factor));
            }
    return out;
}

// Mean absolute difference per channel (0..255) over the frame.
double meanDifference(const render::RgbaImage& a, const render::RgbaImage& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        sum += std::abs(int(a.pixels[i]) - int(b.pixels[i]));
    return sum / double(a.pixels.size());
}

TEST(ResolutionIndependence, CurvatureKeepsTheSameContextAtEverySize) {
    REQUIRE_GL();
    app::StudyRequest head;
    head.sample = "head";
    const app::Study study = app::loadStudy(app::resolveSample(head));
    render::ViewSettings s = app::skinBonePreset();
    s.hasFocusPoint = true;
    s.radiusMm = 45;
    {
        Frame f(study, s, 400, 300);
        s.focusPoint = f.renderer.hotspotAt(200, 150).value();
    }
    // How far each size, brought down to 400x300, lies from the 400x300 frame: with curvature
    // importance, and without any importance (context weight 0) as the yardstick.
    auto spread = [&](double weight) {
        render::ViewSettings v = s;
        v.contextWeight = weight;
        Frame small(study, v, 400, 300);
        const render::RgbaImage base = small.draw(v);
        double worst = 0;
        for (const int factor : {2, 4, 10}) {
            Frame big(study, v, 400 * factor, 300 * factor);
            worst = std::max(worst, meanDifference(downsample(big.draw(v), factor), base));
        }
        return worst;
    };
    const double withCurvature = spread(1.0), without = spread(0.0);
    std::printf(
        "mean difference to the 400x300 frame, worst of 800x600, 1600x1200, 4000x3000: "
        "curvature importance %.2f, no importance %.2f (of 255)\n",
        withCurvature, without);
    EXPECT_LE(withCurvature, 1.3 * without + 0.3)
        << "curvature importance must not depend on the resolution";
}

TEST(ThickSlices, TheBellyOfTheAbdomenLosesItsTerraces) {
    REQUIRE_SHARED_DATA();
    // The 3 mm abdomen sample from the front: the mean curvature over the flat belly (the debug
    // view's grey level, 0..255) with the B-spline surface and with the voxels as they are.
    REQUIRE_GL();
    const app::Study study = app::loadStudy(abdomenSample());
    render::ViewSettings s = app::skinBonePreset();
    s.debugView = render::DebugView::Curvature;
    auto bellyCurvature = [&](bool smooth) {
        s.smoothThickSlices = smooth;
        Frame f(study, s, 800, 600);
        const render::RgbaImage image = f.draw(s);
        double sum = 0;
        for (int y = 300; y < 450; ++y)
            for (int x = 450; x < 650; ++x)
                sum += image.at(x, y)[0];
        if (smooth) {
            const std::string failure =
                test::matchesBaseline(image, "abdomen-belly-curvature", 3, 0.01);
            EXPECT_TRUE(failure.empty()) << failure;
        }
        return sum / (150 * 200);
    };
    const double smooth = bellyCurvature(true), raw = bellyCurvature(false);
    std::printf("mean curvature of the belly: %.1f smoothed, %.1f as sampled\n", smooth, raw);
    EXPECT_LT(smooth, 0.7 * raw) << "the slices' terraces must leave the curvature";
}

// The rings of the grid's iso-contours on the skin: the RMS (of 255) of the luminance (Rec. 709)
// less its running mean over 15 pixels down the image (rows y - 7 .. y + 7), over the lower belly
// of the abdomen sample from the front at 800x600: x in [300, 500), y in [380, 470), inside the
// body (docs/RENDERING.md, 4.2).
double bellyHighPassRms(const render::RgbaImage& image) {
    auto luminance = [&](int x, int y) {
        const auto p = image.at(x, y);
        return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    };
    double sum = 0;
    int n = 0;
    for (int y = 380; y < 470; ++y)
        for (int x = 300; x < 500; ++x) {
            double mean = 0;
            for (int k = -7; k <= 7; ++k)
                mean += luminance(x, y + k) / 15;
            sum += (luminance(x, y) - mean) * (luminance(x, y) - mean);
            ++n;
        }
    return std::sqrt(sum / n);
}

TEST(ThickSlices, TheBellySkinShowsNoRingsAndStaysWhereTheDataHasIt) {
    REQUIRE_SHARED_DATA();
    // The 3 mm abdomen sample from the front, the skin alone and opaque (no hotspot): with the
    // smooth reconstruction the belly's rings fall to at most 1.6/255 (3.3 with the B-spline of
    // the voxels as they are, 6.7 without smoothing), and the centre's skin hit stays within
    // 1.5 mm of where the slices as they are put it.
    REQUIRE_GL();
    const app::Study study = app::loadStudy(abdomenSample());
    render::ViewSettings s = app::skinBonePreset();
    s.layers = {s.layers[0]};
    s.hasFocusPoint = false;
    double rms[2];
    Vec3 hit[2];
    for (const bool smooth : {true, false}) {
        s.smoothThickSlices = smooth;
        Frame f(study, s, 800, 600);
        const render::RgbaImage image = f.draw(s);
        rms[smooth ? 0 : 1] = bellyHighPassRms(image);
        const render::PixelProbe probe = f.renderer.probe(400, 300);
        ASSERT_TRUE(probe.layers.at(0).hit);
        hit[smooth ? 0 : 1] = probe.layers[0].lps;
    }
    const double moved = length(hit[0] - hit[1]);
    std::printf(
        "belly high-pass RMS: %.2f smoothed, %.2f as sampled (of 255); the centre's skin "
        "hit moves %.2f mm\n",
        rms[0], rms[1], moved);
    EXPECT_LE(rms[0], 1.6) << "the grid's iso-contours must leave the skin";
    EXPECT_GT(rms[1], 2 * 1.6) << "the measure must see the rings where they are";
    EXPECT_LE(moved, 1.5);
}

TEST(InnerContext, TheLateralChestsHotspotIsNoDarkHoleWithItOn) {
    REQUIRE_SHARED_DATA();
    // The LIDC chest from the patient's left, the hotspot (40 mm) on the skin over the costal
    // margin (LPS 300, 118, 75), where nothing of the focus lies behind: the cleared skin leaves a
    // hole as dark as the background. With the inner context on, the hotspot's centre shows the
    // CT's grey values there; outside the hotspot, and at opacity 0, nothing changes.
    REQUIRE_GL();
    app::StudyRequest chest;
    chest.volumeFile = test::sharedData("volumes/lidc-chest-8bit.mha");
    const app::Study study = app::loadStudy(chest);
    render::ViewSettings s = app::skinBonePreset();
    app::fitDefaultLayersToStudy(s, study.volume, {true, true});
    s.camera.view = render::ViewDirection::Left;
    s.hasFocusPoint = true;
    s.focusPoint = {300, 118, 75};
    s.radiusMm = 40;
    Frame f(study, s, 800, 600);
    // The hotspot's centre on screen: the pixels within 12 of (305, 440).
    auto centre = [](const render::RgbaImage& image, int& dark) {
        double sum = 0;
        int n = 0;
        dark = 0;
        for (int y = 428; y <= 452; ++y)
            for (int x = 293; x <= 317; ++x)
                if ((x - 305) * (x - 305) + (y - 440) * (y - 440) <= 144) {
                    const auto p = image.at(x, y);
                    const double l = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
                    sum += l;
                    dark += l < 60 ? 1 : 0;
                    ++n;
                }
        dark = dark * 100 / n;
        return sum / n;
    };
    const render::PixelProbe probe = f.renderer.probe(305, 440);
    ASSERT_TRUE(probe.layers.at(0).hit) << "the skin under the hotspot";
    ASSERT_FALSE(probe.layers.at(1).hit) << "nothing of the focus behind it";
    ASSERT_FALSE(s.innerContext) << "off by default";
    const render::RgbaImage off = f.draw(s);
    s.innerContext = true;
    const render::RgbaImage on = f.draw(s);
    s.innerContextOpacity = 0;
    const render::RgbaImage clear = f.draw(s);
    int darkOff = 0, darkOn = 0;
    const double lOff = centre(off, darkOff), lOn = centre(on, darkOn);
    std::printf(
        "hotspot centre: luminance %.1f with the inner context off (%d %% of pixels below "
        "60), %.1f on (%d %%)\n",
        lOff, darkOff, lOn, darkOn);
    EXPECT_EQ(test::compareImages(clear, off, 0).fractionOverTolerance, 0.0)
        << "at opacity 0 the frame is the one without it";
    EXPECT_GE(darkOff, 20) << "without it the hole is near-black, as before";
    EXPECT_LE(darkOn, 5);
    EXPECT_GT(lOn, lOff + 25);
    // Beyond the hotspot's reach on screen (its 40 mm are under 60 pixels here) nothing changes.
    int changedOutside = 0;
    for (int y = 0; y < 600; ++y)
        for (int x = 0; x < 800; ++x)
            if ((x - 305) * (x - 305) + (y - 440) * (y - 440) > 80 * 80)
                changedOutside += std::equal(on.at(x, y), on.at(x, y) + 4, off.at(x, y)) ? 0 : 1;
    EXPECT_EQ(changedOutside, 0);
}

TEST(DistanceImportance, TheLiverShowsThroughTheSkinWithTheDefaults) {
    REQUIRE_SHARED_DATA();
    // The abdomen sample's liver as the focus under distance importance, every other setting its
    // default and the distance scale measured as on a first frame: over the liver the hotspot
    // shows it. (The earlier scale, 36 mm for a liver 50-85 mm under the skin, left the skin
    // shut.)
    REQUIRE_GL();
    app::StudyRequest request;
    request.sample = "abdomen";
    const app::Study study = app::loadStudy(request);
    render::ViewSettings s = app::skinBonePreset();
    s.layers.resize(1);  // the skin
    render::Layer liver;
    liver.role = render::LayerRole::Focus;
    liver.source = render::LayerSource::Segment;
    liver.name = "liver";
    liver.shader = render::SurfaceShader::Diffuse;  // as --focus segment:liver draws it
    s.layers.push_back(liver);
    app::resolveSegmentLayers(s, study, {true, false});  // the liver takes its label's colour
    app::fitDefaultLayersToStudy(s, study.volume, {true, false});
    s.importance = render::ImportanceMode::Distance;
    s.radiusMm = app::defaultRadiusMm(study.volume);
    constexpr int kW = 800, kH = 600;
    render::ViewSettings skinOnly = s;
    skinOnly.layers.resize(1);
    Frame f(study, skinOnly, kW, kH);
    app::provideLayerData(f.renderer, s, study);  // the liver's surface, before it is shown
    f.renderer.setSettings(s);
    s.distanceScaleMm = app::measuredDistanceScaleMm(f.renderer, s.distanceScaleMm);
    std::printf("measured distance scale %.0f mm\n", s.distanceScaleMm);
    // The cursor over the liver's middle: the median of the pixels that see it.
    std::vector<int> xs, ys;
    f.renderer.setSettings(s);
    for (int y = 10; y < kH; y += 20)
        for (int x = 10; x < kW; x += 20)
            if (f.renderer.probe(x, y).layers[1].hit) {
                xs.push_back(x);
                ys.push_back(y);
            }
    ASSERT_GT(xs.size(), 20u) << "the liver is seen";
    std::nth_element(xs.begin(), xs.begin() + long(xs.size() / 2), xs.end());
    std::nth_element(ys.begin(), ys.begin() + long(ys.size() / 2), ys.end());
    const int cx = xs[xs.size() / 2], cy = ys[ys.size() / 2];
    const auto c = f.renderer.hotspotAt(cx, cy);
    ASSERT_TRUE(c);
    render::ViewSettings without = s;
    without.hasFocusPoint = false;
    render::ViewSettings with = s;
    with.hasFocusPoint = true;
    with.focusPoint = *c;
    const render::RgbaImage shut = f.draw(without), open = f.draw(with);
    // The mean change over the hotspot's centre: a disc of a third of its radius on screen.
    const double r = with.radiusMm / f.renderer.camera().mmPerPixelAt(*c, kH) / 3;
    double sum = 0;
    int n = 0;
    for (int y = int(cy - r); y <= int(cy + r); ++y)
        for (int x = int(cx - r); x <= int(cx + r); ++x)
            if (x >= 0 && y >= 0 && x < kW && y < kH &&
                (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) {
                for (int k = 0; k < 3; ++k)
                    sum += std::abs(int(open.at(x, y)[k]) - int(shut.at(x, y)[k]));
                n += 3;
            }
    ASSERT_GT(n, 0);
    const double mean = sum / n;
    std::printf("hotspot centre over the liver changes by %.1f/255 on average\n", mean);
    EXPECT_GE(mean, 25.0);
    const char* keep = std::getenv("CLEARVIEW_WRITE_COMPARISONS");
    if (keep && std::string(keep) == "1") {
        app::writePng(test::outputDir() + "/distance-liver-with.png", open);
        app::writePng(test::outputDir() + "/distance-liver-without.png", shut);
    }
}

}  // namespace
}  // namespace clearview
