// The command line at par with the window (docs/CLI.md): the window's presets, TotalSegmentator
// maps named without --label-names, options the input cannot take refused before any work.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "app/common/PngFile.h"
#include "app/common/SegmentColors.h"
#include "io/VolumeReaders.h"
#include "support/ImageCompare.h"
#include "support/Paths.h"
#include "support/RunCli.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::runCli;

fs::path scratch(const std::string& name) {
    return test::freshOutputPath("cli-parity", name);
}

// The mean absolute difference of the two images' RGB over a box (x0, y0, x1, y1 exclusive).
double meanDifference(const render::RgbaImage& a, const render::RgbaImage& b, int x0, int y0,
                      int x1, int y1) {
    double sum = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            for (int c = 0; c < 3; ++c) {
                const std::size_t n = std::size_t(4 * (y * a.width + x) + c);
                sum += std::abs(int(a.pixels[n]) - int(b.pixels[n]));
            }
    return sum / (3.0 * (x1 - x0) * (y1 - y0));
}

// The focus layers the centre pixel's ray meets, by their spec.
std::vector<std::string> focusHitsAtCentre(const json& report) {
    std::vector<std::string> hits;
    for (const json& l : report["measures"][0]["layers"])
        if (l["role"] == "focus" && !l["hit_lps"].is_null())
            hits.push_back(l["spec"]);
    return hits;
}

TEST(CliParity, OrgansAndVesselsPresetsRenderTheirSegments) {
    // Each preset with the hotspot over the liver (the upper right of the belly) and over the
    // aorta (the centre), the focus under it measured there.
    std::map<std::string, render::RgbaImage> images;
    std::map<std::string, json> reports;
    for (const std::string preset : {"skin-bone", "organs", "vessels"})
        for (const std::string at : {"80,30", "100,75"}) {
            const fs::path out = scratch(preset + "-" + at + ".png");
            const test::CliResult r =
                runCli({"--sample", "abdomen", "--preset", preset, "--size", "200x150", "--radius",
                        "60", "--hotspot", at, "--measure", at, "--out", out.string()});
            ASSERT_EQ(r.status, 0) << preset << ": " << r.err;
            images[preset + at] = app::readPng(out.string());
            reports[preset + at] = json::parse(r.out);
        }
    EXPECT_EQ(focusHitsAtCentre(reports["organs80,30"]), std::vector<std::string>{"segment:liver"});
    const std::vector<std::string> vessels = focusHitsAtCentre(reports["vessels100,75"]);
    ASSERT_EQ(vessels.size(), 1u);
    EXPECT_NE(vessels[0].find("aorta"), std::string::npos) << vessels[0];
    EXPECT_NE(vessels[0].find("inferior_vena_cava"), std::string::npos) << vessels[0];
    EXPECT_EQ(reports["vessels100,75"]["measures"][0]["layers"].size(), 2u) << "one surface";
    EXPECT_TRUE(focusHitsAtCentre(reports["skin-bone100,75"]).empty() ||
                focusHitsAtCentre(reports["skin-bone100,75"]) ==
                    std::vector<std::string>{"iso:200"});
    // Inside the hotspot the organ (the vessel) shows where skin-bone keeps skin or shows bone;
    // the background stays as it is.
    EXPECT_GT(meanDifference(images["organs80,30"], images["skin-bone80,30"], 68, 20, 92, 40), 8);
    EXPECT_GT(meanDifference(images["vessels100,75"], images["skin-bone100,75"], 90, 65, 110, 85),
              8);
    for (const std::string key : {"organs80,30", "vessels100,75"})
        EXPECT_LT(meanDifference(images[key], images["skin-bone80,30"], 0, 130, 12, 150), 0.5)
            << key;
    // An unknown preset is bad usage, naming the ones there are.
    const test::CliResult bad = runCli({"--preset", "lungs", "--out", scratch("x.png").string()});
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.err.find("organs, vessels"), std::string::npos) << bad.err;
}

// The command line's settings stand over the preset's (its importance and context weight).
TEST(CliParity, SettingsGivenStandOverThePreset) {
    const fs::path session = scratch("organs.json");
    const test::CliResult r =
        runCli({"--sample", "abdomen", "--preset", "organs", "--context-weight", "0.9", "--size",
                "120x90", "--save-session", session.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    const json s = json::parse(std::ifstream(session));
    EXPECT_NEAR(s["context_weight"].get<double>(), 0.9, 1e-6);
    EXPECT_EQ(s["importance"], "distance");  // the preset's, not given here
    EXPECT_EQ(s["layers"][1]["name"], "spleen");
}

TEST(CliParity, TotalSegmentatorMapIsNamedWithoutLabelNames) {
    REQUIRE_SHARED_DATA();
    const std::string ct = test::sharedData("labels/totalseg-abdomen-ct.nii.gz");
    const std::string map = test::sharedData("labels/totalseg-abdomen-seg.nii.gz");
    const fs::path out = scratch("liver-unnamed-map.png");
    const test::CliResult r = runCli({"--volume", ct, "--labels", map, "--focus", "segment:liver",
                                      "--size", "160x120", "--out", out.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::exists(out));
    EXPECT_NE(r.err.find("notice: " + map + ": no label names given"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("match the TotalSegmentator classes"), std::string::npos) << r.err;
    // --info says so among its warnings and lists the names.
    const test::CliResult info = runCli({"--volume", ct, "--labels", map, "--info"});
    ASSERT_EQ(info.status, 0) << info.err;
    const json j = json::parse(info.out);
    bool said = false;
    for (const json& w : j["warnings"])
        said |= w.get<std::string>().find("TotalSegmentator") != std::string::npos;
    EXPECT_TRUE(said) << j["warnings"].dump();
    EXPECT_NE(info.out.find("\"liver\""), std::string::npos);
    // Names given win: the file's names, no notice.
    const test::CliResult named =
        runCli({"--volume", ct, "--labels", map, "--label-names",
                test::sharedData("labels/totalsegmentator-v2-total-names.tsv"), "--info"});
    ASSERT_EQ(named.status, 0) << named.err;
    EXPECT_EQ(named.err.find("TotalSegmentator"), std::string::npos) << named.err;
}

// The rule's other side: a map whose values or placement do not match keeps "label N".
TEST(CliParity, MapsThatDoNotMatchTheClassesKeepTheirNumbers) {
    REQUIRE_SHARED_DATA();
    const LabelMap read = io::readLabelMap(test::sharedData("labels/totalseg-abdomen-seg.nii.gz"));
    LabelMap asRead = read;
    EXPECT_NE(app::nameTotalSegmentatorClasses(asRead), "");
    EXPECT_EQ(asRead.find(5)->name, "liver");
    EXPECT_EQ(asRead.find(3)->name, "kidney_left");
    // Mirrored left to right (each row reversed): the kidneys, lungs and hips on the wrong sides.
    LabelMap mirrored = read;
    const auto& d = mirrored.grid.dims;
    for (std::size_t row = 0; row < std::size_t(d[1]) * std::size_t(d[2]); ++row)
        std::reverse(mirrored.labels.begin() + long(row * std::size_t(d[0])),
                     mirrored.labels.begin() + long((row + 1) * std::size_t(d[0])));
    EXPECT_EQ(app::nameTotalSegmentatorClasses(mirrored), "");
    EXPECT_EQ(mirrored.find(5)->name, "label 5");
    // A value beyond the 117 classes.
    LabelMap beyond = read;
    beyond.labels[0] = 200;
    beyond.segments.push_back(Segment{200, "label 200"});
    EXPECT_EQ(app::nameTotalSegmentatorClasses(beyond), "");
    EXPECT_EQ(beyond.find(5)->name, "label 5");
    // Names the file gave stay: the rule names only a map without any.
    LabelMap named = read;
    named.segments[0].name = "my spleen";
    EXPECT_EQ(app::nameTotalSegmentatorClasses(named), "");
}

// docs/CLI.md, "Options the input cannot take": refused at once, exit 3, the option named, no
// output written.
TEST(CliParity, OptionsTheInputCannotTakeAreRefusedBeforeAnyWork) {
    REQUIRE_SHARED_DATA();
    const std::string ct = test::sharedData("labels/totalseg-abdomen-ct.nii.gz");
    const fs::path out = scratch("refused.png"), dcm = scratch("refused.dcm");
    const std::vector<std::vector<std::string>> cases = {
        {"--dicom-sc", dcm.string()},
        {"--export-seg", dcm.string()},
        {"--series", "2"},
        {"--fill-gaps"},
    };
    for (const auto& extra : cases) {
        std::vector<std::string> args = {"--volume", ct, "--out", out.string()};
        args.insert(args.end(), extra.begin(), extra.end());
        const test::CliResult r = runCli(args);
        EXPECT_EQ(r.status, 3) << extra[0] << ": " << r.err;
        EXPECT_NE(r.err.find(extra[0]), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(ct), std::string::npos) << r.err;
        EXPECT_EQ(r.err.find("notice:"), std::string::npos) << "read before refusing: " << r.err;
        EXPECT_FALSE(fs::exists(out));
        EXPECT_FALSE(fs::exists(dcm));
    }
    // A legend of segments needs a label map: the bundled head has none.
    const test::CliResult legend = runCli({"--annotate-legend", "--out", out.string()});
    EXPECT_EQ(legend.status, 3);
    EXPECT_NE(legend.err.find("--annotate-legend"), std::string::npos) << legend.err;
    EXPECT_FALSE(fs::exists(out));
    // The bundled abdomen is a volume file too.
    const test::CliResult sample =
        runCli({"--sample", "abdomen", "--dicom-sc", dcm.string(), "--out", out.string()});
    EXPECT_EQ(sample.status, 3);
    EXPECT_NE(sample.err.find("--dicom-sc"), std::string::npos) << sample.err;
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace clearview
