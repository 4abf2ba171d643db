// The Segment Editor's core (segmentation/SegmentEditing.h, EditHistory.h) on an analytic phantom
// made here: spheres, a tube and a speck on an oblique, anisotropic grid. Each rule is checked
// against a plain, direct computation of what it means (voxel centres inside the analytic object,
// brute-force Euclidean distances, per-voxel projection into the scissors' polygon), on one thread
// and on several.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/Error.h"
#include "core/Parallel.h"
#include "segmentation/BitMask.h"
#include "segmentation/EditHistory.h"
#include "segmentation/SegmentEditing.h"

namespace clearview::seg {
// Failures print the masks' voxel counts and boxes.
void PrintTo(const BitMask& m, std::ostream* os) {
    *os << m.count() << " voxels";
    if (const auto b = maskBounds(m))
        *os << " in (" << b->lo[0] << "," << b->lo[1] << "," << b->lo[2] << ")-(" << b->hi[0] << ","
            << b->hi[1] << "," << b->hi[2] << ")";
}
}  // namespace clearview::seg

namespace clearview {
namespace {

using seg::BitMask;

constexpr double kPi = 3.14159265358979323846;

// A grid turned 20 degrees about L and 10 about S, voxels 0.8 x 0.7 x 1.5 mm, 100 voxels a row
// (not a multiple of 64: rows end inside a word).
Grid phantomGrid() {
    Grid g;
    g.dims = {100, 90, 60};
    g.spacing = {0.8, 0.7, 1.5};
    const double a = 20 * kPi / 180, b = 10 * kPi / 180;
    const Mat3 rx =
        Mat3::fromColumns({1, 0, 0}, {0, std::cos(a), std::sin(a)}, {0, -std::sin(a), std::cos(a)});
    const Mat3 rz =
        Mat3::fromColumns({std::cos(b), std::sin(b), 0}, {-std::sin(b), std::cos(b), 0}, {0, 0, 1});
    g.direction = rz * rx;
    g.origin = {-30, -25, -40};
    return g;
}

struct Sphere {
    Vec3 c;
    double r;
    bool contains(Vec3 p) const { return length(p - c) <= r; }
};
struct Tube {  // a cylinder from a to b of radius r
    Vec3 a, b;
    double r;
    bool contains(Vec3 p) const {
        const Vec3 d = b - a;
        const double t = dot(p - a, d) / dot(d, d);
        return t >= 0 && t <= 1 && length(p - (a + d * t)) <= r;
    }
};

struct Phantom {
    Volume volume;
    Grid grid;
    Vec3 centre;
    Sphere big, small, dense;    // big and small at 300 HU, dense at 600 HU
    Tube tube;                   // 200 HU
    std::array<int, 3> speck{};  // 2x2x1 voxels at 300 HU
};

Phantom makePhantom() {
    Phantom p;
    p.grid = phantomGrid();
    p.centre = p.grid.centerLps();
    auto at = [&](double i, double j, double k) { return p.grid.indexToLps({i, j, k}); };
    p.big = {at(30, 30, 25), 12};
    p.small = {at(75, 30, 25), 7};
    p.dense = {at(50, 65, 40), 8};
    p.tube = {at(15, 70, 8), at(85, 75, 50), 4};
    p.speck = {60, 10, 52};
    p.volume.grid = p.grid;
    p.volume.voxels.assign(p.grid.voxelCount(), -1000);
    for (int k = 0; k < p.grid.dims[2]; ++k)
        for (int j = 0; j < p.grid.dims[1]; ++j)
            for (int i = 0; i < p.grid.dims[0]; ++i) {
                const Vec3 x = at(i, j, k);
                int16_t& v = p.volume.voxels[p.grid.linearIndex(i, j, k)];
                if (p.big.contains(x) || p.small.contains(x))
                    v = 300;
                else if (p.dense.contains(x))
                    v = 600;
                else if (p.tube.contains(x))
                    v = 200;
            }
    for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di)
            p.volume.voxels[p.grid.linearIndex(p.speck[0] + di, p.speck[1] + dj, p.speck[2])] = 300;
    return p;
}

const Phantom& phantom() {
    static const Phantom p = makePhantom();
    return p;
}

BitMask maskWhere(const Grid& g, const std::function<bool(Vec3)>& inside) {
    BitMask m(g);
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i)
                if (inside(g.indexToLps({double(i), double(j), double(k)})))
                    m.set(i, j, k);
    return m;
}

std::array<int, 3> seedAt(const Grid& g, Vec3 lps) {
    const auto v = seg::voxelAt(g, lps);
    EXPECT_TRUE(v.has_value());
    return v.value_or(std::array<int, 3>{0, 0, 0});
}

// Every test runs on one thread and on two with the smallest grain (every loop split).
class SegmentEditing : public ::testing::TestWithParam<int> {
  protected:
    void SetUp() override { setWorkerThreads(GetParam(), GetParam() > 1 ? 1 : 1 << 17); }
    void TearDown() override { setWorkerThreads(0); }
};

TEST_P(SegmentEditing, ThresholdMatchesEveryVoxelAndRowTails) {
    const Phantom& p = phantom();
    std::mt19937 random(7);
    Volume v = p.volume;
    for (int16_t& x : v.voxels)
        x = int16_t(int(random() % 4000) - 2000);
    for (const seg::ValueRange r : {seg::ValueRange{-100.5, 250.2}, seg::ValueRange{-2000, -1999},
                                    seg::ValueRange{1999, 5000}, seg::ValueRange{10, 5}}) {
        const BitMask m = seg::threshold(v, r);
        std::size_t expected = 0;
        bool same = true;
        for (int k = 0; k < v.grid.dims[2]; ++k)
            for (int j = 0; j < v.grid.dims[1]; ++j)
                for (int i = 0; i < v.grid.dims[0]; ++i) {
                    const bool in = r.contains(v.at(i, j, k));
                    expected += in;
                    same = same && m.get(i, j, k) == in;
                }
        EXPECT_TRUE(same) << r.lo << ".." << r.hi;
        EXPECT_EQ(m.count(), expected) << r.lo << ".." << r.hi;  // nothing past a row's end
    }
}

TEST_P(SegmentEditing, ThresholdSeedAndIslandsReproduceEachObjectExactly) {
    const Phantom& p = phantom();
    const Grid& g = p.grid;
    const BitMask big = maskWhere(g, [&](Vec3 x) { return p.big.contains(x); });
    const BitMask small = maskWhere(g, [&](Vec3 x) { return p.small.contains(x); });
    const BitMask dense = maskWhere(g, [&](Vec3 x) { return p.dense.contains(x); });
    const BitMask tube = maskWhere(g, [&](Vec3 x) {
        return p.tube.contains(x) && !p.big.contains(x) && !p.small.contains(x) &&
               !p.dense.contains(x);
    });
    ASSERT_GT(big.count(), 8000u);
    ASSERT_GT(small.count(), 1500u);
    ASSERT_GT(tube.count(), 3000u);

    const BitMask at300 = seg::threshold(p.volume, {250, 350});
    EXPECT_EQ(at300.count(), big.count() + small.count() + 4);
    // Seeded: the object under the seed, and nothing of the others at the same value.
    EXPECT_EQ(seg::keepConnected(at300, seedAt(g, p.big.c)), big);
    EXPECT_EQ(seg::keepConnected(at300, seedAt(g, p.small.c)), small);
    EXPECT_EQ(seg::keepConnected(seg::threshold(p.volume, {550, 650}), seedAt(g, p.dense.c)),
              dense);
    const Vec3 midTube = (p.tube.a + p.tube.b) * 0.5;
    EXPECT_EQ(seg::keepConnected(seg::threshold(p.volume, {150, 250}), seedAt(g, midTube)), tube);
    // Largest: the big sphere; small islands: the 4-voxel speck goes, both spheres stay.
    EXPECT_EQ(seg::keepLargestIsland(at300), big);
    BitMask spheres = big;
    seg::unite(spheres, small);
    const double speckMl = 4 * seg::voxelMl(g);
    EXPECT_EQ(seg::removeSmallIslands(at300, speckMl * 1.01), spheres);
    EXPECT_EQ(seg::removeSmallIslands(at300, speckMl * 0.99), at300);
    const std::vector<seg::Island> list = seg::islands(at300);
    ASSERT_EQ(list.size(), 3u);
    EXPECT_EQ(list[0].voxels, big.count());
    EXPECT_EQ(list[1].voxels, small.count());
    EXPECT_EQ(list[2].voxels, 4u);
    EXPECT_EQ(seg::keepConnected(at300, list[2].firstVoxel).count(), 4u);
    // Seed outside the segment or the volume.
    EXPECT_THROW(seg::keepConnected(at300, seedAt(g, p.centre + Vec3{0, 0, 1})), InputError);
    EXPECT_FALSE(seg::voxelAt(g, g.indexToLps({-0.6, 3, 3})).has_value());
    EXPECT_FALSE(seg::voxelAt(g, g.indexToLps({3, 3, 59.6})).has_value());
    EXPECT_TRUE(seg::voxelAt(g, g.indexToLps({-0.4, 3, 59.4})).has_value());
}

TEST_P(SegmentEditing, ConnectivityOfDiagonalNeighbours) {
    Grid g;
    g.dims = {70, 5, 5};
    BitMask m(g);
    m.set(64, 1, 1);
    m.set(65, 2, 2);  // corner to corner with the first
    m.set(63, 2, 1);  // edge to edge with the first (i and j differ)
    EXPECT_EQ(seg::islands(m, seg::Connectivity::Full).size(), 1u);
    EXPECT_EQ(seg::islands(m, seg::Connectivity::Faces).size(), 3u);
    EXPECT_EQ(seg::keepConnected(m, {65, 2, 2}, seg::Connectivity::Full).count(), 3u);
    EXPECT_EQ(seg::keepConnected(m, {65, 2, 2}, seg::Connectivity::Faces).count(), 1u);
}

double ballMl(double r) {
    return 4.0 / 3.0 * kPi * r * r * r / 1000;
}

// Spheres of 16 and 24 mm on voxels of 0.8 x 0.7 x 1.5 mm, grown and shrunk by 2 mm: the volume
// of the spheres of 18 and 14 (26 and 22) mm within 3 %. (Of 12 mm the voxels are too coarse
// for 3 %: grown +1.9 %, shrunk -3.9 %.)
TEST_P(SegmentEditing, MarginOfTwoMillimetresGivesTheAnalyticVolume) {
    const Phantom& p = phantom();
    const double ml = seg::voxelMl(p.grid);
    for (const double r : {16.0, 24.0}) {
        const Sphere sphere{p.centre, r};
        const BitMask ball = maskWhere(p.grid, [&](Vec3 x) { return sphere.contains(x); });
        EXPECT_NEAR(double(ball.count()) * ml / ballMl(r), 1, 0.01);
        const BitMask grown = seg::margin(ball, 2), shrunk = seg::margin(ball, -2);
        EXPECT_NEAR(double(grown.count()) * ml / ballMl(r + 2), 1, 0.03) << r;
        EXPECT_NEAR(double(shrunk.count()) * ml / ballMl(r - 2), 1, 0.03) << r;
        EXPECT_EQ(seg::margin(ball, 0), ball);
        // The shells inside and outside, and the inside shell filled again.
        const BitMask shell = seg::hollow(ball, 2, seg::ShellSide::Inside);
        EXPECT_EQ(shell.count(), ball.count() - shrunk.count());
        EXPECT_EQ(seg::fillHoles(shell), ball);
        EXPECT_EQ(seg::hollow(ball, 2, seg::ShellSide::Outside).count(),
                  grown.count() - ball.count());
    }
}

// On a small grid: the margin is exactly "within MM of the segment's surface" (grow) and "more
// than MM from it, the volume's edge being outside" (shrink), the surface halfway between voxels.
TEST_P(SegmentEditing, MarginIsExactEuclideanDistance) {
    Grid g;
    g.dims = {23, 19, 11};
    g.spacing = {0.9, 0.6, 1.7};
    BitMask m(g);
    std::mt19937 random(3);
    for (int n = 0; n < 40; ++n)
        m.set(int(random() % 23), int(random() % 19), int(random() % 11));
    for (int k = 3; k < 9; ++k)
        for (int j = 0; j < 12; ++j)
            for (int i = 2; i < 14; ++i)
                m.set(i, j, k);
    // Between centres, less half the finest spacing (the surface halfway between voxels).
    auto mm = [&](int i, int j, int k, int a, int b, int c) {
        return std::sqrt(std::pow((i - a) * g.spacing.x, 2) + std::pow((j - b) * g.spacing.y, 2) +
                         std::pow((k - c) * g.spacing.z, 2)) -
               0.3;
    };
    for (const double r : {1.75, 2.45, 3.41}) {
        const BitMask grown = seg::margin(m, r), shrunk = seg::margin(m, -r);
        for (int k = 0; k < g.dims[2]; ++k)
            for (int j = 0; j < g.dims[1]; ++j)
                for (int i = 0; i < g.dims[0]; ++i) {
                    double toIn = 1e9, toOut = 1e9;
                    for (int c = -1; c <= g.dims[2]; ++c)
                        for (int b = -1; b <= g.dims[1]; ++b)
                            for (int a = -1; a <= g.dims[0]; ++a) {
                                const bool in = m.contains({a, b, c}) && m.get(a, b, c);
                                (in ? toIn : toOut) =
                                    std::min(in ? toIn : toOut, mm(i, j, k, a, b, c));
                            }
                    ASSERT_EQ(grown.get(i, j, k), toIn <= r)
                        << i << "," << j << "," << k << " r " << r;
                    ASSERT_EQ(shrunk.get(i, j, k), m.get(i, j, k) && toOut > r)
                        << i << "," << j << "," << k << " r " << r;
                }
    }
}

TEST_P(SegmentEditing, SmoothingRemovesSpikesAndClosesGaps) {
    const Phantom& p = phantom();
    const Grid& g = p.grid;
    BitMask ball = maskWhere(g, [&](Vec3 x) { return p.big.contains(x); });
    // A spike one voxel thick out of the ball, and a cut through it one slice thick.
    BitMask spiky = ball;
    const auto c = seedAt(g, p.big.c);
    for (int i = c[0]; i < c[0] + 25; ++i)
        spiky.set(i, c[1], c[2]);
    BitMask cut = ball;
    for (int j = 0; j < g.dims[1]; ++j)
        for (int i = 0; i < g.dims[0]; ++i)
            cut.set(i, j, c[2], false);
    const BitMask opened = seg::smooth(spiky, seg::Smoothing::Opening, 1.6);
    EXPECT_FALSE(opened.get(c[0] + 22, c[1], c[2]));  // the spike is gone
    EXPECT_TRUE(opened.get(c[0], c[1], c[2]));
    const BitMask closed = seg::smooth(cut, seg::Smoothing::Closing, 2);
    EXPECT_TRUE(closed.get(c[0], c[1], c[2]));  // the cut is closed
    BitMask left = cut;
    seg::subtract(left, closed);
    EXPECT_EQ(left.count(), 0u) << "closing only adds";
    const BitMask med = seg::smooth(spiky, seg::Smoothing::Median, 1);
    EXPECT_FALSE(med.get(c[0] + 22, c[1], c[2]));
    EXPECT_TRUE(med.get(c[0], c[1], c[2]));
    EXPECT_NEAR(double(med.count()) / double(ball.count()), 1, 0.03);
}

// The scissors' region against a per-voxel projection into the polygon (even-odd rule): a
// non-convex polygon along an oblique parallel direction, and through a pinhole eye.
bool insidePolygon2d(const std::vector<std::array<double, 2>>& poly, double x, double y) {
    bool in = false;
    for (std::size_t a = 0, b = poly.size() - 1; a < poly.size(); b = a++) {
        const auto& pa = poly[a];
        const auto& pb = poly[b];
        if ((pa[1] > y) != (pb[1] > y) &&
            x < pa[0] + (pb[0] - pa[0]) * (y - pa[1]) / (pb[1] - pa[1]))
            in = !in;
    }
    return in;
}

TEST_P(SegmentEditing, ScissorsRemoveExactlyThePolygonsPrism) {
    const Phantom& p = phantom();
    const Grid& g = p.grid;
    // An L-shaped polygon with a notch in a plane through the centre, normal (0.3, -0.2, 1).
    const Vec3 n = normalize(Vec3{0.3, -0.2, 1});
    const Vec3 u = normalize(cross(n, Vec3{0, 1, 0})), w = cross(n, u);
    const std::vector<std::array<double, 2>> flat = {{-21.3, -17.7}, {18.9, -16.1}, {19.7, 3.3},
                                                     {1.1, 4.9},     {-2.9, 21.7},  {-20.1, 19.3}};
    std::vector<Vec3> poly;
    poly.reserve(flat.size());
    for (const auto& q : flat)
        poly.push_back(p.centre + u * q[0] + w * q[1]);
    for (const bool pinhole : {false, true}) {
        seg::ScissorsShape shape;
        shape.polygonLps = poly;
        shape.direction = normalize(n + u * 0.4);
        if (pinhole)
            shape.eye = p.centre + n * 150 + u * 12;
        const BitMask region = seg::scissorsRegion(g, shape);
        std::size_t expected = 0;
        for (int k = 0; k < g.dims[2]; ++k)
            for (int j = 0; j < g.dims[1]; ++j)
                for (int i = 0; i < g.dims[0]; ++i) {
                    const Vec3 x = g.indexToLps({double(i), double(j), double(k)});
                    bool in = false;
                    Vec3 q;
                    if (pinhole) {
                        const double t = dot(n, p.centre - *shape.eye) / dot(n, x - *shape.eye);
                        q = *shape.eye + (x - *shape.eye) * t;
                        in = t > 0;
                    } else {
                        q = x + shape.direction * (dot(n, p.centre - x) / dot(n, shape.direction));
                        in = true;
                    }
                    in = in && insidePolygon2d(flat, dot(q - p.centre, u), dot(q - p.centre, w));
                    expected += in;
                    ASSERT_EQ(region.get(i, j, k), in)
                        << (pinhole ? "pinhole " : "parallel ") << i << "," << j << "," << k;
                }
        EXPECT_GT(expected, 20000u);
        // Cutting the big sphere removes exactly its voxels in the prism, keeps the rest.
        const BitMask ball = maskWhere(g, [&](Vec3 x) { return p.big.contains(x); });
        BitMask cut = ball;
        seg::erase(cut, region);
        BitMask inPrism = ball;
        seg::intersect(inPrism, region);
        EXPECT_GT(inPrism.count(), 0u);
        EXPECT_EQ(cut.count(), ball.count() - inPrism.count());
        BitMask back = cut;
        seg::unite(back, inPrism);
        EXPECT_EQ(back, ball);
    }
    EXPECT_THROW(seg::scissorsRegion(g, {{p.centre, p.centre + Vec3{1, 0, 0}}, {0, 0, 1}, {}}),
                 InputError);
}

TEST_P(SegmentEditing, BrushesCoverTheirVoxelCentres) {
    const Phantom& p = phantom();
    const Grid& g = p.grid;
    const seg::Brush sphere{p.centre + Vec3{0.3, -0.2, 0.1}, 6.5, std::nullopt};
    EXPECT_EQ(seg::brushRegion(g, sphere),
              maskWhere(g, [&](Vec3 x) { return length(x - sphere.centerLps) <= 6.5; }));
    // A disc in the grid's k plane covers one slice.
    const Vec3 normal = g.direction.column(2);
    const seg::Brush disc{g.indexToLps({40, 40, 20.2}), 8.03, normal};
    const BitMask d = seg::brushRegion(g, disc);
    const auto box = seg::maskBounds(d);
    ASSERT_TRUE(box.has_value());
    EXPECT_EQ(box->lo[2], 20);
    EXPECT_EQ(box->hi[2], 20);
    EXPECT_EQ(d, maskWhere(g, [&](Vec3 x) {
                  const Vec3 r = x - disc.centerLps;
                  const double along = dot(r, normal);
                  return std::abs(along) <= 0.75 && length(r - normal * along) <= 8.03;
              }));
    // A dab painted into a mask equals the region; erased, it is gone.
    BitMask m(g);
    seg::paintBrush(m, sphere, false);
    EXPECT_EQ(m, seg::brushRegion(g, sphere));
    seg::paintBrush(m, disc, true);
    BitMask expected = seg::brushRegion(g, sphere);
    seg::subtract(expected, d);
    EXPECT_EQ(m, expected);
}

TEST_P(SegmentEditing, MaskingKeepsEditsWithinSegmentAndValues) {
    const Phantom& p = phantom();
    const Grid& g = p.grid;
    const BitMask ball = maskWhere(g, [&](Vec3 x) { return p.big.contains(x); });
    const seg::Brush brush{p.big.c, 10, std::nullopt};
    // Paint only where the value is 250..350 HU (the big sphere) and within `ball`'s left half.
    BitMask leftHalf = ball;
    const auto c = seedAt(g, p.big.c);
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = c[0]; i < g.dims[0]; ++i)
                leftHalf.set(i, j, k, false);
    const seg::EditMask within{&leftHalf, &p.volume, seg::ValueRange{250, 350}};
    BitMask m(g);
    seg::paintBrush(m, brush, false, within);
    BitMask expected = seg::brushRegion(g, brush);
    seg::intersect(expected, leftHalf);
    EXPECT_GT(expected.count(), 100u);
    EXPECT_EQ(m, expected);
    // applyEdit: a whole new result takes effect only where editable.
    BitMask target = ball, result(g);
    seg::applyEdit(target, result, seg::EditMask{&leftHalf, nullptr, std::nullopt});
    BitMask rest = ball;
    seg::subtract(rest, leftHalf);
    EXPECT_EQ(target, rest);
}

TEST_P(SegmentEditing, UndoAndRedoRestoreEveryStepAtAtMostOneBitAVoxel) {
    const Phantom& p = phantom();
    const Grid& g = p.grid;
    BitMask a = seg::threshold(p.volume, {250, 350}), b(g);
    const std::vector<BitMask> startA{a};
    seg::EditHistory history;
    std::vector<std::pair<BitMask, BitMask>> states{{a, b}};
    auto step = [&](const std::string& what, const std::function<void()>& edit) {
        const BitMask beforeA = a, beforeB = b;
        edit();
        history.record(
            {what,
             {{1, seg::MaskDiff::between(beforeA, a)}, {2, seg::MaskDiff::between(beforeB, b)}}});
        states.emplace_back(a, b);
    };
    step("Paint", [&] { seg::paintBrush(a, {p.centre, 4, std::nullopt}, false); });
    step("Islands", [&] { a = seg::keepLargestIsland(a); });
    step("Grow", [&] { b = seg::margin(a, 3); });
    step("Threshold", [&] { seg::thresholdInto(p.volume, {-2000, 5000}, b); });
    ASSERT_EQ(history.steps(), 4u);
    auto maskOf = [&](int id) -> BitMask& { return id == 1 ? a : b; };
    // Memory: a brush stroke is held as a few runs; the whole-volume threshold as at most one
    // bit a voxel.
    std::size_t bytes = 0;
    for (std::size_t s = states.size() - 1; s > 0; --s) {
        EXPECT_EQ(history.undoText().empty(), false);
        history.undo(maskOf);
        EXPECT_EQ(a, states[s - 1].first) << "undo to step " << s - 1;
        EXPECT_EQ(b, states[s - 1].second) << "undo to step " << s - 1;
    }
    EXPECT_FALSE(history.canUndo());
    for (std::size_t s = 1; s < states.size(); ++s) {
        history.redo(maskOf);
        EXPECT_EQ(a, states[s].first);
        EXPECT_EQ(b, states[s].second);
    }
    bytes = history.bytes();
    EXPECT_LE(bytes, 4 * (g.voxelCount() / 8 + std::size_t(2 * g.dims[1] * g.dims[2]) + 1024))
        << "at most one bit a voxel per step and segment";
    const seg::MaskDiff paintDiff = seg::MaskDiff::between(startA[0], states[1].first);
    EXPECT_TRUE(paintDiff.heldAsRuns());
    EXPECT_LT(paintDiff.bytes(), 2000u);
    const seg::MaskDiff everything = seg::MaskDiff::between(states[3].second, states[4].second);
    EXPECT_LE(everything.bytes(), everything.boxVoxels() / 8);
    // A new step after an undo drops the redo; forgetting a segment keeps the other's steps.
    history.undo(maskOf);
    step("Erase", [&] { seg::paintBrush(a, {p.big.c, 3, std::nullopt}, true); });
    EXPECT_FALSE(history.canRedo());
    history.forget(2);
    EXPECT_EQ(history.steps(), 3u);  // paint, islands, erase: the grow changed only segment 2
    history.undo(maskOf);
    EXPECT_EQ(a, states[3].first);
}

INSTANTIATE_TEST_SUITE_P(Threads, SegmentEditing, ::testing::Values(1, 2));

}  // namespace
}  // namespace clearview
