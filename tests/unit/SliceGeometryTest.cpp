// Assembling volumes from slices: order along the normal, notices, and resampling of tilted and
// unevenly spaced series onto a regular grid that keeps every value at its LPS point.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/Error.h"
#include "core/NoData.h"
#include "io/SliceGeometry.h"

namespace clearview {
namespace {

constexpr double kPi = 3.14159265358979323846;

// HU as a linear function of LPS position: bilinear and linear interpolation reproduce it exactly.
double linearHu(Vec3 p) {
    return 2.0 * p.x - 3.0 * p.y + 4.0 * p.z + 100;
}

struct Series {
    std::vector<io::SlicePlacement> slices;
    std::vector<int16_t> stack;
    int columns = 20, rows = 16;
};

// Slices tilted by `tiltDeg` about the patient's left-right axis at the given positions along the
// table (z, mm), as a gantry tilt produces: each slice's origin shifts along y with z.
Series tiltedSeries(double tiltDeg, const std::vector<double>& tableZ) {
    Series s;
    const double t = tiltDeg * kPi / 180;
    const Vec3 row{1, 0, 0}, col{0, std::cos(t), -std::sin(t)};
    for (double z : tableZ) {
        io::SlicePlacement p;
        p.rowDirection = row;
        p.colDirection = col;
        p.columnSpacing = 1.5;
        p.rowSpacing = 1.25;
        p.position = {-10, -12, z};
        s.slices.push_back(p);
        for (int j = 0; j < s.rows; ++j)
            for (int i = 0; i < s.columns; ++i)
                s.stack.push_back(int16_t(
                    std::lround(linearHu(p.position + row * (i * 1.5) + col * (j * 1.25)))));
    }
    return s;
}

TEST(SliceGeometry, SortsAlongTheNormalNotByFileOrder) {
    Series s = tiltedSeries(0, {30, 10, 20});
    const auto order = io::sortSlices(s.slices, "test");
    EXPECT_EQ(order, (std::vector<std::size_t>{1, 2, 0}));
}

TEST(SliceGeometry, MixedOrientationsAreRefused) {
    Series s = tiltedSeries(0, {0, 5});
    s.slices[1].rowDirection = {0, 1, 0};
    s.slices[1].colDirection = {1, 0, 0};
    EXPECT_THROW(io::sortSlices(s.slices, "test"), InputError);
}

TEST(SliceGeometry, AbsurdHeadersAreRefusedNotOverflowed) {
    // Found by fuzzing (tests/fuzz/FuzzSliceGeometry.cpp): NaN positions and slices kilometres
    // apart overflowed the grid size into undefined behaviour.
    Series s = tiltedSeries(10, {0, 2});
    s.slices[1].position.x = std::nan("");
    EXPECT_THROW(io::sortSlices(s.slices, "test"), InputError);
    Series far = tiltedSeries(10, {0, 2, 1e12});
    const auto order = io::sortSlices(far.slices, "test");
    EXPECT_THROW(io::resampleSlices(far.slices, far.stack, far.columns, far.rows), InputError);
    Series skew = tiltedSeries(0, {0, 2});
    skew.slices[0].colDirection = normalize(Vec3{1, 1, 0});  // not perpendicular to the row
    EXPECT_THROW(io::sortSlices(skew.slices, "test"), InputError);
    (void)order;
}

TEST(SliceGeometry, NearDuplicateSlicesDoNotExplodeTheGrid) {
    // Two slices 0.01 mm apart among 5 mm ones: the grid takes a quarter of the median distance
    // (1.25 mm), not 0.01 mm (which would make 4000 planes of 45 mm), and the values stay exact.
    const Series s = tiltedSeries(0, {0, 0.01, 5, 10, 15, 20, 25, 30, 35, 40, 45});
    const io::SliceSurvey v = io::surveySlices(s.slices);
    EXPECT_NEAR(v.gridDistance, 1.25, 1e-9);
    const Volume r = io::resampleSlices(s.slices, s.stack, s.columns, s.rows);
    EXPECT_EQ(r.grid.dims[2], 37);
    for (int k = 0; k < r.grid.dims[2]; k += 4)
        EXPECT_NEAR(r.at(3, 4, k), linearHu(r.grid.indexToLps({3, 4, double(k)})), 1.0) << k;
}

TEST(SliceGeometry, GridFarBeyondTheSlicesIsRefused) {
    // Slices sliding 600 mm sideways over 6 mm: the unsheared grid would be mostly empty and many
    // times the data; refused with the reason rather than allocated.
    Series s = tiltedSeries(0, {0, 2, 4, 6});
    for (std::size_t k = 0; k < s.slices.size(); ++k)
        s.slices[k].position.x += 200.0 * double(k);
    try {
        (void)io::resampleSlices(s.slices, s.stack, s.columns, s.rows);
        FAIL() << "a grid 16 times the data must be refused";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("times the"), std::string::npos) << e.what();
    }
}

TEST(SliceGeometry, RegularStackNeedsNoResampling) {
    const Series s = tiltedSeries(0, {0, 2.5, 5, 7.5});
    const io::SliceSurvey v = io::surveySlices(s.slices);
    EXPECT_TRUE(v.regular);
    EXPECT_TRUE(v.notices.empty());
    EXPECT_NEAR(v.finestDistance, 2.5, 1e-9);
}

TEST(SliceGeometry, TiltAndGapsAreNamed) {
    const Series s = tiltedSeries(12, {0, 2, 4, 6, 14, 16, 18});
    const io::SliceSurvey v = io::surveySlices(s.slices);
    EXPECT_FALSE(v.regular);
    EXPECT_NEAR(v.tiltDegrees, 12, 1e-6);
    ASSERT_EQ(v.notices.size(), 2u);
    EXPECT_NE(v.notices[0].find("tilt of 12.0 degrees"), std::string::npos) << v.notices[0];
    // 8 mm between slices 2 mm apart: no data, not interpolated. Apart from that stretch the
    // slices are even: no "uneven" resampling notice.
    EXPECT_NE(v.notices[1].find("no slices between"), std::string::npos) << v.notices[1];
    EXPECT_NE(v.notices[1].find("not interpolated"), std::string::npos) << v.notices[1];
    ASSERT_EQ(v.gaps.size(), 1u);
    const double c = std::cos(12 * kPi / 180);  // table z to mm along the slice normal
    EXPECT_NEAR(v.gaps[0].toMm - v.gaps[0].fromMm, 8 * c, 1e-9);
}

TEST(SliceGeometry, AStretchTwiceTheUsualDistanceIsNoDataNarrowerIsInterpolated) {
    // 3.5 mm where 2 is usual: slices of the series, interpolated with a notice; no gap.
    const io::SliceSurvey near =
        io::surveySlices(tiltedSeries(0, {0, 2, 4, 7.5, 9.5, 11.5}).slices);
    EXPECT_TRUE(near.gaps.empty());
    ASSERT_FALSE(near.notices.empty());
    EXPECT_NE(near.notices[0].find("farther apart than the usual 2.00 mm between 4.00 and 7.50"),
              std::string::npos)
        << near.notices[0];
    // The header and the Secondary Capture say it too, with the widest distance in the run.
    EXPECT_NE(std::find(near.reconstructions.begin(), near.reconstructions.end(),
                        "interpolated between 4.00 and 7.50 mm (slices up to 3.50 mm apart)"),
              near.reconstructions.end());
    // 4 mm is twice the usual: still slices; 4.2 mm is not.
    EXPECT_TRUE(io::surveySlices(tiltedSeries(0, {0, 2, 4, 8, 10, 12}).slices).gaps.empty());
    const Series s = tiltedSeries(0, {0, 2, 4, 8.2, 10.2, 12.2});
    const io::SliceSurvey wide = io::surveySlices(s.slices);
    ASSERT_EQ(wide.gaps.size(), 1u);
    EXPECT_NEAR(wide.gaps[0].fromMm, 4, 1e-9);
    EXPECT_NEAR(wide.gaps[0].toMm, 8.2, 1e-9);
    auto lists = [](const std::vector<std::string>& lines, const std::string& line) {
        return std::find(lines.begin(), lines.end(), line) != lines.end();
    };
    EXPECT_TRUE(lists(wide.reconstructions, "no data between 4.00 and 8.20 mm"));
    // Resampled: the planes strictly inside the stretch hold no data, the rest the slices'.
    const Volume v = io::resampleSlices(s.slices, s.stack, s.columns, s.rows, -1024,
                                        std::size_t(1) << 31, wide.gaps);
    ASSERT_EQ(v.gaps.size(), 1u);
    for (int k = 0; k < v.grid.dims[2]; ++k) {
        const double z = dot(v.grid.indexToLps({0, 0, double(k)}), Vec3{0, 0, 1});
        const bool inside = z > 4 + 1e-6 && z < 8.2 - 1e-6;
        EXPECT_EQ(inside, k >= v.gaps[0].firstPlane && k <= v.gaps[0].lastPlane) << k;
        if (inside)
            EXPECT_EQ(v.at(1, 1, k), -1024) << "plane " << k << " invented";
        else
            EXPECT_NEAR(v.at(1, 1, k), linearHu(v.grid.indexToLps({1, 1, double(k)})), 1.01);
    }
    // Asked to, the stretch is interpolated and said so.
    const io::SliceSurvey filled = io::surveySlices(s.slices, true);
    ASSERT_EQ(filled.gaps.size(), 1u);
    EXPECT_TRUE(filled.gaps[0].filled);
    EXPECT_TRUE(lists(filled.reconstructions, "interpolated between 4.00 and 8.20 mm"));
    const Volume f = io::resampleSlices(s.slices, s.stack, s.columns, s.rows, -1024,
                                        std::size_t(1) << 31, filled.gaps);
    for (int k = 0; k < f.grid.dims[2]; ++k)
        EXPECT_NEAR(f.at(1, 1, k), linearHu(f.grid.indexToLps({1, 1, double(k)})), 1.01);
}

TEST(SliceGeometry, MoreStretchesOfNoDataThanTheRendererShowsAreRefused) {
    std::vector<double> z{0};
    for (int g = 0; g <= kMaxNoDataSlabs; ++g)
        for (double step : {10.0, 1.0, 1.0, 1.0})  // one 10 mm stretch among 1 mm slices
            z.push_back(z.back() + step);
    EXPECT_THROW(io::surveySlices(tiltedSeries(0, z).slices), InputError);
    EXPECT_NO_THROW(io::surveySlices(tiltedSeries(0, z).slices, true));
}

TEST(SliceGeometry, ResampledTiltedUnevenSeriesKeepsValuesAtTheirLpsPoints) {
    const Series s = tiltedSeries(18.5, {0, 1.1, 2.2, 5.0, 12.0, 13.1});
    const Volume v = io::resampleSlices(s.slices, s.stack, s.columns, s.rows);
    // A grid along the slice normal (not the table) at the finest distance along that normal.
    const Vec3 n = normalize(cross(s.slices[0].rowDirection, s.slices[0].colDirection));
    EXPECT_NEAR(length(v.grid.direction.column(2) - n), 0, 1e-9);
    const double finest = 1.1 * std::cos(18.5 * kPi / 180);
    EXPECT_LE(v.grid.spacing.z, finest + 1e-9);
    EXPECT_GT(v.grid.spacing.z, 0.9 * finest);
    // Every voxel that some slice pair covers holds the linear function at its LPS point.
    int checked = 0;
    for (int k = 0; k < v.grid.dims[2]; ++k)
        for (int j = 0; j < v.grid.dims[1]; ++j)
            for (int i = 0; i < v.grid.dims[0]; ++i) {
                const int16_t value = v.at(i, j, k);
                if (value == -1024)
                    continue;
                const Vec3 p = v.grid.indexToLps({double(i), double(j), double(k)});
                ASSERT_NEAR(value, linearHu(p), 1.01) << i << "," << j << "," << k;
                ++checked;
            }
    EXPECT_GT(checked, int(v.grid.voxelCount() / 2))
        << v.grid.dims[0] << "x" << v.grid.dims[1] << "x" << v.grid.dims[2];
    // The whole scanned range is covered: first to last slice along the normal.
    const double first = dot(s.slices.front().position, n), last = dot(s.slices.back().position, n);
    EXPECT_NEAR(dot(v.grid.origin, n), first, 1e-9);
    EXPECT_NEAR(dot(v.grid.indexToLps({0, 0, v.grid.dims[2] - 1.0}), n), last, 1e-9);
}

std::vector<std::string> names(std::size_t n) {
    std::vector<std::string> out;
    for (std::size_t k = 0; k < n; ++k)
        out.push_back("S" + std::to_string(k));
    return out;
}

std::string refusal(const Series& s) {
    try {
        (void)io::layoutSeries(s.slices, names(s.slices.size()), "folder");
    } catch (const InputError& e) {
        return e.what();
    }
    return {};
}

TEST(SeriesLayout, TiltedAndUnevenStacksAreOneLine) {
    const Series s = tiltedSeries(18.5, {40, 0, 1.1, 2.2, 5.0, 12.0, 13.1});
    const io::SeriesLayout l = io::layoutSeries(s.slices, names(s.slices.size()), "folder");
    EXPECT_EQ(l.order, (std::vector<std::size_t>{1, 2, 3, 4, 5, 6, 0}));
    EXPECT_TRUE(l.notices.empty());
}

TEST(SeriesLayout, TheSliceOffTheLineIsNamed) {
    // Among three slices either end could be the odd one; the untilted reading names the moved one.
    for (std::size_t moved : {0u, 1u, 2u}) {
        Series s = tiltedSeries(0, {0, 5, 10});
        s.slices[moved].position.x += 100;
        const std::string why = refusal(s);
        EXPECT_EQ(why.rfind("S" + std::to_string(moved) + " lies 100.0 mm off the line", 0), 0u)
            << why;
    }
    // In a tilted stack of 20, one slice 3 mm aside.
    Series t = tiltedSeries(
        12, {0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38});
    t.slices[7].position.x += 3;
    EXPECT_EQ(refusal(t).rfind("S7 lies 3.00 mm off the line", 0), 0u) << refusal(t);
    // Within half a millimetre: kept.
    t.slices[7].position.x -= 2.7;
    EXPECT_EQ(refusal(t), "");
}

TEST(SeriesLayout, TwoScansAreNotOneVolume) {
    // Interleaved stacks 30 mm apart: half the slices are off any one line.
    Series s = tiltedSeries(0, {0, 2.5, 5, 7.5, 10, 12.5, 15, 17.5});
    for (std::size_t k = 1; k < s.slices.size(); k += 2)
        s.slices[k].position.x += 30;
    EXPECT_NE(refusal(s).find("4 of 8 slices lie off the line"), std::string::npos) << refusal(s);
    // Two stacks at the same places.
    const Series twice = tiltedSeries(0, {0, 0, 5, 5, 10, 10, 15, 15});
    EXPECT_NE(refusal(twice).find("4 of the 4 slice positions hold more than one slice"),
              std::string::npos)
        << refusal(twice);
    // One place only: not a volume, and said so (no "nan mm").
    const Series one = tiltedSeries(0, {3, 3, 3, 3});
    EXPECT_NE(refusal(one).find("all 4 slices lie at one position"), std::string::npos)
        << refusal(one);
    // Two slices at one level but side by side.
    Series beside = tiltedSeries(0, {0, 5, 5, 10});
    beside.slices[2].position.y += 40;
    EXPECT_NE(refusal(beside).find("but 40.0 mm beside it"), std::string::npos) << refusal(beside);
}

TEST(SeriesLayout, OneDuplicateIsLeftOutWithANotice) {
    const Series s = tiltedSeries(0, {0, 5, 5, 10, 15, 20});
    const io::SeriesLayout l = io::layoutSeries(s.slices, names(s.slices.size()), "folder");
    EXPECT_EQ(l.order.size(), 5u);
    ASSERT_EQ(l.notices.size(), 1u);
    EXPECT_NE(l.notices[0].find("1 slice(s) at a position already taken were left out (S2)"),
              std::string::npos)
        << l.notices[0];
}

TEST(SeriesLayout, ResampledGridIsDecidedBeforeAllocating) {
    const Series s = tiltedSeries(18.5, {0, 1.1, 2.2, 5.0, 12.0, 13.1});
    const Grid g = io::resampledGrid(s.slices, s.columns, s.rows);
    const Volume v = io::resampleSlices(s.slices, s.stack, s.columns, s.rows);
    EXPECT_EQ(g.dims, v.grid.dims);
    EXPECT_TRUE(g.sameAs(v.grid, 1e-9));
    EXPECT_THROW(io::resampledGrid(s.slices, s.columns, s.rows, g.voxelCount() - 1), InputError);
}

}  // namespace
}  // namespace clearview
