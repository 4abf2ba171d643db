// clearview-render run as a user runs it: exit statuses, messages, outputs (docs/CLI.md).
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include "app/common/PngFile.h"
#include "app/common/Session.h"
#include "render/Camera.h"
#include "support/DicomChecks.h"
#include "support/ImageCompare.h"
#include "support/RunCli.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

using test::runCli;
using Result = test::CliResult;

fs::path scratch(const std::string& name) {
    return test::freshOutputPath("cli-scratch", name);
}

TEST(Cli, MissingPathExits3AndWritesNothing) {
    const fs::path out = scratch("missing.png");
    const Result r = runCli({"--dicom", "/no/such/folder", "--out", out.string()});
    EXPECT_EQ(r.status, 3);
    EXPECT_NE(r.err.find("/no/such/folder"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, BadUsageExits2) {
    EXPECT_EQ(runCli({"--frobnicate"}).status, 2);
    EXPECT_EQ(runCli({"--size", "huge", "--out", "x.png"}).status, 2);
    const Result r = runCli({"--context", "blob:1", "--out", "x.png"});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("blob:1"), std::string::npos);
    EXPECT_EQ(runCli({"--context", "volume,tf=rainbow", "--out", "x.png"}).status, 2);
}

TEST(Cli, SegmentLayersNeedLabelsAndKnownNames) {
    const Result none =
        runCli({"--focus", "segment:liver", "--out", scratch("nolabels.png").string()});
    EXPECT_EQ(none.status, 3);
    EXPECT_NE(none.err.find("label map"), std::string::npos) << none.err;
    const Result unknown = runCli({"--sample", "abdomen", "--focus", "segment:unicorn", "--out",
                                   scratch("unknown.png").string()});
    EXPECT_EQ(unknown.status, 3);
    EXPECT_NE(unknown.err.find("unicorn"), std::string::npos);
    EXPECT_NE(unknown.err.find("liver"), std::string::npos) << "lists the names there are";
}

TEST(Cli, OrgansAsFocusShowTheirLabelColours) {
    const fs::path out = scratch("organs.png");
    const Result r =
        runCli({"--sample", "abdomen", "--focus", "segment:liver", "--focus", "segment:3", "--size",
                "200x150", "--measure", "70,30", "--out", out.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    // Two lone --focus layers keep the default context, the skin, in front of them.
    const json m = json::parse(r.out)["measures"][0];
    EXPECT_EQ(m["layers"][0]["spec"], "iso:-500");
    EXPECT_EQ(m["layers"][0]["role"], "context");
    EXPECT_EQ(m["layers"][1]["spec"], "segment:liver");
    EXPECT_EQ(m["layers"][2]["spec"], "segment:3");
    const render::RgbaImage img = app::readPng(out.string());
    int coloured = 0;  // organ pixels are saturated label colours, not the grey background
    for (int y = 0; y < 150; ++y)
        for (int x = 0; x < 200; ++x) {
            const uint8_t* p = img.at(x, y);
            coloured += std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) > 60;
        }
    EXPECT_GT(coloured, 500);
}

// opacity= in a layer spec: taken into the layer (the session says so, the pixels change) and
// refused outside 0..1.
TEST(Cli, LayerOpacityIsTakenAndChecked) {
    const fs::path opaque = scratch("liver-opaque.png"), half = scratch("liver-half.png"),
                   session = scratch("liver-half.json");
    ASSERT_EQ(runCli({"--sample", "abdomen", "--focus", "segment:liver", "--size", "160x120",
                      "--radius", "300", "--out", opaque.string()})
                  .status,
              0);
    const Result r =
        runCli({"--sample", "abdomen", "--focus", "segment:liver,opacity=0.3", "--size", "160x120",
                "--radius", "300", "--out", half.string(), "--save-session", session.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    const json saved = json::parse(std::ifstream(session));
    EXPECT_NEAR(saved["layers"].back()["opacity"].get<double>(), 0.3, 1e-6);
    EXPECT_GT(test::compareImages(app::readPng(opaque.string()), app::readPng(half.string()), 2)
                  .fractionOverTolerance,
              0.001);
    for (const char* bad : {"segment:liver,opacity=2", "segment:liver,opacity=-0.1",
                            "segment:liver,opacity=half", "segment:liver,opacity="}) {
        const Result refused = runCli({"--sample", "abdomen", "--focus", bad, "--out", "x.png"});
        EXPECT_EQ(refused.status, 2) << bad;
        EXPECT_NE(refused.err.find("opacity="), std::string::npos) << refused.err;
    }
}

TEST(Cli, VolumeAndMeshLayers) {
    REQUIRE_SHARED_DATA();
    const Result v = runCli({"--context", "volume,tf=ct-bone", "--focus", "iso:300", "--size",
                             "160x120", "--out", scratch("volume.png").string()});
    EXPECT_EQ(v.status, 0) << v.err;
    const Result m =
        runCli({"--volume", test::sharedData("volumes/tooth.nrrd"), "--context", "iso:100",
                "--focus", "mesh:" + test::sharedData("meshes/footbones.ply"), "--size", "160x120",
                "--out", scratch("mesh.png").string()});
    EXPECT_EQ(m.status, 0) << m.err;
    const Result bad =
        runCli({"--focus", "mesh:/no/such.ply", "--out", scratch("nomesh.png").string()});
    EXPECT_EQ(bad.status, 3);
    EXPECT_NE(bad.err.find("/no/such.ply"), std::string::npos);
}

TEST(Cli, ForeignFileExits3NamingIt) {
    const fs::path fake = scratch("fake.nii.gz");
    std::ofstream(fake) << "this is text, not a NIfTI volume\n";
    const Result r = runCli({"--volume", fake.string(), "--info"});
    EXPECT_EQ(r.status, 3);
    EXPECT_NE(r.err.find("fake.nii.gz"), std::string::npos) << r.err;
}

TEST(Cli, InfoOnTheBundledHead) {
    const Result r = runCli({"--info", "--probe-lps", "0,100,760", "--probe-lps", "0,0,0"});
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["dims"], json({512, 512, 28}));
    EXPECT_NEAR(j["spacing"][2].get<double>(), 5.0, 1e-6);
    EXPECT_EQ(j["direction"].size(), 9u);
    EXPECT_EQ(j["modality"], "CT");
    EXPECT_EQ(j["slices"], 28);
    EXPECT_EQ(j["min"], -1024);
    EXPECT_EQ(j["max"], 782);
    EXPECT_FALSE(j["series_uid"].get<std::string>().empty());
    EXPECT_FALSE(j["study_uid"].get<std::string>().empty());
    EXPECT_TRUE(j["warnings"].is_array());
    EXPECT_TRUE(j["probes"][0]["value"].is_number());
    EXPECT_TRUE(j["probes"][1]["value"].is_null());
    EXPECT_EQ(r.out.find("PatientName"), std::string::npos);
    EXPECT_NE(r.err.find("CT, 28 slices"), std::string::npos) << "says which series it took";
}

TEST(Cli, InfoListsLabelsWithNames) {
    const Result r = runCli({"--sample", "abdomen", "--info"});
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = json::parse(r.out);
    bool liver = false;
    for (const auto& l : j["labels"]) {
        EXPECT_GT(l["voxels"].get<long>(), 0);
        EXPECT_EQ(l["centroid_lps"].size(), 3u);
        liver |= l["name"] == "liver";
    }
    EXPECT_TRUE(liver);
}

TEST(Cli, RefusesToOverwriteWithoutForce) {
    const fs::path out = scratch("exists.png");
    std::ofstream(out) << "keep me";
    const Result r = runCli({"--out", out.string(), "--size", "64x48"});
    EXPECT_EQ(r.status, 3);
    EXPECT_NE(r.err.find("--force"), std::string::npos);
    std::ifstream f(out);
    std::string content;
    std::getline(f, content);
    EXPECT_EQ(content, "keep me");
    EXPECT_EQ(runCli({"--out", out.string(), "--size", "64x48", "--force"}).status, 0);
}

TEST(Cli, NeverWritesIntoTheInputFolder) {
    const std::string head = std::string(CLEARVIEW_SAMPLE_DIR) + "/head";
    const Result r = runCli({"--dicom", head, "--out", head + "/x.png"});
    EXPECT_EQ(r.status, 3);
    EXPECT_FALSE(fs::exists(head + "/x.png"));
}

// A volume beyond the memory budget is shown reduced, with a notice, at the same place: the head's
// silhouette in the reduced image covers the full-resolution one. --info still reports the volume
// as stored.
TEST(Cli, VolumeBeyondTheBudgetIsReducedWithANotice) {
    const fs::path full = scratch("budget-full.png"), reduced = scratch("budget-reduced.png");
    ASSERT_EQ(runCli({"--size", "400x300", "--out", full.string()}).status, 0);
    const Result r =
        runCli({"--size", "400x300", "--volume-budget", "2", "--out", reduced.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("notice: the volume (512x512x28 voxels"), std::string::npos) << r.err;
    // 14.7 MB into 2: a GPU with texture memory of its own takes 3x3 blocks (1.6 MB); one that
    // keeps textures in main memory (llvmpipe) holds the volume, its texture and the smoothed
    // copy of these thick slices, so 5x5 (0.57 MB, three times 1.7).
    const bool shared = r.err.find("share the budget") != std::string::npos;
    EXPECT_NE(r.err.find(shared ? "103x103x28" : "171x171x28"), std::string::npos) << r.err;
    const render::RgbaImage a = app::readPng(full.string()), b = app::readPng(reduced.string());
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    const auto bg = [](const render::RgbaImage& im, std::size_t p) {
        return im.pixels[4 * p] == im.pixels[0] && im.pixels[4 * p + 1] == im.pixels[1] &&
               im.pixels[4 * p + 2] == im.pixels[2];
    };
    std::size_t inA = 0, inBoth = 0, inEither = 0;
    for (std::size_t p = 0; p < a.pixels.size() / 4; ++p) {
        inA += !bg(a, p);
        inBoth += !bg(a, p) && !bg(b, p);
        inEither += !bg(a, p) || !bg(b, p);
    }
    ASSERT_GT(inA, 20000u) << "the head fills a good part of the image";
    EXPECT_GT(double(inBoth) / double(inEither), 0.97)
        << "the reduced head lies where the full one does";
    const json info = json::parse(runCli({"--info", "--volume-budget", "2"}).out);
    EXPECT_EQ(info["dims"][0], 512) << "--info reports the volume as stored";
    EXPECT_EQ(runCli({"--volume-budget", "0", "--out", scratch("budget-zero.png").string()}).status,
              2);
}

// The nearest distance from the skin to the liver (its signed distance field) can be no longer
// than the distance along the normal or along the view, where those exist, and it is found where
// they are not.
TEST(Cli, NearestFocusDistanceIsTheShortest) {
    std::vector<std::string> args = {"--sample",  "abdomen",
                                     "--context", "iso:-500,shader=skin",
                                     "--focus",   "segment:liver",
                                     "--size",    "800x600",
                                     "--out",     scratch("nearest.png").string()};
    for (int x = 200; x <= 600; x += 25)
        for (int y = 150; y <= 450; y += 25)
            args.insert(args.end(), {"--measure", std::to_string(x) + "," + std::to_string(y)});
    const Result r = runCli(args);
    ASSERT_EQ(r.status, 0) << r.err;
    int compared = 0, found = 0;
    const json report = json::parse(r.out);  // kept: a range-for over a temporary's member dangles
    for (const json& m : report["measures"]) {
        if (m["nearest_focus_mm"].is_null())
            continue;
        ++found;
        EXPECT_EQ(m["nearest_focus"], "liver");
        const double nearest = m["nearest_focus_mm"];
        EXPECT_GT(nearest, 0) << "the skin lies outside the liver";
        for (const char* along : {"normal_distance_mm", "view_distance_mm"})
            if (!m[along].is_null()) {
                ++compared;
                EXPECT_LE(nearest, m[along].get<double>() + 1.5) << along << " at " << m["pixel"];
            }
    }
    EXPECT_GT(compared, 0);
    EXPECT_GT(found, 50);
}

// Inside the hotspot the skin comes closest to the liver somewhere; no closer than the abdominal
// wall allows, and no farther than the skin point at the hotspot's own pixel.
TEST(Cli, ClosestFocusInsideTheHotspot) {
    const Result r =
        runCli({"--sample", "abdomen", "--context", "iso:-500,shader=skin", "--focus",
                "segment:liver", "--hotspot", "250,200", "--radius", "60", "--measure", "250,200",
                "--size", "800x600", "--out", scratch("closest.png").string()});
    ASSERT_EQ(r.status, 0) << r.err;
    const json report = json::parse(r.out);
    const json& closest = report["hotspot_closest"];
    ASSERT_FALSE(closest.is_null());
    EXPECT_EQ(closest["focus"], "liver");
    const double mm = closest["mm"], atPixel = report["measures"][0]["nearest_focus_mm"];
    EXPECT_GT(mm, 5)
        << "the lungs' walls behind the skin do not count: only the skin faces the air";
    EXPECT_LE(mm, atPixel + 1.0);
}

// Burnt-in annotations: the letters at the edges, the scale bar bottom left, the patient ID only
// with --annotate-patient; nothing else in the picture changes.
TEST(Cli, AnnotationsBurntIn) {
    const fs::path plain = scratch("ann-plain.png"), ann = scratch("ann.png"),
                   patient = scratch("ann-patient.png");
    ASSERT_EQ(runCli({"--size", "800x600", "--out", plain.string()}).status, 0);
    ASSERT_EQ(runCli({"--size", "800x600", "--annotate", "--out", ann.string()}).status, 0);
    ASSERT_EQ(runCli({"--size", "800x600", "--annotate-patient", "--out", patient.string()}).status,
              0);
    const render::RgbaImage a = app::readPng(plain.string()), b = app::readPng(ann.string()),
                            c = app::readPng(patient.string());
    auto white = [](const render::RgbaImage& im, int x0, int y0, int x1, int y1) {
        int n = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x)
                n += im.at(x, y)[0] == 255 && im.at(x, y)[1] == 255 && im.at(x, y)[2] == 255;
        return n;
    };
    // Where the annotations go: left and right middle, top and bottom centre, the bar bottom left.
    auto annotated = [](int x, int y) {
        return (x < 40 && std::abs(y - 300) < 30) || (x > 760 && std::abs(y - 300) < 30) ||
               (std::abs(x - 400) < 30 && (y < 40 || y > 560)) || (x < 260 && y > 540) ||
               (x < 200 && y < 40);
    };
    int changedOutside = 0;
    for (int y = 0; y < 600; ++y)
        for (int x = 0; x < 800; ++x)
            if (!annotated(x, y) && std::memcmp(a.at(x, y), b.at(x, y), 4) != 0)
                ++changedOutside;
    EXPECT_EQ(changedOutside, 0);
    EXPECT_GT(white(b, 0, 270, 40, 330), 10) << "R at the left of an anterior view";
    EXPECT_GT(white(b, 760, 270, 800, 330), 10) << "L at the right";
    EXPECT_GT(white(b, 370, 0, 430, 40), 10) << "S at the top";
    EXPECT_GT(white(b, 0, 540, 260, 600), 60) << "the scale bar and its label";
    EXPECT_EQ(white(b, 0, 0, 200, 40), 0) << "no patient ID unless asked";
    EXPECT_GT(white(c, 0, 0, 200, 40), 20) << "the patient ID when asked";
}

// The hotspot clears the skin around it and shows bone; pixels far outside the sphere are
// identical to the image with the hotspot placed far away.
TEST(Cli, HotspotClearsOnlyInsideTheSphere) {
    const fs::path withHotspot = scratch("hotspot.png"), farAway = scratch("far.png"),
                   boneOnly = scratch("bone.png");
    const std::string size = "400x300";
    ASSERT_EQ(runCli({"--size", size, "--hotspot", "200,150", "--radius", "40", "--out",
                      withHotspot.string()})
                  .status,
              0);
    ASSERT_EQ(runCli({"--size", size, "--hotspot-lps", "5000,5000,5000", "--radius", "40", "--out",
                      farAway.string()})
                  .status,
              0);
    ASSERT_EQ(runCli({"--size", size, "--focus", "iso:300,shader=bone", "--out", boneOnly.string()})
                  .status,
              0);
    const Result m =
        runCli({"--size", size, "--measure", "200,150", "--out", scratch("m.png").string()});
    ASSERT_EQ(m.status, 0) << m.err;
    const json measure = json::parse(m.out)["measures"][0];
    ASSERT_FALSE(measure["layers"][1]["hit_lps"].is_null());
    const Vec3 c{measure["layers"][1]["hit_lps"][0], measure["layers"][1]["hit_lps"][1],
                 measure["layers"][1]["hit_lps"][2]};

    const render::RgbaImage a = app::readPng(withHotspot.string()),
                            b = app::readPng(farAway.string()),
                            bone = app::readPng(boneOnly.string());
    // Where the sphere (40 mm about C) can appear on screen: project C, scale 40 mm at its depth.
    const json info = json::parse(runCli({"--info"}).out);
    Grid g;
    for (int i = 0; i < 3; ++i) {
        g.dims[i] = info["dims"][i];
        g.spacing[i] = info["spacing"][i];
        g.origin[i] = info["origin"][i];
    }
    const render::CameraFrame cam = render::makeCamera({}, g, 400, 300);
    const auto centre = cam.project(c, 400, 300);
    ASSERT_TRUE(centre.has_value());
    const double depth = dot(c - cam.eye, cam.forward) - 40;
    const double radiusPx = 40 / (depth * cam.tanHalfY) * 150 * 1.05 + 2;
    int changed = 0;
    for (int y = 0; y < 300; ++y)
        for (int x = 0; x < 400; ++x) {
            const bool same = std::equal(a.at(x, y), a.at(x, y) + 4, b.at(x, y));
            if (!same) {
                ++changed;
                ASSERT_LT(std::hypot(x + 0.5 - (*centre)[0], y + 0.5 - (*centre)[1]), radiusPx)
                    << "pixel " << x << "," << y << " changed outside the focus sphere";
            }
        }
    EXPECT_GT(changed, 500);
    // At the hotspot's centre the skin is gone: the pixel is the bone's colour.
    const uint8_t *p = a.at(200, 150), *q = bone.at(200, 150), *r = b.at(200, 150);
    int toBone = 0, toSkin = 0;
    for (int k = 0; k < 3; ++k) {
        toBone += std::abs(p[k] - q[k]);
        toSkin += std::abs(p[k] - r[k]);
    }
    EXPECT_LT(toBone, 12);
    EXPECT_GT(toSkin, 20);
}

TEST(Cli, SessionRoundTripGivesIdenticalPixels) {
    const fs::path first = scratch("session-a.png"), second = scratch("session-b.png"),
                   session = scratch("s.json");
    const Result a = runCli({"--sample",       "abdomen",
                             "--context",      "iso:-500",
                             "--focus",        "segment:liver,shader=gooch",
                             "--focus",        "iso:200,shader=bone",
                             "--hotspot",      "150,60",
                             "--radius",       "120",
                             "--rotate",       "20,5",
                             "--importance",   "view-distance",
                             "--border",       "0.6",
                             "--size",         "300x220",
                             "--out",          first.string(),
                             "--save-session", session.string()});
    ASSERT_EQ(a.status, 0) << a.err;
    const Result b = runCli({"--session", session.string(), "--out", second.string()});
    ASSERT_EQ(b.status, 0) << b.err;
    const render::RgbaImage x = app::readPng(first.string()), y = app::readPng(second.string());
    EXPECT_EQ(x.width, 300);
    EXPECT_EQ(x.pixels, y.pixels) << "restoring a session reproduces the same pixels";
    // Options on the command line override the session.
    const fs::path third = scratch("session-c.png");
    ASSERT_EQ(runCli({"--session", session.string(), "--size", "200x100", "--out", third.string()})
                  .status,
              0);
    EXPECT_EQ(app::readPng(third.string()).width, 200);
    const json j = json::parse(std::ifstream(session));
    EXPECT_EQ(j["version"], app::Session::kVersion);
    EXPECT_EQ(j["input"]["sample"], "abdomen");
    EXPECT_EQ(j["layers"][1]["name"], "liver");
    EXPECT_FALSE(j["hotspot_lps"].is_null());
}

// What a session holds for the window's slice views (window/level, layout, overlay,
// measurements) is not the CLI's to change: --save-session after --session keeps it as it was.
TEST(Cli, SavedSessionKeepsTheSliceViewsOfTheSessionRead) {
    const fs::path base = scratch("slice-base.json"), in = scratch("slice-in.json"),
                   out = scratch("slice-out.json");
    ASSERT_EQ(runCli({"--sample", "abdomen", "--size", "120x90", "--out",
                      scratch("slice-base.png").string(), "--save-session", base.string()})
                  .status,
              0);
    json j = json::parse(std::ifstream(base));
    j["slices"] = {{"window", 1500.0}, {"level", -600.0}};
    j["slice_views"] = json::parse(R"({"layout": "2x2", "single_view": "axial",
        "overlay_opacity": 0.25, "overlay_outline": true,
        "measurements": [{"kind": "length", "view": "axial", "normal": [0, 0, 1],
                          "points": [[-40, -180, 262.5], [-10, -180, 262.5]]}]})");
    std::ofstream(in) << j.dump(2);
    const Result r = runCli({"--session", in.string(), "--radius", "50", "--out",
                             scratch("slice-in.png").string(), "--save-session", out.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    const json saved = json::parse(std::ifstream(out));
    EXPECT_EQ(saved["radius_mm"], 50.0) << "the command line's own setting is saved";
    EXPECT_EQ(saved["slices"], j["slices"]);
    EXPECT_EQ(saved["slice_views"]["layout"], "2x2");
    EXPECT_EQ(saved["slice_views"]["overlay_opacity"], 0.25);
    ASSERT_EQ(saved["slice_views"]["measurements"].size(), 1u);
    EXPECT_EQ(saved["slice_views"]["measurements"][0]["points"],
              j["slice_views"]["measurements"][0]["points"]);
}

TEST(Cli, BrokenSessionFilesAreRefused) {
    const std::pair<const char*, const char*> cases[] = {
        {"truncated.json", "{\"version\": 1, \"layers\": [{\"role\": \"cont"},
        {"version.json", "{\"version\": 99}"},
        {"types.json", "{\"version\": 1, \"radius_mm\": \"wide\"}"},
        {"names.json", "{\"version\": 1, \"importance\": \"beauty\"}"},
        {"range.json", "{\"version\": 1, \"radius_mm\": -4}"},
        {"array.json", "[1, 2, 3]"},
    };
    for (const auto& [name, text] : cases) {
        const fs::path p = scratch(name);
        std::ofstream(p) << text;
        const fs::path out = scratch(std::string(name) + ".png");
        const Result r = runCli({"--session", p.string(), "--out", out.string()});
        EXPECT_EQ(r.status, 3) << name << ": " << r.err;
        EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(out));
    }
    EXPECT_EQ(runCli({"--session", scratch("absent.json").string(), "--out", "x.png"}).status, 3);
}

TEST(Cli, DicomSecondaryCaptureInTheSourceStudy) {
    const fs::path png = scratch("sc.png"), dcm = scratch("sc.dcm");
    const Result r =
        runCli({"--size", "160x120", "--out", png.string(), "--dicom-sc", dcm.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    DcmFileFormat sc, source;
    ASSERT_TRUE(sc.loadFile(dcm.c_str()).good());
    ASSERT_TRUE(source.loadFile((std::string(CLEARVIEW_SAMPLE_DIR) + "/head/I10").c_str()).good());
    auto tag = [](DcmFileFormat& f, const DcmTagKey& k) {
        OFString v;
        f.getDataset()->findAndGetOFStringArray(k, v);
        return std::string(v.c_str());
    };
    EXPECT_EQ(tag(sc, DCM_SOPClassUID), UID_SecondaryCaptureImageStorage);
    EXPECT_EQ(tag(sc, DCM_StudyInstanceUID), tag(source, DCM_StudyInstanceUID))
        << "filed in the source study";
    EXPECT_EQ(tag(sc, DCM_PatientID), tag(source, DCM_PatientID));
    EXPECT_NE(tag(sc, DCM_SeriesInstanceUID), tag(source, DCM_SeriesInstanceUID)) << "a new series";
    EXPECT_NE(tag(sc, DCM_SOPInstanceUID), tag(source, DCM_SOPInstanceUID));
    EXPECT_EQ(tag(sc, DCM_Rows), "120");
    EXPECT_EQ(tag(sc, DCM_Columns), "160");
    const Uint8* pixels = nullptr;
    unsigned long count = 0;
    ASSERT_TRUE(sc.getDataset()->findAndGetUint8Array(DCM_PixelData, pixels, &count).good());
    ASSERT_EQ(count, 160u * 120u * 3u);
    const render::RgbaImage img = app::readPng(png.string());
    for (int i = 0; i < 160 * 120; i += 97)
        for (int c = 0; c < 3; ++c)
            ASSERT_EQ(pixels[3 * i + c], img.pixels[std::size_t(4 * i + c)]) << i;
    // dciodvfy (Debian's dicom3tools) finds no error in it, where the tool is installed.
    if (test::haveDciodvfy()) {
        const test::DciodvfyReport report = test::dciodvfy(dcm.string());
        EXPECT_TRUE(report.errors.empty()) << report.text;
    }
    // The capture files into a DICOM study: other inputs are refused.
    EXPECT_EQ(runCli({"--sample", "abdomen", "--dicom-sc", scratch("nope.dcm").string()}).status,
              3);
}

TEST(Cli, ExportsSegmentSurfacesAsStl) {
    const fs::path stl = scratch("kidney.stl");
    const Result r = runCli({"--sample", "abdomen", "--export-stl", "kidney_left=" + stl.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_GT(fs::file_size(stl), 10000u);
    EXPECT_EQ(
        runCli({"--sample", "abdomen", "--export-stl", "unicorn=" + scratch("u.stl").string()})
            .status,
        3);
    EXPECT_EQ(runCli({"--sample", "abdomen", "--export-stl", "kidney_left"}).status, 2);
}

TEST(Cli, TimingReportsMediansOfBothStages) {
    const Result r =
        runCli({"--timing", "--frames", "2", "--hotspot-frames", "3", "--size", "200x150"});
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["width"], 200);
    EXPECT_EQ(j["height"], 150);
    EXPECT_EQ(j["layers"], 2);
    EXPECT_EQ(j["frames"], 2);
    EXPECT_EQ(j["hotspot_frames"], 3);
    EXPECT_GT(j["extract_ms"].get<double>(), 0);
    EXPECT_GT(j["composite_ms"].get<double>(), 0);
}

TEST(Cli, MeasureGivesHitsAndDistances) {
    const Result r = runCli({"--measure", "200,150", "--measure", "0,0", "--size", "400x300",
                             "--out", scratch("measure.png").string()});
    ASSERT_EQ(r.status, 0) << r.err;
    const json m = json::parse(r.out)["measures"];
    ASSERT_EQ(m.size(), 2u);
    EXPECT_EQ(m[0]["layers"][0]["role"], "context");
    EXPECT_EQ(m[0]["layers"][1]["role"], "focus");
    EXPECT_FALSE(m[0]["layers"][0]["hit_lps"].is_null());
    EXPECT_GT(m[0]["view_distance_mm"].get<double>(), 0);
    EXPECT_GT(m[0]["normal_distance_mm"].get<double>(), 0);
    EXPECT_GT(m[0]["precision_mm"].get<double>(), 0);
    EXPECT_TRUE(m[1]["layers"][0]["hit_lps"].is_null());
    EXPECT_TRUE(m[1]["normal_distance_mm"].is_null());
}

TEST(Cli, LargerThanAnyScreenAndTransparent) {
    const fs::path out = scratch("big.png");
    // Wider than any screen; few rows keep the test quick on a software renderer.
    const Result r =
        runCli({"--size", "6000x200", "--zoom", "0.1", "--transparent", "--out", out.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    const render::RgbaImage img = app::readPng(out.string());
    EXPECT_EQ(img.width, 6000);
    EXPECT_EQ(img.height, 200);
    EXPECT_EQ(img.at(0, 0)[3], 0);
    EXPECT_EQ(img.at(3000, 100)[3], 255);
}

TEST(Cli, RemoveTableShowsTheBackAndIsKeptInTheSession) {
    REQUIRE_SHARED_DATA();
    // The 3 mm abdomen from behind: the table's rails hide its flanks. With --remove-table the
    // notice says how much went, the pixels change where the rails were (the outer thirds) and
    // hardly in the middle, where the back was visible all along; a session keeps the setting.
    const std::string ct = test::sharedData("labels/totalseg-abdomen-ct.nii.gz");
    const fs::path plain = scratch("table-kept.png"), removed = scratch("table-removed.png"),
                   restored = scratch("table-restored.png"), session = scratch("table.json");
    const std::vector<std::string> view = {"--volume", ct,          "--context", "iso:-500",
                                           "--view",   "posterior", "--size",    "200x150"};
    auto with = [&](std::vector<std::string> extra) {
        std::vector<std::string> args = view;
        args.insert(args.end(), extra.begin(), extra.end());
        return args;
    };
    const Result a = runCli(with({"--out", plain.string()}));
    ASSERT_EQ(a.status, 0) << a.err;
    EXPECT_EQ(a.err.find("table removal"), std::string::npos);
    const Result b = runCli(
        with({"--remove-table", "--out", removed.string(), "--save-session", session.string()}));
    ASSERT_EQ(b.status, 0) << b.err;
    EXPECT_NE(b.err.find("notice: table removal: removed 0.8 % of the voxels at or above -500 HU "
                         "(7331 of 884964)"),
              std::string::npos)
        << b.err;
    const render::RgbaImage x = app::readPng(plain.string()), y = app::readPng(removed.string());
    int outer = 0, middle = 0;
    for (int py = 0; py < x.height; ++py)
        for (int px = 0; px < x.width; ++px) {
            int d = 0;
            for (int k = 0; k < 3; ++k)
                d += std::abs(x.at(px, py)[k] - y.at(px, py)[k]);
            if (d <= 30)
                continue;
            if (px < 60 || px >= 140)
                ++outer;
            else
                ++middle;
        }
    EXPECT_GT(outer, 1500) << "the rails are gone";
    EXPECT_LT(middle, 120)
        << "the back was visible between the rails (under 1 % of the middle third changes)";

    const json j = json::parse(std::ifstream(session));
    EXPECT_EQ(j["input"]["remove_table"], true);
    const Result c = runCli({"--session", session.string(), "--out", restored.string()});
    ASSERT_EQ(c.status, 0) << c.err;
    EXPECT_NE(c.err.find("notice: table removal"), std::string::npos) << c.err;
    EXPECT_EQ(app::readPng(restored.string()).pixels, y.pixels);
    // The input file is untouched: without the option the table is back.
    const Result d = runCli(with({"--out", restored.string(), "--force"}));
    ASSERT_EQ(d.status, 0) << d.err;
    EXPECT_EQ(app::readPng(restored.string()).pixels, x.pixels);
}

}  // namespace
}  // namespace clearview
