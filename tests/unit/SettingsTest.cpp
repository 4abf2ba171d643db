// The settings struct, which stage each change invalidates, the CLI's parsing into it, and the
// one range table the CLI, sessions and presets share (whatever is saved can be reopened).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "app/cli/CliOptions.h"
#include "app/common/Presets.h"
#include "app/common/Session.h"
#include "app/common/SettingsRanges.h"
#include "io/data/Error.h"
#include "render/Stages.h"
#include "../support/Messages.h"

#include <nlohmann/json.hpp>

namespace cv {
namespace {

using render::ViewSettings;
namespace fs = std::filesystem;
using test::messageOf;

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
    const app::Session back = app::sessionFromJson(nlohmann::json::parse(app::sessionToJson(s).dump()), "test");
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

// ---- One range per setting (app/common/SettingsRanges.h), shared by the CLI, sessions and presets.


TEST(SettingsRanges, EveryDefaultLiesInItsRange) {
    const auto& table = app::settingRanges();
    for (std::size_t i = 0; i < table.size(); ++i) {
        const app::SettingRange& r = table[i];
        EXPECT_EQ(std::size_t(r.setting), i) << "the table follows the enum";
        EXPECT_LE(r.min, r.max) << r.key;
        EXPECT_TRUE(app::inRange(r.setting, r.defaultValue)) << r.key << " default " << r.defaultValue;
        EXPECT_FALSE(r.key.empty() && r.option.empty()) << "named somewhere";
    }
    EXPECT_FALSE(app::inRange(app::Setting::Border, std::nan("")));
    EXPECT_FALSE(app::inRange(app::Setting::DebugLayer, 1.5)) << "whole numbers only";
    EXPECT_EQ(app::allowedRange(app::Setting::Border), "values from 0 to 1");
    EXPECT_EQ(app::allowedRange(app::Setting::DebugLayer), "whole numbers from 0 to 15");
    EXPECT_EQ(app::formatNumber(1e300), "1e+300");
    EXPECT_EQ(app::formatNumber(-5), "-5");
}

TEST(SettingsRanges, TheCliRefusesOutOfRangeValuesNamingTheOptionAndTheRange) {
    const std::pair<std::vector<std::string>, const char*> cases[] = {
        {args({"--context-weight", "-5"}), "--context-weight: -5 is out of range; allowed are values from 0 to"},
        {args({"--border", "-3"}), "--border: -3 is out of range; allowed are values from 0 to 1"},
        {args({"--border", "7"}), "--border: 7 is out of range"},
        {args({"--radius", "1e308"}), "--radius: 1e+308 is out of range; allowed are values from 0.001 to 1000000 mm"},
        {args({"--radius", "0"}), "--radius: 0 is out of range"},
        {args({"--zoom", "1e-9"}), "--zoom: 1e-09 is out of range; allowed are values from 0.001 to 1000"},
        {args({"--rotate", "1e300,0"}), "--rotate: 1e+300 is out of range"},
        {args({"--rotate", "0,-1e300"}), "--rotate: -1e+300 is out of range"},
        {args({"--context", "iso:1e30"}), "iso:1e30: 1e+30 is out of range; allowed are values from -32768 to 32767 HU"},
        {args({"--debug-layer", "99"}), "--debug-layer: 99 is out of range; allowed are whole numbers from 0 to 15"},
        {args({"--debug-layer", "1.5"}), "--debug-layer: 1.5 is out of range"},
        {args({"--ambient", "5"}), "--ambient: 5 is out of range; allowed are values from 0 to 1"},
        {args({"--step", "0.001"}), "--step: 0.001 is out of range"},
        {args({"--distance-scale", "-1"}), "--distance-scale: -1 is out of range"},
        {args({"--frames", "1e300"}), "--frames: 1e+300 is out of range"},
        {args({"--hotspot-frames", "-2"}), "--hotspot-frames: -2 is out of range"},
        {args({"--hotspot-lps", "0,1e300,0"}), "--hotspot-lps: 1e+300 is out of range"},
        {args({"--light-offset", "1e20,0,0"}), "--light-offset: 1e+20 is out of range"},
        {args({"--size", "100000x10"}), "--size: expected WxH in whole pixels"},
        {args({"--hotspot", "1e300,5"}), "--hotspot: pixel (1e+300, 5) lies outside the 800x600 image (x from 0 to 799"},
        {args({"--hotspot", "-3,5"}), "--hotspot: pixel (-3, 5) lies outside"},
        {args({"--hotspot", "100,50", "--size", "64x48"}), "--hotspot: pixel (100, 50) lies outside the 64x48 image"},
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
    EXPECT_NO_THROW(app::parseCommandLine(args({"--context-weight", "0", "--border", "1", "--radius", "1000000",
                                                "--zoom", "0.001", "--rotate", "-1000000,1000000", "--debug-layer",
                                                "15", "--ambient", "0", "--step", "0.01", "--hotspot", "799,599",
                                                "--out", "x.png"})));
}

TEST(SettingsRanges, TheSessionReaderRefusesTheSameValuesNamingTheKey) {
    const std::pair<const char*, const char*> cases[] = {
        {R"({"version": 1, "context_weight": -5})", "\"context_weight\" = -5 is out of range; allowed are values from 0"},
        {R"({"version": 1, "border": -3})", "\"border\" = -3 is out of range"},
        {R"({"version": 1, "border": 7})", "\"border\" = 7 is out of range"},
        {R"({"version": 1, "radius_mm": 1e308})", "\"radius_mm\" = 1e+308 is out of range"},
        {R"({"version": 1, "camera": {"zoom": 1e-9}})", "\"camera.zoom\" = 1e-09 is out of range"},
        {R"({"version": 1, "camera": {"azimuth_deg": 1e300}})", "\"camera.azimuth_deg\" = 1e+300 is out of range"},
        {R"({"version": 1, "layers": [{"iso_hu": 1e30}]})", "\"layers[].iso_hu\" = 1e+30 is out of range"},
        {R"({"version": 1, "debug_layer": 99})", "\"debug_layer\" = 99 is out of range"},
        {R"({"version": 1, "ambient": 5})", "\"ambient\" = 5 is out of range"},
        {R"({"version": 1, "hotspot_lps": [0, 1e300, 0]})", "\"hotspot_lps\" = 1e+300 is out of range"},
        {R"({"version": 1, "size": [100000, 10]})", "\"size\" = 100000 is out of range"},
        {R"({"version": 1, "camera": "front"})", "\"camera\" must be an object of settings {...}, not the text \"front\""},
        {R"({"version": 1, "slices": [400, 40]})", "\"slices\" must be an object"},
        {R"({"version": 1, "radius_mm": "wide"})", "\"radius_mm\" must be a number, not the text \"wide\""},
        {R"({"version": 1, "transparent": "yes"})", "\"transparent\" must be true or false"},
        {R"({"version": 1, "layers": [{"visible": 1}]})", "\"layers[].visible\" must be true or false"},
        {R"({"version": 1, "layers": [{"shader": 3}]})", "\"layers[].shader\" must be text"},
        {R"({"version": 1, "layers": {"role": "focus"}})", "\"layers\" is a list of layers"},
        {R"({"version": 1, "radius": 30})", "unknown key \"radius\""},
        {R"({"version": 1, "camera": {"fov": 30}})", "unknown key \"camera.fov\""},
        {R"({"version": 1, "input": {"dicom": "/x", "patient": "DOE"}})", "unknown key \"input.patient\""},
        {R"({"version": 1, "layers": [{"role": "focus", "opacity": 0.5}]})", "unknown key \"layers[].opacity\""},
        {R"({"version": 1, "slices": {"window": 400, "gamma": 2}})", "unknown key \"slices.gamma\""},
        {R"({"version": 1, "background": [0, 2, 0]})", "\"background\" = 2 is out of range"},
        {R"({"version": 1, "focus_depth_mm": "deep"})", "\"focus_depth_mm\" must be a number (mm) or \"off\""},
    };
    for (const auto& [text, says] : cases) {
        const std::string m = messageOf([&] {
            try {
                app::sessionFromJson(nlohmann::json::parse(text), "s.json");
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
TEST(SettingsRanges, EverySessionTheCliCanWriteReadsBack) {
    const std::vector<std::vector<std::string>> runs = {
        args({"--context-weight", "0", "--border", "1", "--radius", "1000000", "--zoom", "0.001", "--rotate",
              "-1000000,1000000", "--debug-layer", "15", "--ambient", "1", "--step", "4", "--distance-scale",
              "0.001", "--size", "65536x1", "--hotspot-lps", "-1000000,1000000,0", "--light-offset",
              "1000000,-1000000,0", "--context", "iso:-32768,color=#000000", "--focus", "iso:32767,color=#ffffff"}),
        args({"--context-weight", "1000000", "--border", "0", "--radius", "0.001", "--zoom", "1000", "--ambient", "0",
              "--step", "0.01", "--distance-scale", "1000000", "--size", "1x65536", "--debug-view", "normals",
              "--importance", "view-distance", "--transparent", "--no-skip"}),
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
        ASSERT_NO_THROW(back = app::sessionFromJson(nlohmann::json::parse(app::sessionToJson(s).dump()), "saved.json"))
            << a[1];
        EXPECT_EQ(render::invalidatedStages(back.view, s.view), render::kStageNone);
        EXPECT_EQ(back.view.layers, s.view.layers);
        EXPECT_EQ(back.width, s.width);
        EXPECT_EQ(back.height, s.height);
    }
}

TEST(SettingsRanges, PresetsKeepTheirOwnKeysAndShareTheRanges) {
    const app::Study none;
    // The bundled presets load (the segment ones then ask for a label map, not about their keys).
    EXPECT_NO_THROW(app::applyPreset("skin-bone", none, render::skinBonePreset()));
    for (const char* id : {"organs", "vessels"}) {
        const std::string m = messageOf([&] { app::applyPreset(id, none, render::skinBonePreset()); });
        EXPECT_NE(m.find("no label map"), std::string::npos) << id << ": " << m;
    }
    const fs::path d = fs::temp_directory_path() / ("clearview-presets-" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::ofstream(d / "weight.json") << R"({"version": 1, "name": "mine", "context_weight": -5})";
    std::ofstream(d / "typo.json") << R"({"version": 1, "name": "mine", "focus_segment": ["liver"]})";
    EXPECT_NE(messageOf([&] { app::applyPreset((d / "weight.json").string(), none, render::skinBonePreset()); })
                  .find("\"context_weight\" = -5 is out of range"),
              std::string::npos);
    EXPECT_NE(messageOf([&] { app::applyPreset((d / "typo.json").string(), none, render::skinBonePreset()); })
                  .find("unknown key \"focus_segment\""),
              std::string::npos);
    // What Save View as Preset writes, Load Preset reads.
    render::ViewSettings v = render::skinBonePreset();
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
    const render::ViewSettings back = app::applyPreset((d / "saved.json").string(), none, render::skinBonePreset());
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
    render::ViewSettings cropped = render::skinBonePreset();
    cropped.cropLps = v.cropLps;
    EXPECT_EQ(app::applyPreset("skin-bone", none, cropped).cropLps, v.cropLps);
    fs::remove_all(d);
}

TEST(Session, AFifoOrADeviceIsRefusedAtOnce) {
    const fs::path d = fs::temp_directory_path() / ("clearview-session-fifo-" + std::to_string(::getpid()));
    fs::create_directories(d);
    ASSERT_EQ(::mkfifo((d / "s.json").c_str(), 0600), 0);
    // Nothing writes to the pipe: a blocking open would wait for ever.
    const std::string m = messageOf([&] { app::readSession((d / "s.json").string()); });
    EXPECT_NE(m.find("s.json (the session file): is a named pipe (FIFO)"), std::string::npos) << m;
    EXPECT_NE(messageOf([] { app::readSession("/dev/zero"); }).find("/dev/zero (the session file): is a device"),
              std::string::npos);
    EXPECT_NE(messageOf([&] { app::readSession(d.string()); }).find("is a folder"), std::string::npos);
    // A preset file likewise (Load Preset...).
    const std::string p = messageOf([&] { app::applyPreset((d / "s.json").string(), app::Study{}, render::skinBonePreset()); });
    EXPECT_NE(p.find("s.json (the preset file): is a named pipe (FIFO)"), std::string::npos) << p;
    fs::remove_all(d);
}

}  // namespace
}  // namespace cv
