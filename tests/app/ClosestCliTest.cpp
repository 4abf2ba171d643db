// clearview-render --closest on the abdomen sample: the JSON it adds, its two points on the named
// structures (and off the scan's cut faces), and the hotspot placed there in the picture.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

#include "app/RunCli.h"
#include "app/common/PngFile.h"
#include "app/common/Study.h"
#include "render/Camera.h"
#include "support/ImageCompare.h"

namespace cv {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::runCli;

constexpr int kKidneyRight = 2, kLiver = 5;  // resources/samples/abdomen/label-names.tsv

const app::Study& abdomen() {
    static const app::Study study = [] {
        app::StudyRequest r;
        r.sample = "abdomen";
        return app::loadStudy(r);
    }();
    return study;
}

fs::path scratch(const std::string& name) {
    const fs::path d = fs::path(test::outputDir()) / "closest-scratch";
    fs::create_directories(d);
    fs::remove(d / name);
    return d / name;
}

Vec3 lps(const json& v) {
    return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

// Whether the voxel nearest `p`, or one of its 26 neighbours, carries `label`.
bool labelNear(const Vec3& p, int label) {
    const LabelMap& m = *abdomen().labels;
    const Vec3 c = m.grid.lpsToIndex(p);
    for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
                const int i = int(std::lround(c.x)) + di, j = int(std::lround(c.y)) + dj,
                          k = int(std::lround(c.z)) + dk;
                if (i < 0 || j < 0 || k < 0 || i >= m.grid.dims[0] || j >= m.grid.dims[1] ||
                    k >= m.grid.dims[2])
                    continue;
                if (m.labels[m.grid.linearIndex(i, j, k)] == label)
                    return true;
            }
    return false;
}

// Off the outermost voxel layer of the volume (where the scan ends and surfaces are cuts).
bool insideTheScan(const Vec3& p) {
    const Grid& g = abdomen().volume.grid;
    const Vec3 c = g.lpsToIndex(p);
    for (int a = 0; a < 3; ++a)
        if (c[a] < 1 - 1e-6 || c[a] > g.dims[a] - 2 + 1e-6)
            return false;
    return true;
}

void expectShape(const json& closest) {
    ASSERT_TRUE(closest.is_object()) << closest;
    ASSERT_TRUE(closest["distance_mm"].is_number());
    ASSERT_TRUE(closest["lps_a"].is_array() && closest["lps_a"].size() == 3);
    ASSERT_TRUE(closest["lps_b"].is_array() && closest["lps_b"].size() == 3);
    EXPECT_NEAR(length(lps(closest["lps_a"]) - lps(closest["lps_b"])),
                closest["distance_mm"].get<double>(), 1e-6);
}

TEST(ClosestCli, LiverToTheSkinOnTheAbdomen) {
    const fs::path out = scratch("liver-skin.png"), opaque = scratch("liver-skin-opaque.png");
    const std::vector<std::string> common = {"--sample", "abdomen",       "--context", "iso:-500",
                                             "--focus",  "segment:liver", "--size",    "400x300"};
    auto with = [&](std::vector<std::string> more) {
        std::vector<std::string> args = common;
        args.insert(args.end(), more.begin(), more.end());
        return args;
    };
    const test::CliResult r =
        runCli(with({"--closest", "liver", "--measure", "200,150", "--out", out.string()}));
    ASSERT_EQ(r.status, 0) << r.err;
    const json report = json::parse(r.out);
    EXPECT_TRUE(report["measures"].is_array()) << "merged with the other reports";
    const json& closest = report["closest"];
    expectShape(closest);
    const Vec3 a = lps(closest["lps_a"]), b = lps(closest["lps_b"]);
    const double mm = closest["distance_mm"];
    EXPECT_TRUE(labelNear(a, kLiver)) << closest;
    // On the skin: the CT crosses -500 HU there, inside the scan (not on its cut top face).
    double hu = 0;
    ASSERT_TRUE(sampleTrilinear(abdomen().volume.grid, abdomen().volume.voxels,
                                abdomen().volume.grid.lpsToIndex(b), hu));
    EXPECT_NEAR(hu, -500, 1.0) << closest;
    EXPECT_TRUE(insideTheScan(b)) << closest;
    EXPECT_TRUE(insideTheScan(a)) << closest;
    EXPECT_GT(mm, 3.0) << "the abdominal wall lies between the liver and the skin";
    EXPECT_LT(mm, 60.0);

    // The hotspot on the skin there: the picture differs from the opaque skin around that point.
    ASSERT_EQ(runCli(with({"--hotspot-lps", "10000,10000,10000", "--out", opaque.string()})).status,
              0);
    const render::RgbaImage shown = app::readPng(out.string()),
                            plain = app::readPng(opaque.string());
    const auto px = render::makeCamera(render::CameraSettings{}, abdomen().volume.grid, 400, 300)
                        .project(b, 400, 300);
    ASSERT_TRUE(px);
    int differ = 0, counted = 0;
    for (int y = int((*px)[1]) - 6; y <= int((*px)[1]) + 6; ++y)
        for (int x = int((*px)[0]) - 6; x <= int((*px)[0]) + 6; ++x) {
            if (x < 0 || y < 0 || x >= 400 || y >= 300)
                continue;
            ++counted;
            const uint8_t *p = shown.at(x, y), *q = plain.at(x, y);
            differ += std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > 30;
        }
    EXPECT_GT(counted, 0);
    EXPECT_GT(differ, counted / 4) << "the skin clears around the closest point";
}

TEST(ClosestCli, KidneyToLiverWithoutAnImage) {
    const test::CliResult r = runCli({"--sample", "abdomen", "--closest", "kidney_right,liver"});
    ASSERT_EQ(r.status, 0) << r.err;
    const json report = json::parse(r.out);
    expectShape(report["closest"]);
    EXPECT_EQ(report.size(), 1u);
    const Vec3 a = lps(report["closest"]["lps_a"]), b = lps(report["closest"]["lps_b"]);
    EXPECT_TRUE(labelNear(a, kKidneyRight)) << report;
    EXPECT_TRUE(labelNear(b, kLiver)) << report;
    EXPECT_TRUE(insideTheScan(a) && insideTheScan(b)) << report;
    EXPECT_GE(report["closest"]["distance_mm"].get<double>(), 0.0);
    EXPECT_LT(report["closest"]["distance_mm"].get<double>(), 30.0)
        << "the right kidney lies against the liver";
}

TEST(ClosestCli, RefusesWhatItCannotMeasure) {
    EXPECT_EQ(runCli({"--sample", "abdomen", "--closest", ""}).status, 2);
    EXPECT_EQ(runCli({"--sample", "abdomen", "--closest", "liver,spleen,stomach"}).status, 2);
    EXPECT_EQ(runCli({"--sample", "abdomen", "--closest", "liver", "--hotspot", "10,10", "--out",
                      scratch("both.png").string()})
                  .status,
              2);
    const test::CliResult unknown = runCli({"--sample", "abdomen", "--closest", "unicorn"});
    EXPECT_EQ(unknown.status, 3);
    EXPECT_NE(unknown.err.find("unicorn"), std::string::npos) << unknown.err;
    const test::CliResult noContext = runCli({"--sample", "abdomen", "--context", "volume",
                                              "--focus", "segment:liver", "--closest", "liver"});
    EXPECT_EQ(noContext.status, 2);
    EXPECT_NE(noContext.err.find("context"), std::string::npos) << noContext.err;
    EXPECT_EQ(runCli({"--closest", "liver"}).status, 3) << "the head sample has no label map";
}

}  // namespace
}  // namespace cv
