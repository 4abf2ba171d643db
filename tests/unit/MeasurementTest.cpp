// The slice views' measurements (app/common/Measurement.h): lengths, angles, and the ROI figures
// against counts done here voxel by voxel on a small volume whose values say where they are.
#include <gtest/gtest.h>

#include <cmath>

#include "app/common/Measurement.h"
#include "core/Error.h"

namespace clearview::app {
namespace {

// 20 x 20 x 5 voxels of 0.5 x 0.8 x 2 mm; value i + 20 j + 400 k.
Volume rampVolume() {
    Volume v;
    v.grid.dims = {20, 20, 5};
    v.grid.spacing = {0.5, 0.8, 2};
    v.grid.origin = {-5, -8, 10};
    v.voxels.resize(v.grid.voxelCount());
    for (int k = 0; k < 5; ++k)
        for (int j = 0; j < 20; ++j)
            for (int i = 0; i < 20; ++i)
                v.voxels[v.grid.linearIndex(i, j, k)] = int16_t(i + 20 * j + 400 * k);
    return v;
}

Measurement axialEllipse(const Volume& v, Vec3 centreIndex, double aMm, double bMm) {
    Measurement m;
    m.kind = MeasurementKind::Ellipse;
    m.normal = {0, 0, 1};
    const Vec3 c = v.grid.indexToLps(centreIndex);
    m.points = {c, c + Vec3{aMm, 0, 0}, c + Vec3{0, bMm, 0}};
    return m;
}

struct Count {
    std::size_t n = 0;
    double sum = 0, sum2 = 0, lo = 1e9, hi = -1e9;
    void add(double x) {
        ++n;
        sum += x;
        sum2 += x * x;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
    }
    double mean() const { return sum / double(n); }
    double sd() const { return std::sqrt(sum2 / double(n) - mean() * mean()); }
};

TEST(Measurement, EllipseRoiAgainstAVoxelCount) {
    const Volume v = rampVolume();
    const Measurement m = axialEllipse(v, {10, 10, 2}, 3.0, 2.4);
    Count c;  // voxel centres of slice 2 with (x/3)^2 + (y/2.4)^2 <= 1, x, y from the centre
    for (int j = 0; j < 20; ++j)
        for (int i = 0; i < 20; ++i) {
            const double x = (i - 10) * 0.5, y = (j - 10) * 0.8;
            if ((x / 3) * (x / 3) + (y / 2.4) * (y / 2.4) <= 1 + 1e-9)
                c.add(i + 20 * j + 400 * 2);
        }
    const RoiStats s = roiStats(m, v);
    ASSERT_GT(c.n, 20u);
    EXPECT_EQ(s.voxels, c.n);
    EXPECT_NEAR(s.meanHu, c.mean(), 1e-9);
    EXPECT_NEAR(s.sdHu, c.sd(), 1e-9);
    EXPECT_EQ(s.minHu, c.lo);
    EXPECT_EQ(s.maxHu, c.hi);
    EXPECT_NEAR(s.areaMm2, M_PI * 3.0 * 2.4, 1e-9);
    EXPECT_NEAR(s.voxelAreaMm2, double(c.n) * 0.5 * 0.8, 1e-9);
    // The ends of the axes lie on the border: inside (i = 16 is x = 3 mm exactly).
    EXPECT_TRUE(roiContains(m, v.grid.indexToLps({16, 10, 2})));
    EXPECT_FALSE(roiContains(m, v.grid.indexToLps({17, 10, 2})));
}

TEST(Measurement, TheSlabIsHalfOpen) {
    const Volume v = rampVolume();
    // The plane 0.9 mm above slice 2's centres (slices 2 mm apart): still slice 2 alone.
    Measurement m = axialEllipse(v, {10, 10, 2.45}, 0.3, 0.3);  // the centre voxel alone
    RoiStats s = roiStats(m, v);
    EXPECT_EQ(s.minHu, 10 + 200 + 800);
    EXPECT_EQ(s.maxHu, 10 + 200 + 800);
    EXPECT_EQ(s.voxels, 1u);
    // Exactly between slices 2 and 3: -h/2 <= offset < h/2 takes slice 2 (offset -1 mm), not 3
    // (offset +1 mm).
    m = axialEllipse(v, {10, 10, 2.5}, 0.3, 0.3);
    s = roiStats(m, v);
    EXPECT_EQ(s.voxels, 1u);
    EXPECT_EQ(s.meanHu, 10 + 200 + 400 * 2);
}

TEST(Measurement, PolygonRoiAndItsArea) {
    const Volume v = rampVolume();
    // A rectangle around voxels i 4..8, j 3..6 of slice 1 (edges between voxel centres).
    Measurement m;
    m.kind = MeasurementKind::Polygon;
    m.normal = {0, 0, 1};
    for (Vec3 idx : {Vec3{3.5, 2.5, 1}, Vec3{8.5, 2.5, 1}, Vec3{8.5, 6.5, 1}, Vec3{3.5, 6.5, 1}})
        m.points.push_back(v.grid.indexToLps(idx));
    Count c;
    for (int j = 3; j <= 6; ++j)
        for (int i = 4; i <= 8; ++i)
            c.add(i + 20 * j + 400);
    const RoiStats s = roiStats(m, v);
    EXPECT_EQ(s.voxels, 20u);
    EXPECT_NEAR(s.meanHu, c.mean(), 1e-9);
    EXPECT_NEAR(s.sdHu, c.sd(), 1e-9);
    EXPECT_NEAR(s.areaMm2, (5 * 0.5) * (4 * 0.8), 1e-9);
    // A triangle: half the rectangle's area; its voxels those below the diagonal, counted here.
    m.points.erase(m.points.begin() + 3);
    EXPECT_NEAR(areaMm2(m), (5 * 0.5) * (4 * 0.8) / 2, 1e-9);
    std::size_t below = 0;
    for (int j = 3; j <= 6; ++j)
        for (int i = 4; i <= 8; ++i) {
            // The diagonal from (3.5, 2.5) to (8.5, 6.5) in index units, in mm for the slope.
            const double x = (i - 3.5) * 0.5, y = (j - 2.5) * 0.8;
            below += y < x * (4 * 0.8) / (5 * 0.5) ? 1 : 0;
        }
    EXPECT_EQ(roiStats(m, v).voxels, below);
}

TEST(Measurement, LengthAndAngle) {
    Measurement l;
    l.points = {{0, 0, 0}, {3, 4, 0}};
    EXPECT_DOUBLE_EQ(lengthMm(l), 5);
    EXPECT_EQ(figuresText(l, rampVolume()), "5.0 mm");
    Measurement a;
    a.kind = MeasurementKind::Angle;
    a.points = {{10, 0, 0}, {0, 0, 0}, {0, 7, 0}};
    EXPECT_NEAR(angleDeg(a), 90, 1e-12);
    a.points[2] = {-5, 5, 0};
    EXPECT_NEAR(angleDeg(a), 135, 1e-12);
}

TEST(Measurement, JsonRoundTripAndRefusals) {
    const Volume v = rampVolume();
    Measurement m = axialEllipse(v, {10, 10, 2}, 3.0, 2.4);
    m.view = SliceOrientation::Axial;
    const Measurement back =
        measurementFromJson(nlohmann::json::parse(measurementToJson(m).dump()), "s.json");
    EXPECT_EQ(back, m);
    nlohmann::json bad = measurementToJson(m);
    bad["points"].erase(0);
    EXPECT_THROW(measurementFromJson(bad, "s.json"), InputError);
    bad = measurementToJson(m);
    bad["kind"] = "circle";
    try {
        measurementFromJson(bad, "s.json");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("s.json"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("circle"), std::string::npos);
    }
    bad = measurementToJson(m);
    bad["normal"] = {0, 0, 0};
    EXPECT_THROW(measurementFromJson(bad, "s.json"), InputError);
}

TEST(Measurement, CsvHasOneRowEach) {
    const Volume v = rampVolume();
    Measurement l;
    l.points = {v.grid.indexToLps({0, 0, 3}), v.grid.indexToLps({10, 0, 3})};
    const std::string csv = measurementsCsv({l, axialEllipse(v, {10, 10, 2}, 3, 2.4)}, v);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
    EXPECT_NE(csv.find("1,length,axial,4,5.00,"), std::string::npos) << csv;
    EXPECT_NE(csv.find("2,ellipse,axial,3,"), std::string::npos) << csv;
}

}  // namespace
}  // namespace clearview::app
