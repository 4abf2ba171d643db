// The settings struct, which stage each change invalidates, the CLI's parsing into it, and the
// one range table the CLI, sessions and presets share (whatever is saved can be reopened).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "../support/Messages.h"
#include "app/cli/CliOptions.h"
#include "app/common/Presets.h"
#include "app/common/Session.h"
#include "app/common/SettingsSchema.h"
#include "core/Error.h"
#include "core/Text.h"
#include "render/Camera.h"
#include "render/Stages.h"

#include <nlohmann/json.hpp>

namespace clearview {
namespace {

using render::ViewSettings;
namespace fs = std::filesystem;
using test::messageOf;

TEST(Stages, HotspotRadiusWeightBorderAreCompositeOnly) {
    const ViewSettings a = app::skinBonePreset();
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
    const ViewSettings a = app::skinBonePreset();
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
    const ViewSettings a = app::skinBonePreset();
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
    const ViewSettings a = app::skinBonePreset();
    EXPECT_EQ(render::invalidatedStages(a, a), render::kStageNone);
}

// The contract, but for the bone: 200 HU, where a real sternum's thin cortex closes
// (docs/RENDERING.md, 10.1).
TEST(Settings, SkinBonePresetMatchesSpec) {
    const ViewSettings s = app::skinBonePreset();
    ASSERT_EQ(s.layers.size(), 2u);
    EXPECT_EQ(s.layers[0].role, render::LayerRole::Context);
    EXPECT_EQ(s.layers[0].isoHu, -500);
    EXPECT_EQ(s.layers[0].shader, render::SurfaceShader::Skin);
    EXPECT_EQ(s.layers[1].role, render::LayerRole::Focus);
    EXPECT_EQ(s.layers[1].isoHu, 200);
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

std::vector<std::string> args(std::initializer_list<const char*> a) {
    return {a.begin(), a.end()};
}

TEST(CliOptions, ParsesLayersHotspotAndView) {
    const app::CliOptions o = app::parseCommandLine(args({"--dicom",
                                                          "/data/ct",
                                                          "--context",
                                                          "iso:-400,shader=diffuse,color=#ff8000",
                                                          "--focus",
                                                          "iso:250",
                                                          "--hotspot",
                                                          "120,80",
                                                          "--radius",
                                                          "25",
                                                          "--context-weight",
                                                          "0.5",
                                                          "--importance",
                                                          "distance",
                                                          "--distance-scale",
                                                          "8",
                                                          "--border",
                                                          "0.2",
                                                          "--view",
                                                          "left",
                                                          "--rotate",
                                                          "30,-10",
                                                          "--zoom",
                                                          "1.5",
                                                          "--size",
                                                          "1024x768",
                                                          "--out",
                                                          "x.png"}));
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
    EXPECT_EQ(o.view.layers, app::skinBonePreset().layers);
    EXPECT_EQ(o.width, 800);
    EXPECT_EQ(o.height, 600);
    EXPECT_TRUE(o.study.dicomFolder.empty());
}

// A lone --focus keeps the default context (the skin), a lone --context the default focus (the
// bone), each still marked default so the study's fitted levels replace its iso-value.
TEST(CliOptions, ALoneLayerKeepsTheOtherDefault) {
    const auto preset = app::skinBonePreset().layers;
    const app::CliOptions focus =
        app::parseCommandLine(args({"--focus", "segment:liver", "--out", "x.png"}));
    ASSERT_EQ(focus.view.layers.size(), 2u);
    EXPECT_EQ(focus.view.layers[0], preset[0]);
    EXPECT_EQ(app::layerSpec(focus.view.layers[1]), "segment:liver");
    EXPECT_EQ(focus.layerIsDefault, (std::vector<bool>{true, false}));

    const app::CliOptions context =
        app::parseCommandLine(args({"--context", "iso:-300", "--out", "x.png"}));
    ASSERT_EQ(context.view.layers.size(), 2u);
    EXPECT_EQ(app::layerSpec(context.view.layers[0]), "iso:-300");
    EXPECT_EQ(context.view.layers[1], preset[1]);
    EXPECT_EQ(context.layerIsDefault, (std::vector<bool>{false, true}));

    const app::CliOptions both = app::parseCommandLine(
        args({"--context", "iso:-300", "--focus", "iso:250", "--out", "x.png"}));
    EXPECT_EQ(both.view.layers.size(), 2u);
    EXPECT_EQ(both.layerIsDefault, (std::vector<bool>{false, false}));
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
    for (const auto& a : bad)
        EXPECT_THROW(app::parseCommandLine(a), UsageError) << (a.empty() ? "(none)" : a[0]);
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
    v.hotspotShape = render::HotspotShape::Lens;
    v.focusDepthMm.reset();  // the paper's rule
    v.cropLps = render::CropBox{{-100, -80, 10}, {120, 90.5, 300}};
    v.clipPlanes = {{{0, 0, 100}, {0, 0, 1}}, {{5, 0, 0}, normalize(Vec3{1, 1, 0})}};
    v.clipAtHotspot = true;
    v.cutWindow = 1500;
    v.cutLevel = -600;
    v.lightAzimuthDeg = 20;
    v.lightElevationDeg = -10;
    v.smoothThickSlices = false;
    v.innerContext = true;
    v.innerContextOpacity = 0.25;
    v.innerContextWindow = 1500;
    v.innerContextLevel = -600;
    const app::Session back =
        app::sessionFromJson(nlohmann::json::parse(app::sessionToJson(s).dump()), "test");
    EXPECT_EQ(back.view.hotspotShape, render::HotspotShape::Lens);
    EXPECT_FALSE(back.view.focusDepthMm);
    EXPECT_EQ(back.view.cropLps, v.cropLps);
    EXPECT_EQ(back.view.clipPlanes, v.clipPlanes);
    EXPECT_EQ(back.study, s.study);
    EXPECT_EQ(back.width, 1024);
    EXPECT_EQ(back.view.layers, v.layers);
    EXPECT_EQ(back.view.camera, v.camera);
    EXPECT_TRUE(back.view.hasFocusPoint);
    EXPECT_EQ(back.view.focusPoint.z, 700.125);
    EXPECT_TRUE(back.view.innerContext);
    EXPECT_EQ(back.view.innerContextOpacity, 0.25);
    EXPECT_EQ(back.view.innerContextLevel, -600);
    EXPECT_EQ(render::invalidatedStages(back.view, v), render::kStageNone) << "nothing differs";
}

TEST(Session, HugeNumbersAreRefusedNotConverted) {
    // Found by fuzzing: an integer field of 1e18 was converted to int (undefined behaviour).
    for (const char* text :
         {R"({"version": 1e18})", R"({"version": 1, "size": [1e18, 2]})",
          R"({"version": 1, "layers": [{"segments": [1e18]}]})",
          R"({"version": 1, "layers": [{"color": [1e300, 0, 0]}]})", R"({"version": 1.5})"})
        EXPECT_THROW(app::sessionFromJson(nlohmann::json::parse(text), "s.json"), InputError)
            << text;
}

TEST(CliOptions, InfoNeedsNoOutput) {
    const app::CliOptions o =
        app::parseCommandLine(args({"--info", "--probe-lps", "1,2,3", "--probe-lps", "-4,5.5,6"}));
    EXPECT_TRUE(o.info);
    ASSERT_EQ(o.probes.size(), 2u);
    EXPECT_EQ(o.probes[1].y, 5.5);
}

// ---- One range per setting (app/common/SettingsSchema.h), shared by the CLI, sessions and
// presets.

TEST(SettingsSchema, EveryDefaultLiesInItsRange) {
    const auto& table = app::settingRanges();
    for (std::size_t i = 0; i < table.size(); ++i) {
        const app::SettingRange& r = table[i];
        EXPECT_EQ(std::size_t(r.setting), i) << "the table follows the enum";
        EXPECT_LE(r.min, r.max) << r.key;
        EXPECT_TRUE(app::inRange(r.setting, r.defaultValue))
            << r.key << " default " << r.defaultValue;
        EXPECT_FALSE(r.key.empty() && r.option.empty()) << "named somewhere";
    }
    EXPECT_FALSE(app::inRange(app::Setting::Border, std::nan("")));
    EXPECT_FALSE(app::inRange(app::Setting::DebugLayer, 1.5)) << "whole numbers only";
    EXPECT_EQ(app::allowedRange(app::Setting::Border), "values from 0 to 1");
    EXPECT_EQ(app::allowedRange(app::Setting::DebugLayer), "whole numbers from 0 to 15");
    EXPECT_EQ(formatNumber(1e300), "1e+300");
    EXPECT_EQ(formatNumber(-5), "-5");
}

TEST(SettingsSchema, TheCliRefusesOutOfRangeValuesNamingTheOptionAndTheRange) {
    const std::pair<std::vector<std::string>, const char*> cases[] = {
        {args({"--context-weight", "-5"}),
         "--context-weight: -5 is out of range; allowed are values from 0 to"},
        {args({"--border", "-3"}), "--border: -3 is out of range; allowed are values from 0 to 1"},
        {args({"--border", "7"}), "--border: 7 is out of range"},
        {args({"--radius", "1e308"}),
         "--radius: 1e+308 is out of range; allowed are values from 0.001 to 1000000 mm"},
        {args({"--radius", "0"}), "--radius: 0 is out of range"},
        {args({"--zoom", "1e-9"}),
         "--zoom: 1e-09 is out of range; allowed are values from 0.001 to 1000"},
        {args({"--rotate", "1e300,0"}), "--rotate: 1e+300 is out of range"},
        {args({"--rotate", "0,-1e300"}), "--rotate: -1e+300 is out of range"},
        {args({"--context", "iso:1e30"}),
         "iso:1e30: 1e+30 is out of range; allowed are values from -32768 to 32767 HU"},
        {args({"--debug-layer", "99"}),
         "--debug-layer: 99 is out of range; allowed are whole numbers from 0 to 15"},
        {args({"--debug-layer", "1.5"}), "--debug-layer: 1.5 is out of range"},
        {args({"--ambient", "5"}), "--ambient: 5 is out of range; allowed are values from 0 to 1"},
        {args({"--step", "0.001"}), "--step: 0.001 is out of range"},
        {args({"--distance-scale", "-1"}), "--distance-scale: -1 is out of range"},
        {args({"--frames", "1e300"}), "--frames: 1e+300 is out of range"},
        {args({"--hotspot-frames", "-2"}), "--hotspot-frames: -2 is out of range"},
        {args({"--hotspot-lps", "0,1e300,0"}), "--hotspot-lps: 1e+300 is out of range"},
        {args({"--light-offset", "1e20,0,0"}), "--light-offset: 1e+20 is out of range"},
        {args({"--size", "100000x10"}),
         "--size: 100000 is out of range; allowed are whole numbers from 1 to 65536"},
        {args({"--size", "800x0.5"}), "--size: 0.5 is out of range"},
        {args({"--context-weight", "-2"}), "--context-weight: -2 is out of range"},
        {args({"--border", "-1"}), "--border: -1 is out of range"},
        {args({"--light", "0,91"}),
         "--light: 91 is out of range; allowed are values from -90 to 90 degrees"},
        {args({"--cut-window", "0,40"}),
         "--cut-window: 0 is out of range; allowed are values from 1 to"},
        {args({"--crop-lps", "5,-5,0,1,0,1"}),
         "--crop-lps: XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX in mm, each minimum"},
        {args({"--debug-view", "depth"}),
         "--debug-view: \"depth\" is not one of off, positions, normals, curvature or"},
        {args({"--hotspot", "1e300,5"}),
         "--hotspot: pixel (1e+300, 5) lies outside the 800x600 image (x from 0 to 799"},
        {args({"--hotspot", "-3,5"}), "--hotspot: pixel (-3, 5) lies outside"},
        {args({"--hotspot", "100,50", "--size", "64x48"}),
         "--hotspot: pixel (100, 50) lies outside the 64x48 image"},
        {args({"--measure", "800,0"}), "--measure: pixel (800, 0) lies outside the 800x600 image"},
    };
    for (const auto& [given, says] : cases) {
        std::vector<std::string> a = given;
        a.insert(a.end(), {"--out", "x.png"});
        const std::string m = messageOf([&] {
            try {
                app::parseCommandLine(a);
            } catch (const UsageError&) {
                throw;
            } catch (const std::exception& e) {
                throw std::runtime_error(std::string("not a UsageError: ") + e.what());
            }
        });
        EXPECT_NE(m.find(says), std::string::npos) << given[0] << " " << given[1] << ": " << m;
    }
    // The edges themselves are allowed.
    EXPECT_NO_THROW(app::parseCommandLine(args({"--context-weight",
                                                "0",
                                                "--border",
                                                "1",
                                                "--radius",
                                                "1000000",
                                                "--zoom",
                                                "0.001",
                                                "--rotate",
                                                "-1000000,1000000",
                                                "--debug-layer",
                                                "15",
                                                "--ambient",
                                                "0",
                                                "--step",
                                                "0.01",
                                                "--hotspot",
                                                "799,599",
                                                "--out",
                                                "x.png"})));
}

TEST(SettingsSchema, TheSessionReaderRefusesTheSameValuesNamingTheKey) {
    const std::pair<const char*, const char*> cases[] = {
        {R"({"version": 1, "context_weight": -5})",
         "\"context_weight\" = -5 is out of range; allowed are values from 0"},
        {R"({"version": 1, "border": -3})", "\"border\" = -3 is out of range"},
        {R"({"version": 1, "border": 7})", "\"border\" = 7 is out of range"},
        {R"({"version": 1, "radius_mm": 1e308})", "\"radius_mm\" = 1e+308 is out of range"},
        {R"({"version": 1, "camera": {"zoom": 1e-9}})", "\"camera.zoom\" = 1e-09 is out of range"},
        {R"({"version": 1, "camera": {"azimuth_deg": 1e300}})",
         "\"camera.azimuth_deg\" = 1e+300 is out of range"},
        {R"({"version": 1, "layers": [{"iso_hu": 1e30}]})",
         "\"layers[].iso_hu\" = 1e+30 is out of range"},
        {R"({"version": 1, "debug_layer": 99})", "\"debug_layer\" = 99 is out of range"},
        {R"({"version": 1, "ambient": 5})", "\"ambient\" = 5 is out of range"},
        {R"({"version": 1, "hotspot_lps": [0, 1e300, 0]})",
         "\"hotspot_lps\" = 1e+300 is out of range"},
        {R"({"version": 1, "size": [100000, 10]})", "\"size\" = 100000 is out of range"},
        {R"({"version": 1, "camera": "front"})",
         "\"camera\" must be an object of settings {...}, not the text \"front\""},
        {R"({"version": 1, "slices": [400, 40]})", "\"slices\" must be an object"},
        {R"({"version": 1, "radius_mm": "wide"})",
         "\"radius_mm\" must be a number, not the text \"wide\""},
        {R"({"version": 1, "transparent": "yes"})", "\"transparent\" must be true or false"},
        {R"({"version": 1, "layers": [{"visible": 1}]})",
         "\"layers[].visible\" must be true or false"},
        {R"({"version": 1, "layers": [{"shader": 3}]})", "\"layers[].shader\" must be text"},
        {R"({"version": 1, "layers": {"role": "focus"}})", "\"layers\" is a list of layers"},
        {R"({"version": 1, "radius": 30})", "unknown key \"radius\""},
        {R"({"version": 1, "camera": {"fov": 30}})", "unknown key \"camera.fov\""},
        {R"({"version": 1, "input": {"dicom": "/x", "patient": "DOE"}})",
         "unknown key \"input.patient\""},
        {R"({"version": 1, "layers": [{"role": "focus", "alpha": 0.5}]})",
         "unknown key \"layers[].alpha\""},
        {R"({"version": 1, "slices": {"window": 400, "gamma": 2}})",
         "unknown key \"slices.gamma\""},
        {R"({"version": 1, "background": [0, 2, 0]})", "\"background\" = 2 is out of range"},
        {R"({"version": 1, "focus_depth_mm": "deep"})",
         "\"focus_depth_mm\" must be a number (mm) or \"off\""},
    };
    for (const auto& [text, says] : cases) {
        const std::string& body = text;  // a lambda may not capture a structured binding
        const std::string m = messageOf([&] {
            try {
                app::sessionFromJson(nlohmann::json::parse(body), "s.json");
            } catch (const InputError&) {
                throw;
            } catch (const std::exception& e) {
                throw std::runtime_error(std::string("not an InputError: ") + e.what());
            }
        });
        EXPECT_EQ(m.rfind("s.json: ", 0), 0u) << m;
        EXPECT_NE(m.find(says), std::string::npos) << text << ": " << m;
    }
}

// Whatever the CLI accepts, a session written from it reads back, unchanged.
TEST(SettingsSchema, EverySessionTheCliCanWriteReadsBack) {
    const std::vector<std::vector<std::string>> runs = {
        args({"--context-weight", "0",
              "--border",         "1",
              "--radius",         "1000000",
              "--zoom",           "0.001",
              "--rotate",         "-1000000,1000000",
              "--debug-layer",    "15",
              "--ambient",        "1",
              "--step",           "4",
              "--distance-scale", "0.001",
              "--size",           "65536x1",
              "--hotspot-lps",    "-1000000,1000000,0",
              "--light-offset",   "1000000,-1000000,0",
              "--context",        "iso:-32768,color=#000000",
              "--focus",          "iso:32767,color=#ffffff"}),
        args({"--context-weight", "1000000",  "--border",     "0",
              "--radius",         "0.001",    "--zoom",       "1000",
              "--ambient",        "0",        "--step",       "0.01",
              "--distance-scale", "1000000",  "--size",       "1x65536",
              "--debug-view",     "normals",  "--importance", "view-distance",
              "--transparent",    "--no-skip"}),
    };
    for (std::vector<std::string> a : runs) {
        a.insert(a.end(), {"--out", "x.png"});
        const app::CliOptions o = app::parseCommandLine(a);
        app::Session s;
        s.study = o.study;
        s.view = o.view;
        if (o.hotspotLps) {
            s.view.hasFocusPoint = true;
            s.view.focusPoint = *o.hotspotLps;
        }
        s.width = o.width;
        s.height = o.height;
        app::Session back;
        ASSERT_NO_THROW(back = app::sessionFromJson(
                            nlohmann::json::parse(app::sessionToJson(s).dump()), "saved.json"))
            << a[1];
        EXPECT_EQ(render::invalidatedStages(back.view, s.view), render::kStageNone);
        EXPECT_EQ(back.view.layers, s.view.layers);
        EXPECT_EQ(back.width, s.width);
        EXPECT_EQ(back.height, s.height);
    }
}

TEST(SettingsSchema, PresetsKeepTheirOwnKeysAndShareTheRanges) {
    const app::Study none;
    // The bundled presets load (the segment ones then ask for a label map, not about their keys).
    EXPECT_NO_THROW(app::applyPreset("skin-bone", none, app::skinBonePreset()));
    for (const char* id : {"organs", "vessels"}) {
        const std::string m = messageOf([&] { app::applyPreset(id, none, app::skinBonePreset()); });
        EXPECT_NE(m.find("no label map"), std::string::npos) << id << ": " << m;
    }
    const fs::path d =
        fs::temp_directory_path() / ("clearview-presets-" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::ofstream(d / "weight.json") << R"({"version": 1, "name": "mine", "context_weight": -5})";
    std::ofstream(d / "typo.json")
        << R"({"version": 1, "name": "mine", "focus_segment": ["liver"]})";
    EXPECT_NE(messageOf([&] {
                  app::applyPreset((d / "weight.json").string(), none, app::skinBonePreset());
              }).find("\"context_weight\" = -5 is out of range"),
              std::string::npos);
    EXPECT_NE(messageOf([&] {
                  app::applyPreset((d / "typo.json").string(), none, app::skinBonePreset());
              }).find("unknown key \"focus_segment\""),
              std::string::npos);
    // What Save View as Preset writes, Load Preset reads.
    render::ViewSettings v = app::skinBonePreset();
    v.contextWeight = 0;
    v.border = 1;
    v.hotspotShape = render::HotspotShape::Lens;
    v.focusDepthMm.reset();
    v.cropLps = render::CropBox{{-50, -60, 700}, {50, 80, 820}};
    v.clipPlanes = {{{0, 10, 0}, {0, 1, 0}}};
    v.clipAtHotspot = true;
    v.cutWindow = 1800;
    v.cutLevel = 400;
    v.lightAzimuthDeg = 15;
    v.smoothThickSlices = false;
    app::savePreset((d / "saved.json").string(), "saved", v, true);
    const render::ViewSettings back =
        app::applyPreset((d / "saved.json").string(), none, app::skinBonePreset());
    EXPECT_EQ(back.contextWeight, 0);
    EXPECT_EQ(back.border, 1);
    EXPECT_EQ(back.hotspotShape, render::HotspotShape::Lens);
    EXPECT_FALSE(back.focusDepthMm);
    EXPECT_EQ(back.cropLps, v.cropLps);
    EXPECT_EQ(back.clipPlanes, v.clipPlanes);
    EXPECT_TRUE(back.clipAtHotspot);
    EXPECT_EQ(back.cutWindow, 1800);
    EXPECT_EQ(back.lightAzimuthDeg, 15);
    EXPECT_FALSE(back.smoothThickSlices);
    // A preset that names none of them leaves the current view's own.
    render::ViewSettings cropped = app::skinBonePreset();
    cropped.cropLps = v.cropLps;
    EXPECT_EQ(app::applyPreset("skin-bone", none, cropped).cropLps, v.cropLps);
    fs::remove_all(d);
}

TEST(Session, AFifoOrADeviceIsRefusedAtOnce) {
    const fs::path d =
        fs::temp_directory_path() / ("clearview-session-fifo-" + std::to_string(::getpid()));
    fs::create_directories(d);
    ASSERT_EQ(::mkfifo((d / "s.json").c_str(), 0600), 0);
    // Nothing writes to the pipe: a blocking open would wait for ever.
    const std::string m = messageOf([&] { app::readSession((d / "s.json").string()); });
    EXPECT_NE(m.find("s.json (the session file): is a named pipe (FIFO)"), std::string::npos) << m;
    EXPECT_NE(messageOf([] {
                  app::readSession("/dev/zero");
              }).find("/dev/zero (the session file): is a device"),
              std::string::npos);
    EXPECT_NE(messageOf([&] { app::readSession(d.string()); }).find("is a folder"),
              std::string::npos);
    // A preset file likewise (Load Preset...).
    const std::string p = messageOf(
        [&] { app::applyPreset((d / "s.json").string(), app::Study{}, app::skinBonePreset()); });
    EXPECT_NE(p.find("s.json (the preset file): is a named pipe (FIFO)"), std::string::npos) << p;
    fs::remove_all(d);
}

// ---- The schema walked row by row: every setting through the CLI, a session and a preset.

using app::SettingRow;
using app::SettingType;
using app::SettingValue;

// A value of the row other than its default, within its ranges.
SettingValue otherValue(const SettingRow& r) {
    SettingValue v = app::defaultValue(r);
    switch (r.type) {
        case SettingType::Bool:
            v.on = !v.on;
            return v;
        case SettingType::Enum:
            v.index = int((std::size_t(v.index) + 1) % r.names.size());
            return v;
        case SettingType::Text:
            v.text = "another-" + v.text;
            return v;
        case SettingType::WholeList:
            v.numbers = {4, 9};
            return v;
        case SettingType::Color:
            v.numbers = {0.5, 0.25, 1};
            return v;
        default:
            break;
    }
    if (v.none ||
        v.numbers.empty()) {  // none by default: some numbers, each minimum below its maximum
        v.none = false;
        v.numbers.clear();
        for (std::size_t i = 0; i < r.count; ++i)
            v.numbers.push_back(i % 2 ? 12.5 : -7.25);
        return v;
    }
    for (std::size_t i = 0; i < v.numbers.size(); ++i) {
        const app::SettingRange& range = app::settingRange(r.part(i));
        const double up = v.numbers[i] + 1;
        v.numbers[i] = up <= range.max ? up : v.numbers[i] - 1;
        if (!range.whole && up > range.max)
            v.numbers[i] = 0.5 * (range.min + range.max);
    }
    return v;
}

// The command line that gives the row (and the other rows of its option) these values.
std::vector<std::string> optionArgs(const SettingRow& r, const SettingValue& v) {
    if (r.type == SettingType::Bool)
        return {std::string(r.option)};
    std::string text;
    for (const SettingRow* p : app::rowsOfOption(r.option))
        text +=
            (text.empty() ? "" : ",") + app::formatValue(*p, p == &r ? v : app::defaultValue(*p));
    return {std::string(r.option), text};
}

app::Session sessionOf(const app::CliOptions& o) {
    app::Session s;
    s.study = o.study;
    s.view = o.view;
    s.width = o.width;
    s.height = o.height;
    if (o.hotspotLps) {
        s.view.hasFocusPoint = true;
        s.view.focusPoint = *o.hotspotLps;
    }
    return s;
}

unsigned stagesOfRow(const SettingRow& r) {
    unsigned stages = render::kStageNone;
    for (render::ViewField f : r.fields)
        stages |= render::stagesOf(f);
    return stages;
}

std::string messageOfSession(const nlohmann::json& j) {
    return messageOf([&] { app::sessionFromJson(j, "walk.json"); });
}

TEST(Schema, EverySettingRoundTripsThroughTheCliASessionAndAPreset) {
    const fs::path d =
        fs::temp_directory_path() / ("clearview-schema-" + std::to_string(::getpid()));
    fs::create_directories(d);
    int walked = 0;
    for (const SettingRow& r : app::settingsSchema()) {
        if (r.key.empty() || r.type == SettingType::Custom)
            continue;
        SCOPED_TRACE(std::string(r.key));
        ++walked;
        const SettingValue v = otherValue(r);
        ASSERT_NE(v, app::defaultValue(r)) << "the walk needs a value that is not the default";
        app::Session changed;
        r.set(changed, v);
        EXPECT_EQ(r.get(changed), v) << "set then get";

        // A session: written, read back.
        const app::Session back = app::sessionFromJson(
            nlohmann::json::parse(app::sessionToJson(changed).dump()), "walk.json");
        EXPECT_EQ(r.get(back), v) << app::formatValue(r, r.get(back));

        // The command line.
        if (!r.option.empty()) {
            std::vector<std::string> a = optionArgs(r, v);
            a.insert(a.end(), {"--out", "x.png"});
            const app::CliOptions o = app::parseCommandLine(a);
            EXPECT_EQ(r.get(sessionOf(o)), v) << a[0] << " " << (a.size() > 3 ? a[1] : "");
        }

        // A preset: saved from the view, applied onto a fresh one.
        if (r.preset != app::PresetUse::No) {
            const std::string path = (d / "walk.json").string();
            app::savePreset(path, "walk", changed.view, true);
            app::Session applied;
            applied.view = app::applyPreset(path, app::Study{}, app::skinBonePreset());
            EXPECT_EQ(r.get(applied), v) << "through a preset";
        }

        // Stages: the change invalidates exactly its fields' stages.
        if (!r.fields.empty())
            EXPECT_EQ(render::invalidatedStages(app::Session{}.view, changed.view), stagesOfRow(r));
        else
            EXPECT_EQ(render::invalidatedStages(app::Session{}.view, changed.view),
                      render::kStageNone);
    }
    EXPECT_GE(walked, 28);
    fs::remove_all(d);
}

TEST(Schema, EveryLayerSettingRoundTripsThroughASessionAndAPreset) {
    const fs::path d =
        fs::temp_directory_path() / ("clearview-schema-layers-" + std::to_string(::getpid()));
    fs::create_directories(d);
    for (const SettingRow& r : app::layerSchema()) {
        SCOPED_TRACE(std::string(r.key));
        const SettingValue v = otherValue(r);
        ASSERT_NE(v, app::defaultValue(r));
        app::Session changed;
        r.setLayer(changed.view.layers[0], v);
        const app::Session back = app::sessionFromJson(
            nlohmann::json::parse(app::sessionToJson(changed).dump()), "walk.json");
        EXPECT_EQ(r.getLayer(back.view.layers[0]), v);
        app::savePreset((d / "walk.json").string(), "walk", changed.view, true);
        const render::ViewSettings applied =
            app::applyPreset((d / "walk.json").string(), app::Study{}, app::skinBonePreset());
        EXPECT_EQ(r.getLayer(applied.layers.at(0)), v) << "through a preset";
        EXPECT_EQ(render::invalidatedStages(app::Session{}.view, changed.view), stagesOfRow(r));
    }
    fs::remove_all(d);
}

TEST(Schema, OutOfRangeValuesAndUnknownNamesAreRefusedByNameEverywhere) {
    int refused = 0;
    for (const SettingRow& r : app::settingsSchema()) {
        if (r.key.empty() || r.type == SettingType::Custom || r.type == SettingType::Bool)
            continue;
        SCOPED_TRACE(std::string(r.key));
        // The values to try: each number past its maximum and below its minimum, or a name no
        // table has.
        std::vector<SettingValue> bad;
        const SettingValue good = otherValue(r);
        if (r.type == SettingType::Enum) {
            SettingValue v = good;
            v.index = int(r.names.size());
            bad.push_back(v);
        } else {
            for (std::size_t i = 0; i < good.numbers.size(); ++i) {
                const app::SettingRange& range = app::settingRange(r.part(i));
                for (double x : {range.max + 1, range.min - 1, range.max * 10 + 1e6}) {
                    SettingValue v = good;
                    v.numbers[i] = x;
                    bad.push_back(v);
                }
            }
        }
        for (const SettingValue& v : bad) {
            ++refused;
            app::Session s;
            // The session file: the bad value written in place of a good one.
            r.set(s, good);
            nlohmann::json j = nlohmann::json::parse(app::sessionToJson(s).dump());
            nlohmann::json& at = r.section().empty()
                                     ? j[std::string(r.key)]
                                     : j[std::string(r.section())][std::string(r.name())];
            if (r.type == SettingType::Enum) {
                at = "no-such-name";
            } else if (r.type == SettingType::Number || r.type == SettingType::Whole ||
                       r.type == SettingType::NumberOrOff) {
                at = v.numbers[0];
            } else {
                for (std::size_t i = 0; i < v.numbers.size(); ++i)
                    at[i] = v.numbers[i];
            }
            const std::string m = messageOfSession(j);
            EXPECT_EQ(m.rfind("walk.json: \"" + std::string(r.key) + "\"", 0), 0u) << m;
            EXPECT_TRUE(m.find("out of range") != std::string::npos ||
                        m.find("unknown value") != std::string::npos)
                << m;
            // The command line.
            if (r.option.empty())
                continue;
            std::vector<std::string> a;
            if (r.type == SettingType::Enum) {
                a = {std::string(r.option), "no-such-name"};
            } else {
                std::string text;
                for (const SettingRow* p : app::rowsOfOption(r.option)) {
                    SettingValue pv = p == &r ? v : app::defaultValue(*p);
                    if (pv.none)
                        pv = otherValue(*p);
                    std::string t;
                    for (std::size_t i = 0; i < pv.numbers.size(); ++i)
                        t +=
                            (i ? std::string(1, p->separator) : "") + std::to_string(pv.numbers[i]);
                    text += (text.empty() ? "" : ",") + t;
                }
                a = {std::string(r.option), text};
            }
            a.insert(a.end(), {"--out", "x.png"});
            std::string cli;
            try {
                app::parseCommandLine(a);
            } catch (const UsageError& e) {
                cli = e.what();
            }
            EXPECT_EQ(cli.rfind(std::string(r.option) + ": ", 0), 0u) << a[1] << ": " << cli;
        }
    }
    EXPECT_GT(refused, 60);
}

TEST(Schema, UnknownKeysAreRefusedNamingTheKeyAndTheFile) {
    const fs::path d =
        fs::temp_directory_path() / ("clearview-schema-keys-" + std::to_string(::getpid()));
    fs::create_directories(d);
    const std::pair<const char*, const char*> cases[] = {
        {R"({"version": 1, "bordr": 0.5})", "unknown key \"bordr\""},
        {R"({"version": 1, "camera": {"zom": 2}})", "unknown key \"camera.zom\""},
        {R"({"version": 1, "slices": {"windw": 400}})", "unknown key \"slices.windw\""},
        {R"({"version": 1, "layers": [{"shadr": "skin"}]})", "unknown key \"layers[].shadr\""},
        {R"({"version": 1, "clip_planes": [{"point": [0, 0, 0], "normal": [0, 0, 1], "d": 1}]})",
         "unknown key \"clip_planes.d\""},
        {R"({"version": 1, "input": {"dicom_dir": "/x"}})", "unknown key \"input.dicom_dir\""},
    };
    for (const auto& [text, says] : cases) {
        std::ofstream(d / "s.json") << text;
        const std::string path = (d / "s.json").string();
        const std::string m = messageOf([&] { app::readSession(path); });
        EXPECT_EQ(m.rfind(path + ": ", 0), 0u) << m;
        EXPECT_NE(m.find(says), std::string::npos) << m;
        const std::string p =
            messageOf([&] { app::applyPreset(path, app::Study{}, app::skinBonePreset()); });
        EXPECT_EQ(p.rfind(path + ": ", 0), 0u) << p;
        EXPECT_NE(p.find(says), std::string::npos) << p;
    }
    fs::remove_all(d);
}

TEST(Schema, EveryKeyASessionWritesIsOneTheReaderKnows) {
    const nlohmann::ordered_json j = app::sessionToJson(app::Session{});
    for (auto it = j.begin(); it != j.end(); ++it) {
        if (it->is_object()) {
            for (auto in = it->begin(); in != it->end(); ++in)
                if (it.key() != "input") {
                    EXPECT_NE(app::findSettingByKey(it.key() + "." + in.key()), nullptr)
                        << in.key();
                }
        } else {
            EXPECT_NE(app::findSettingByKey(it.key()), nullptr) << it.key();
        }
    }
    for (const auto& layer : j.at("layers"))
        for (auto it = layer.begin(); it != layer.end(); ++it)
            EXPECT_NE(app::findSettingByKey("layers[]." + it.key()), nullptr) << it.key();
}

TEST(Schema, EveryViewFieldHasItsStageAndARow) {
    const auto fields = render::viewFields();
    for (std::size_t i = 0; i < fields.size(); ++i) {
        EXPECT_EQ(std::size_t(fields[i].field), i) << fields[i].name;
        EXPECT_NO_THROW(render::stagesOf(fields[i].field));
        bool named = false;
        for (const auto rows : {app::settingsSchema(), app::layerSchema()})
            for (const SettingRow& r : rows)
                named |=
                    std::find(r.fields.begin(), r.fields.end(), fields[i].field) != r.fields.end();
        EXPECT_TRUE(named) << fields[i].name << ": no row of the settings schema changes it";
    }
    // The one rule beyond the rows: with the cut at the hotspot, moving it re-extracts.
    render::ViewSettings a = app::skinBonePreset(), b = a;
    a.clipAtHotspot = b.clipAtHotspot = true;
    b.hasFocusPoint = true;
    EXPECT_EQ(render::invalidatedStages(a, b), render::kStageAll);
}

TEST(Schema, OneNameTablePerEnum) {
    EXPECT_EQ(render::namesInWords<render::DebugView>(),
              "off, positions, normals, curvature or importance");
    EXPECT_EQ(render::namesInWords<render::HotspotShape>(), "sphere or lens");
    for (std::size_t i = 0; i < render::enumNames<render::DebugView>().size(); ++i) {
        render::DebugView d{};
        ASSERT_TRUE(render::parseEnum(render::enumNames<render::DebugView>()[i], d));
        EXPECT_EQ(std::size_t(d), i);
        EXPECT_EQ(render::toString(d), render::enumNames<render::DebugView>()[i]);
    }
    render::LayerSource src{};
    EXPECT_FALSE(render::parseEnum("Iso", src)) << "names are exact";
    // The CLI, sessions and the schema's rows name the same tables.
    EXPECT_EQ(app::findSettingByKey("debug_view")->names.data(),
              render::enumNames<render::DebugView>().data());
    EXPECT_EQ(app::findSettingByOption("--view")->names.data(),
              render::enumNames<render::ViewDirection>().data());
}

TEST(Schema, HelpListsEverySettingOptionWithItsRange) {
    const std::string& help = app::usageText();
    for (const SettingRow& r : app::settingsSchema())
        if (!r.option.empty()) {
            EXPECT_NE(help.find("  " + std::string(r.option)), std::string::npos) << r.option;
        }
    EXPECT_NE(help.find("--border B"), std::string::npos);
    EXPECT_NE(help.find("(0 to 1; default 0.4)"), std::string::npos) << help;
    EXPECT_NE(help.find("--debug-view off|positions|normals|curvature|importance"),
              std::string::npos);
    EXPECT_NE(
        help.find("Exit:    0 success, 2 bad usage, 3 bad input or output, 4 graphics failure."),
        std::string::npos);
}

TEST(Schema, TheWindowsZoomLimitsAreOneRangeWithinTheRows) {
    const app::SettingRange& zoom = app::settingRange(app::Setting::Zoom);
    EXPECT_LE(zoom.min, app::kZoomMin);
    EXPECT_GE(zoom.max, app::kZoomMax);
    EXPECT_EQ(app::findSettingByKey("camera.zoom")->panel.min, app::kZoomMin);
    EXPECT_EQ(&app::settingRow(app::Setting::Zoom), app::findSettingByKey("camera.zoom"));
    EXPECT_EQ(app::settingRow(app::Setting::RadiusMm).label, "Radius");
    EXPECT_EQ(app::settingRow(app::Setting::LightElevationDeg).key, "light_deg");
    EXPECT_EQ(app::zoomedBy(1, 1e9), app::kZoomMax);
    EXPECT_EQ(app::zoomedBy(1, 1e-9), app::kZoomMin);
    EXPECT_DOUBLE_EQ(app::zoomedBy(2, 1.25), 2.5);
    // Every panel's reach lies within its row's range.
    for (const SettingRow& r : app::settingsSchema())
        if (r.panel.max > r.panel.min) {
            EXPECT_TRUE(app::inRange(r.part(0), r.panel.min)) << r.key;
            EXPECT_TRUE(app::inRange(r.part(0), r.panel.max)) << r.key;
        }
}

// ---- Versions.

fs::path sessionsDir() {
    return fs::path(CLEARVIEW_TEST_DATA) / "sessions";
}

TEST(SessionVersion, AVersionTwoElevationKeepsItsView) {
    // Version 2 files turned the camera below the patient for a positive elevation; version 3
    // raises it. An old file keeps its picture: its elevation is negated on reading, and the
    // camera it gives looks down on the patient for the old negative value.
    app::Session written;
    written.view.camera.elevationDeg = -25;
    nlohmann::json file = nlohmann::json::parse(app::sessionToJson(written).dump());
    file["version"] = 2;
    const app::Session read = app::sessionFromJson(file, "v2.json");
    EXPECT_EQ(read.view.camera.elevationDeg, 25);
    Grid g;
    g.dims = {64, 64, 64};
    g.spacing = {1, 1, 1};
    EXPECT_LT(render::makeCamera(read.view.camera, g, 400, 300).forward.z, -0.4)
        << "the camera looks down (towards inferior)";
    file["version"] = app::Session::kVersion;
    EXPECT_EQ(app::sessionFromJson(file, "v3.json").view.camera.elevationDeg, -25);
}

TEST(SessionVersion, AVersionOneFileAsWrittenBeforeTheSchemaStillOpens) {
    // Written by the session writer as it stood before the schema (commit 4a7dcef).
    const app::Session s = app::readSession((sessionsDir() / "session-v1.json").string());
    EXPECT_EQ(s.study.dicomFolder, "/data/ct");
    EXPECT_TRUE(s.study.removeTable);
    EXPECT_EQ(s.width, 1024);
    EXPECT_EQ(s.sliceWindow, 1500);
    const render::ViewSettings& v = s.view;
    ASSERT_EQ(v.layers.size(), 3u);
    EXPECT_EQ(v.layers[1].segments, (std::vector<int>{3, 5}));
    EXPECT_EQ(v.layers[1].shader, render::SurfaceShader::Gooch);
    EXPECT_FALSE(v.layers[1].visible);
    EXPECT_FLOAT_EQ(v.layers[1].color[2], 0.3f);
    EXPECT_EQ(v.camera.view, render::ViewDirection::Left);
    EXPECT_EQ(v.camera.panUpMm, -6);
    EXPECT_EQ(v.camera.elevationDeg, 3) << "-3 lowered the camera then: the same view now";
    EXPECT_EQ(v.focusPoint.z, 700.125);
    EXPECT_EQ(v.hotspotShape, render::HotspotShape::Lens);
    EXPECT_EQ(v.focusDepthMm, 25);
    EXPECT_EQ(v.maxProximityMm, 55);
    EXPECT_EQ(v.cutLevel, -600);
    EXPECT_EQ(v.lightElevationDeg, -10);
    EXPECT_EQ(v.debugView, render::DebugView::Curvature);
    EXPECT_EQ(v.debugLayer, 2);
    EXPECT_FALSE(v.smoothThickSlices);
    ASSERT_TRUE(v.cropLps);
    EXPECT_EQ(v.cropLps->max.y, 90.5);
    // And this program writes it back the same, key for key, as the current version (the
    // elevation's sign turned).
    std::ifstream in(sessionsDir() / "session-v1.json");
    nlohmann::json file = nlohmann::json::parse(in);
    file["version"] = app::Session::kVersion;
    file["camera"]["elevation_deg"] = 3.0;
    // Keys of later versions, at what a version-1 file means: no segment styles, opaque layers.
    file["input"]["segments"] = nlohmann::json::array();
    file["input"]["fill_gaps"] = false;  // 5: stretches without slices stay no data
    for (nlohmann::json& layer : file["layers"])
        layer["opacity"] = 1.0;
    file["target_fps"] = 15.0;  // the window's frame rate while moving
    // The inner context came later, off: the picture such a file showed.
    file["inner_context"] = "off";
    file["inner_context_opacity"] = 0.4;
    file["inner_context_window"] = {1600.0, -300.0};
    EXPECT_EQ(nlohmann::json::parse(app::sessionToJson(s).dump()), file);
}

TEST(SessionVersion, AVersionOneFileFromBeforeLaterSettingsOpensAsItWasSaved) {
    // The first release wrote no light_deg, focus_depth_mm or smooth_thick_slices: it lit from
    // the camera, put the hotspot on the focus hit itself and shaded thick slices from the CT's
    // own normals. Such a file opens so; the same file as version 2 takes today's defaults.
    std::ifstream in(sessionsDir() / "session-v1.json");
    nlohmann::json old = nlohmann::json::parse(in);
    for (const char* key : {"light_deg", "focus_depth_mm", "smooth_thick_slices"})
        old.erase(key);
    const render::ViewSettings migrated = app::sessionFromJson(old, "old.json").view;
    EXPECT_EQ(migrated.lightAzimuthDeg, 0);
    EXPECT_EQ(migrated.lightElevationDeg, 0);
    EXPECT_FALSE(migrated.focusDepthMm) << "the paper's rule";
    EXPECT_FALSE(migrated.smoothThickSlices);
    EXPECT_EQ(migrated.radiusMm,
              app::readSession((sessionsDir() / "session-v1.json").string()).view.radiusMm)
        << "the rest as written";
    old["version"] = 2;
    const render::ViewSettings current = app::sessionFromJson(old, "new.json").view;
    const render::ViewSettings defaults;
    EXPECT_EQ(current.lightAzimuthDeg, defaults.lightAzimuthDeg);
    EXPECT_EQ(current.lightElevationDeg, defaults.lightElevationDeg);
    EXPECT_EQ(current.focusDepthMm, defaults.focusDepthMm);
    EXPECT_EQ(current.smoothThickSlices, defaults.smoothThickSlices);
}

TEST(SessionVersion, ANewerOrAMissingVersionIsRefusedSayingSo) {
    const std::string newer =
        messageOfSession(nlohmann::json{{"version", app::Session::kVersion + 1}});
    EXPECT_NE(
        newer.find("walk.json: written by a newer ClearView (session version " +
                   std::to_string(app::Session::kVersion + 1) + "); this one reads versions 1 to " +
                   std::to_string(app::Session::kVersion)),
        std::string::npos)
        << newer;
    const std::string future = messageOfSession(
        nlohmann::json{{"version", app::Session::kVersion + 1}, {"a_setting_of_the_future", 1}});
    EXPECT_NE(future.find("written by a newer ClearView"), std::string::npos) << future;
    EXPECT_NE(messageOfSession(nlohmann::json::object()).find("walk.json: no \"version\""),
              std::string::npos);
    EXPECT_NE(messageOfSession(nlohmann::json{{"version", 0}}).find("is no session version"),
              std::string::npos);
    EXPECT_NE(
        messageOfSession(nlohmann::json{{"version", "1"}}).find("\"version\" must be a number"),
        std::string::npos);
}

}  // namespace
}  // namespace clearview
