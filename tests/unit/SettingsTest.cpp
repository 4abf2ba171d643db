// The settings struct, which stage each change invalidates, and the CLI's parsing into it.
#include <gtest/gtest.h>

#include "app/cli/CliOptions.h"
#include "app/common/Session.h"
#include "io/data/Error.h"
#include "render/Stages.h"

#include <nlohmann/json.hpp>

namespace cv {
namespace {

using render::ViewSettings;

TEST(Stages, HotspotRadiusWeightBorderAreCompositeOnly) {
    const ViewSettings a = render::skinBonePreset();
    ViewSettings b = a;
    b.hasFocusPoint = true;
    b.focusPoint = {1, 2, 3};
    EXPECT_EQ(render::invalidatedStages(a, b), render::kStageComposite);
    b = a;
    b.radiusMm = 77;
    b.contextWeight = 0.1;
    b.border = 0;
    b.background = {1, 1, 1};
    EXPECT_EQ(render::invalidatedStages(a, b), render::kStageComposite);
}

TEST(Stages, ShadersLightAndImportanceReshadeWithoutReextracting) {
    const ViewSettings a = render::skinBonePreset();
    const unsigned shade = render::kStageShade | render::kStageComposite;
    ViewSettings b = a;
    b.layers[0].shader = render::SurfaceShader::Diffuse;
    EXPECT_EQ(render::invalidatedStages(a, b), shade);
    b = a;
    b.layers[1].color = {1, 0, 0};
    EXPECT_EQ(render::invalidatedStages(a, b), shade);
    b = a;
    b.lightOffsetMm = {10, 0, 0};
    b.ambient = 0.5;
    EXPECT_EQ(render::invalidatedStages(a, b), shade);
    b = a;
    b.distanceScaleMm = 3;
    b.importance = render::ImportanceMode::ViewDistance;
    EXPECT_EQ(render::invalidatedStages(a, b), shade);
    b = a;
    b.maxProximityMm = 12;
    EXPECT_EQ(render::invalidatedStages(a, b), shade | render::kStageProximity);
}

TEST(Stages, CameraAndLayerDefinitionsReextract) {
    const ViewSettings a = render::skinBonePreset();
    ViewSettings b = a;
    b.camera.zoom = 2;
    EXPECT_EQ(render::invalidatedStages(a, b), render::kStageAll);
    b = a;
    b.layers[1].isoHu = 250;
    EXPECT_EQ(render::invalidatedStages(a, b), render::kStageAll);
    b = a;
    b.layers.pop_back();
    EXPECT_EQ(render::invalidatedStages(a, b), render::kStageAll);
    b = a;
    b.stepVoxels = 0.25;
    EXPECT_EQ(render::invalidatedStages(a, b), render::kStageAll);
}

TEST(Stages, NoChangeNoWork) {
    const ViewSettings a = render::skinBonePreset();
    EXPECT_EQ(render::invalidatedStages(a, a), render::kStageNone);
}

TEST(Settings, SkinBonePresetMatchesSpec) {
    const ViewSettings s = render::skinBonePreset();
    ASSERT_EQ(s.layers.size(), 2u);
    EXPECT_EQ(s.layers[0].role, render::LayerRole::Context);
    EXPECT_EQ(s.layers[0].isoHu, -500);
    EXPECT_EQ(s.layers[0].shader, render::SurfaceShader::Skin);
    EXPECT_EQ(s.layers[1].role, render::LayerRole::Focus);
    EXPECT_EQ(s.layers[1].isoHu, 300);
    EXPECT_EQ(s.layers[1].shader, render::SurfaceShader::Bone);
    EXPECT_EQ(s.importance, render::ImportanceMode::Curvature);
    EXPECT_EQ(s.camera.view, render::ViewDirection::Anterior);
    EXPECT_EQ(s.focusLayerIndex(), 1);
}

TEST(Settings, NamesRoundTrip) {
    for (int i = 0; i < 6; ++i) {
        render::ViewDirection v{};
        ASSERT_TRUE(render::parseView(render::toString(render::ViewDirection(i)), v));
        EXPECT_EQ(int(v), i);
    }
    render::SurfaceShader sh{};
    EXPECT_TRUE(render::parseShader("gooch", sh));
    EXPECT_EQ(sh, render::SurfaceShader::Gooch);
    EXPECT_FALSE(render::parseShader("phong", sh));
    render::ImportanceMode m{};
    EXPECT_TRUE(render::parseImportance("view-distance", m));
    EXPECT_EQ(m, render::ImportanceMode::ViewDistance);
}

std::vector<std::string> args(std::initializer_list<const char*> a) { return {a.begin(), a.end()}; }

TEST(CliOptions, ParsesLayersHotspotAndView) {
    const app::CliOptions o = app::parseCommandLine(
        args({"--dicom", "/data/ct", "--context", "iso:-400,shader=diffuse,color=#ff8000", "--focus",
              "iso:250", "--hotspot", "120,80", "--radius", "25", "--context-weight", "0.5",
              "--importance", "distance", "--distance-scale", "8", "--border", "0.2", "--view",
              "left", "--rotate", "30,-10", "--zoom", "1.5", "--size", "1024x768", "--out", "x.png"}));
    EXPECT_EQ(o.study.dicomFolder, "/data/ct");
    ASSERT_EQ(o.view.layers.size(), 2u);
    EXPECT_EQ(o.view.layers[0].isoHu, -400);
    EXPECT_EQ(o.view.layers[0].shader, render::SurfaceShader::Diffuse);
    EXPECT_FLOAT_EQ(o.view.layers[0].color[0], 1.0f);
    EXPECT_FLOAT_EQ(o.view.layers[0].color[1], 128 / 255.0f);
    EXPECT_EQ(o.view.layers[1].role, render::LayerRole::Focus);
    EXPECT_EQ(o.view.layers[1].shader, render::SurfaceShader::Bone);
    ASSERT_TRUE(o.hotspotPixel.has_value());
    EXPECT_EQ((*o.hotspotPixel)[0], 120);
    EXPECT_EQ(o.view.radiusMm, 25);
    EXPECT_TRUE(o.radiusGiven);
    EXPECT_EQ(o.view.importance, render::ImportanceMode::Distance);
    EXPECT_EQ(o.view.camera.view, render::ViewDirection::Left);
    EXPECT_EQ(o.view.camera.azimuthDeg, 30);
    EXPECT_EQ(o.view.camera.elevationDeg, -10);
    EXPECT_EQ(o.width, 1024);
    EXPECT_EQ(o.height, 768);
}

TEST(CliOptions, DefaultsToTheSkinBonePreset) {
    const app::CliOptions o = app::parseCommandLine(args({"--out", "x.png"}));
    EXPECT_EQ(o.view.layers, render::skinBonePreset().layers);
    EXPECT_EQ(o.width, 800);
    EXPECT_EQ(o.height, 600);
    EXPECT_TRUE(o.study.dicomFolder.empty());
}

TEST(CliOptions, RejectsBadUsage) {
    const std::vector<std::vector<std::string>> bad = {
        args({"--out"}),
        args({"--bogus", "--out", "x.png"}),
        args({"--size", "800", "--out", "x.png"}),
        args({"--size", "0x600", "--out", "x.png"}),
        args({"--radius", "-3", "--out", "x.png"}),
        args({"--context", "iso:abc", "--out", "x.png"}),
        args({"--context", "iso:-500,shader=phong", "--out", "x.png"}),
        args({"--context", "iso:-500,color=red", "--out", "x.png"}),
        args({"--hotspot", "1,2,3", "--out", "x.png"}),
        args({"--view", "sideways", "--out", "x.png"}),
        args({"--importance", "beauty", "--out", "x.png"}),
        args({"--hotspot", "1,2", "--hotspot-lps", "1,2,3", "--out", "x.png"}),
        args({}),
    };
    for (const auto& a : bad) EXPECT_THROW(app::parseCommandLine(a), UsageError) << (a.empty() ? "(none)" : a[0]);
}

TEST(Session, JsonRoundTripKeepsEverySetting) {
    app::Session s;
    s.study.dicomFolder = "/data/ct";
    s.study.series = "2";
    s.study.labelsFile = "/data/seg.nii.gz";
    s.width = 1024;
    s.height = 512;
    render::ViewSettings& v = s.view;
    render::Layer vol;
    vol.source = render::LayerSource::Volume;
    vol.transferFunction = "ct-angio";
    render::Layer seg;
    seg.role = render::LayerRole::Focus;
    seg.source = render::LayerSource::Segment;
    seg.segments = {3, 5};
    seg.name = "kidney_left+liver";
    seg.shader = render::SurfaceShader::Gooch;
    seg.color = {0.1f, 0.2f, 0.3f};
    render::Layer mesh;
    mesh.role = render::LayerRole::Focus;
    mesh.source = render::LayerSource::Mesh;
    mesh.meshPath = "/data/implant.stl";
    v.layers = {v.layers[0], vol, seg, mesh, v.layers[1]};
    v.camera = {render::ViewDirection::Left, 12.5, -3, 1.7};
    v.hasFocusPoint = true;
    v.focusPoint = {1.25, -2.5, 700.125};
    v.radiusMm = 33;
    v.contextWeight = 0.4;
    v.importance = render::ImportanceMode::Distance;
    v.distanceScaleMm = 7;
    v.border = 0.9;
    v.ambient = 0.1;
    v.lightOffsetMm = {10, 20, 30};
    v.transparentBackground = true;
    v.stepVoxels = 0.75;
    v.emptySpaceSkipping = false;
    v.debugView = render::DebugView::Curvature;
    v.debugLayer = 2;
    const app::Session back = app::sessionFromJson(nlohmann::json::parse(app::sessionToJson(s).dump()), "test");
    EXPECT_EQ(back.study, s.study);
    EXPECT_EQ(back.width, 1024);
    EXPECT_EQ(back.view.layers, v.layers);
    EXPECT_EQ(back.view.camera, v.camera);
    EXPECT_TRUE(back.view.hasFocusPoint);
    EXPECT_EQ(back.view.focusPoint.z, 700.125);
    EXPECT_EQ(render::invalidatedStages(back.view, v), render::kStageNone) << "nothing differs";
}

TEST(Session, HugeNumbersAreRefusedNotConverted) {
    // Found by fuzzing: an integer field of 1e18 was converted to int (undefined behaviour).
    for (const char* text : {R"({"version": 1e18})", R"({"version": 1, "size": [1e18, 2]})",
                             R"({"version": 1, "layers": [{"segments": [1e18]}]})",
                             R"({"version": 1, "layers": [{"color": [1e300, 0, 0]}]})", R"({"version": 1.5})"})
        EXPECT_THROW(app::sessionFromJson(nlohmann::json::parse(text), "s.json"), InputError) << text;
}

TEST(CliOptions, InfoNeedsNoOutput) {
    const app::CliOptions o = app::parseCommandLine(args({"--info", "--probe-lps", "1,2,3", "--probe-lps", "-4,5.5,6"}));
    EXPECT_TRUE(o.info);
    ASSERT_EQ(o.probes.size(), 2u);
    EXPECT_EQ(o.probes[1].y, 5.5);
}

}  // namespace
}  // namespace cv
