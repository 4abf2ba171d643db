// clearview-render --closest on the abdomen sample: the JSON it adds, its two points on the named
// structures (and off the scan's cut faces), and the hotspot placed there in the picture.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

#include "app/common/ClosestApproach.h"
#include "app/common/LayerData.h"
#include "app/common/PngFile.h"
#include "app/common/Proximity.h"
#include "app/common/Study.h"
#include "render/Camera.h"
#include "segmentation/SignedDistance.h"
#include "support/ImageCompare.h"
#include "support/RunCli.h"

namespace clearview {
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
    return test::freshOutputPath("closest-scratch", name);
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

// The distance in full, known to whole mm on the sample's 3 mm voxels (precision_mm, the step
// the window prints it in), the points that far apart.
void expectShape(const json& closest) {
    ASSERT_TRUE(closest.is_object()) << closest;
    ASSERT_TRUE(closest["distance_mm"].is_number());
    ASSERT_TRUE(closest["lps_a"].is_array() && closest["lps_a"].size() == 3);
    ASSERT_TRUE(closest["lps_b"].is_array() && closest["lps_b"].size() == 3);
    EXPECT_EQ(closest["precision_mm"], 1.0) << "whole mm on 3 mm voxels";
    const double mm = closest["distance_mm"].get<double>();
    EXPECT_NEAR(length(lps(closest["lps_a"]) - lps(closest["lps_b"])), mm, 1e-3);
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

render::ViewSettings skinAndLiver() {
    render::ViewSettings s;
    render::Layer skin, liver;
    skin.role = render::LayerRole::Context;
    skin.isoHu = -500;
    liver.role = render::LayerRole::Focus;
    liver.source = render::LayerSource::Segment;
    liver.name = "liver";
    s.layers = {skin, liver};
    app::resolveSegmentLayers(s, abdomen());
    return s;
}

// The least distance between any point of one surface and any point of the other, tried pair by
// pair.
double bruteForce(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double best2 = 1e30;
    for (const Vec3& p : a)
        for (const Vec3& q : b) {
            const Vec3 d = p - q;
            best2 = std::min(best2, dot(d, d));
        }
    return std::sqrt(best2);
}

// The one distance (a segment's signed distance field over the other surface's points) against
// every pair of points of the two surfaces, on the abdomen's 3 mm voxels: within half a voxel.
TEST(ClosestCli, TheDistanceIsTheBruteForceOneWithinHalfAVoxel) {
    const app::Study& study = abdomen();
    const render::ViewSettings s = skinAndLiver();
    app::ProximityCache cache;
    const Grid& g = study.volume.grid;
    const std::vector<Vec3> liver =
        app::surfacePoints(app::segmentSurface(study, "liver", s.layers[1].segments, cache), g);
    const std::vector<Vec3> skin =
        app::surfacePoints(app::layerSurface(study, s.layers[0], cache), g);
    const app::ClosestApproach c = app::closestApproach(study, s, {"liver"}, &cache);
    const double brute = bruteForce(liver, skin);
    std::printf("liver to iso:-500: %.2f mm, brute force over %zu x %zu points %.2f mm\n",
                c.distanceMm, liver.size(), skin.size(), brute);
    EXPECT_NEAR(c.distanceMm, brute, 1.5);

    render::Layer kidney;
    kidney.source = render::LayerSource::Segment;
    kidney.name = "kidney_right";
    render::ViewSettings one;
    one.layers = {kidney};
    app::resolveSegmentLayers(one, study);
    const std::vector<Vec3> kidneyPoints = app::surfacePoints(
        app::segmentSurface(study, "kidney_right", one.layers[0].segments, cache), g);
    const app::ClosestApproach k =
        app::closestApproach(study, s, {"kidney_right", "liver"}, &cache);
    const double bruteK = bruteForce(kidneyPoints, liver);
    std::printf("kidney_right to liver: %.2f mm, brute force %.2f mm\n", k.distanceMm, bruteK);
    EXPECT_NEAR(k.distanceMm, bruteK, 1.5);
}

// Inside the hotspot the skin never reads closer to the liver than the closest approach over the
// whole scan, wherever the hotspot is and however large; where it holds the closest point, it
// reads the same. The readouts' field is the window's and --measure's (the default reach).
TEST(ClosestCli, TheHotspotNeverReadsBelowTheWholeScan) {
    const app::Study& study = abdomen();
    render::ViewSettings s = skinAndLiver();
    app::ProximityCache cache;
    const app::ClosestApproach whole = app::closestApproach(study, s, {"liver"}, &cache);
    const seg::SignedDistanceField field = seg::signedDistance(*study.labels, s.layers[1].segments);
    const std::vector<std::pair<std::string, const seg::SignedDistanceField*>> fields = {
        {"liver", &field}};
    const std::vector<Vec3> skin =
        app::surfacePoints(app::layerSurface(study, s.layers[0], cache), study.volume.grid);
    const double step = app::distanceStepMm(study.volume.grid);
    EXPECT_EQ(step, 1.0) << "whole mm on 3 mm voxels";
    int placed = 0, read = 0, same = 0;
    for (std::size_t i = 0; i < skin.size(); i += skin.size() / 150 + 1)
        for (const double radius : {15.0, 30.0, 60.0}) {
            s.hasFocusPoint = true;
            s.focusPoint = skin[i];
            s.radiusMm = radius;
            ++placed;
            const auto hot = app::closestFocusInHotspot(study, s, fields, &cache);
            if (!hot)
                continue;
            ++read;
            EXPECT_GE(hot->mm, whole.distanceMm) << "at " << i << ", radius " << radius;
            EXPECT_GE(app::roundedDistanceMm(hot->mm, step),
                      app::roundedDistanceMm(whole.distanceMm, step));
        }
    // Around the closest point itself.
    for (const double radius : {5.0, 20.0, 80.0}) {
        s.focusPoint = whole.lpsB;
        s.radiusMm = radius;
        const auto hot = app::closestFocusInHotspot(study, s, fields, &cache);
        ASSERT_TRUE(hot);
        EXPECT_DOUBLE_EQ(hot->mm, whole.distanceMm) << radius;
        same += hot->mm == whole.distanceMm;
    }
    std::printf("%d hotspots, %d with a figure; closest approach %s\n", placed, read,
                app::distanceText(whole.distanceMm, step).c_str());
    EXPECT_GT(read, 50);
    EXPECT_EQ(same, 3);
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
}  // namespace clearview
