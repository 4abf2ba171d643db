// Segment preparation on several threads (core/Parallel.h): the label boxes of one pass
// over the map, the smoothed indicator and the signed distance field come out bit for bit as on
// one thread, whatever the split, and agree with plain, direct computations.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>

#include "core/Error.h"
#include "core/Parallel.h"
#include "segmentation/LabelOps.h"
#include "segmentation/SignedDistance.h"
#include "segmentation/SmoothedIndicator.h"

namespace clearview {
namespace {

// Organ-like blobs on an anisotropic grid: two ellipsoids, a slab cut by the map's edge, a thin
// sheet on two slices, a single voxel, and an overlapping segment in a second layer.
LabelMap organMap() {
    LabelMap m;
    m.grid.dims = {47, 38, 29};
    m.grid.spacing = {0.8, 0.8, 2.5};
    m.grid.origin = {-20, 3, 100};
    m.sourcePath = "organs.nii.gz";
    m.labels.assign(m.grid.voxelCount(), 0);
    m.moreLayers.assign(1, std::vector<uint16_t>(m.grid.voxelCount(), 0));
    auto inEllipsoid = [](int i, int j, int k, double ci, double cj, double ck, double ri,
                          double rj, double rk) {
        const double x = (i - ci) / ri, y = (j - cj) / rj, z = (k - ck) / rk;
        return x * x + y * y + z * z <= 1;
    };
    for (int k = 0; k < m.grid.dims[2]; ++k)
        for (int j = 0; j < m.grid.dims[1]; ++j)
            for (int i = 0; i < m.grid.dims[0]; ++i) {
                const std::size_t n = m.grid.linearIndex(i, j, k);
                if (inEllipsoid(i, j, k, 15, 18, 14, 11, 9, 7))
                    m.labels[n] = 5;
                else if (inEllipsoid(i, j, k, 34, 12, 9, 6, 5, 4))
                    m.labels[n] = 11;
                else if (i >= 40 && j >= 25 && k >= 20)
                    m.labels[n] = 300;  // runs into the map's corner
                else if ((k == 3 || k == 4) && i >= 5 && i < 30 && j >= 30 && j < 34)
                    m.labels[n] = 2;
                if (inEllipsoid(i, j, k, 20, 20, 16, 6, 6, 3))
                    m.moreLayers[0][n] = 9;  // overlaps label 5
            }
    m.labels[m.grid.linearIndex(2, 2, 27)] = 17;
    m.segments = {{2, "sheet", {}},   {5, "liver", {}},   {9, "lesion", {}},
                  {11, "kidney", {}}, {17, "single", {}}, {300, "corner", {}}};
    return m;
}

const std::vector<std::vector<int>> kSegments = {{2}, {5}, {9}, {11}, {17}, {300}, {5, 9}, {2, 11}};

struct Prepared {
    seg::LabelExtents extents;
    std::vector<Volume> indicators;
    std::vector<seg::SignedDistanceField> distances;
};

Prepared prepareAll(const LabelMap& m) {
    Prepared p;
    p.extents = seg::labelExtents(m);
    for (const auto& labels : kSegments) {
        p.indicators.push_back(seg::smoothedIndicator(m, p.extents, labels));
        p.distances.push_back(seg::signedDistance(m, p.extents, labels, 12));
    }
    return p;
}

class SegmentPrep : public ::testing::Test {
  protected:
    void TearDown() override { setWorkerThreads(0); }
};

TEST_F(SegmentPrep, ThreadsGiveTheSerialResultBitForBit) {
    const LabelMap m = organMap();
    setWorkerThreads(1);
    const Prepared serial = prepareAll(m);
    for (int threads : {2, 3, 7}) {
        setWorkerThreads(threads, 1);  // split even these small fields
        const Prepared p = prepareAll(m);
        for (std::size_t l = 1; l < serial.extents.size(); ++l) {
            ASSERT_EQ(p.extents[l].voxels, serial.extents[l].voxels) << l;
            ASSERT_EQ(p.extents[l].box.lo, serial.extents[l].box.lo) << l;
            ASSERT_EQ(p.extents[l].box.hi, serial.extents[l].box.hi) << l;
        }
        for (std::size_t s = 0; s < kSegments.size(); ++s) {
            EXPECT_EQ(p.indicators[s].grid.dims, serial.indicators[s].grid.dims);
            EXPECT_EQ(p.indicators[s].voxels, serial.indicators[s].voxels)
                << threads << " threads, segment " << s;
            const auto& a = p.distances[s].mm;
            const auto& b = serial.distances[s].mm;
            ASSERT_EQ(a.size(), b.size());
            EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0)
                << threads << " threads, segment " << s;
        }
    }
}

TEST_F(SegmentPrep, ExtentsAreTheCountsAndBoxesOfEachLabel) {
    const LabelMap m = organMap();
    setWorkerThreads(2, 1);
    const seg::LabelExtents e = seg::labelExtents(m);
    ASSERT_EQ(e.size(), 65536u);
    const auto stats = seg::segmentStats(m);
    for (const seg::SegmentStats& s : stats) {
        EXPECT_EQ(e[std::size_t(s.value)].voxels, s.voxels) << s.value;
        const seg::IndexBox direct = seg::segmentBounds(m, seg::labelSet({s.value}), {s.value});
        EXPECT_EQ(e[std::size_t(s.value)].box.lo, direct.lo) << s.value;
        EXPECT_EQ(e[std::size_t(s.value)].box.hi, direct.hi) << s.value;
    }
    EXPECT_EQ(e[300].box.hi, (std::array<int, 3>{46, 37, 28}));
    EXPECT_EQ(e[17].voxels, 1u);
    EXPECT_EQ(e[4].voxels, 0u);
    // Several labels: the union of their boxes, as segmentBounds reads it from the voxels.
    const seg::IndexBox both = seg::segmentBounds(m, e, {2, 11});
    const seg::IndexBox direct = seg::segmentBounds(m, seg::labelSet({2, 11}), {2, 11});
    EXPECT_EQ(both.lo, direct.lo);
    EXPECT_EQ(both.hi, direct.hi);
    EXPECT_THROW(seg::segmentBounds(m, e, {4, 70000}), InputError);
    EXPECT_THROW(seg::smoothedIndicator(m, e, {4}), InputError);
    EXPECT_THROW(seg::signedDistance(m, e, {4}), InputError);
}

TEST_F(SegmentPrep, SharedExtentsGiveWhatEachSegmentAloneGives) {
    const LabelMap m = organMap();
    const seg::LabelExtents e = seg::labelExtents(m);
    for (const auto& labels : kSegments) {
        EXPECT_EQ(seg::smoothedIndicator(m, e, labels).voxels,
                  seg::smoothedIndicator(m, labels).voxels);
        EXPECT_EQ(seg::signedDistance(m, e, labels).mm, seg::signedDistance(m, labels).mm);
    }
}

TEST_F(SegmentPrep, OneScratchForManySegmentsGivesWhatEachAloneGives) {
    const LabelMap m = organMap();
    const seg::LabelExtents e = seg::labelExtents(m);
    seg::Scratch scratch;
    // Whatever earlier work left in the float buffers must never show: NaN there first (it would
    // make the comparisons below fail wherever it leaked).
    for (int slot : {0, 1}) {
        std::vector<float>& junk = scratch.floats(slot, 200000);
        std::fill(junk.begin(), junk.end(), std::numeric_limits<float>::quiet_NaN());
    }
    // Forward and back: each segment after larger and after smaller ones.
    std::vector<std::vector<int>> order = kSegments;
    order.insert(order.end(), kSegments.rbegin(), kSegments.rend());
    for (const auto& labels : order) {
        const Volume withScratch = seg::smoothedIndicator(m, e, labels, scratch);
        const Volume alone = seg::smoothedIndicator(m, e, labels);
        EXPECT_EQ(withScratch.grid.dims, alone.grid.dims);
        EXPECT_EQ(withScratch.voxels, alone.voxels) << labels.front();
        const seg::SignedDistanceField d = seg::signedDistance(m, e, labels, scratch, 12);
        const seg::SignedDistanceField dAlone = seg::signedDistance(m, e, labels, 12);
        EXPECT_EQ(d.grid.dims, dAlone.grid.dims);
        EXPECT_EQ(d.mm, dAlone.mm) << labels.front();
    }
}

// The indicator against a plain separable Gaussian worked voxel by voxel (taps -r..r in order,
// clamped at the crop's edges), with sigma narrowed on thin axes as documented, then levelled:
// each value raised to a power (0 and 1 stay), the level it takes to 0.5 changing slowly from
// voxel to voxel.
TEST_F(SegmentPrep, IndicatorIsThePlainSeparableGaussianLevelled) {
    const LabelMap m = organMap();
    setWorkerThreads(2, 1);
    int compared = 0;  // pairs of neighbours whose levels were compared
    for (const auto& labels : kSegments) {
        const Volume got = seg::smoothedIndicator(m, labels, 1.0, 4);
        const std::array<int, 3> d = got.grid.dims;
        const seg::IndexBox box = seg::segmentBounds(m, seg::labelSet(labels), labels);
        std::vector<float> f(got.voxels.size(), 0.0f);
        const Vec3 startIndex = m.grid.lpsToIndex(got.grid.origin);
        const std::array<int, 3> start{int(std::lround(startIndex.x)),
                                       int(std::lround(startIndex.y)),
                                       int(std::lround(startIndex.z))};
        const std::vector<bool> wanted = seg::labelSet(labels);
        for (int k = 0; k < d[2]; ++k)
            for (int j = 0; j < d[1]; ++j)
                for (int i = 0; i < d[0]; ++i) {
                    const int si = start[0] + i, sj = start[1] + j, sk = start[2] + k;
                    if (si >= 0 && sj >= 0 && sk >= 0 && si < m.grid.dims[0] &&
                        sj < m.grid.dims[1] && sk < m.grid.dims[2] &&
                        m.carries(m.grid.linearIndex(si, sj, sk), wanted))
                        f[got.grid.linearIndex(i, j, k)] = 1;
                }
        for (int axis = 0; axis < 3; ++axis) {
            const double s = std::min(1.0, (box.hi[axis] - box.lo[axis] + 1) / 4.0);
            const int r = std::max(1, int(std::ceil(3 * s)));
            std::vector<float> w(std::size_t(2 * r + 1));
            float sum = 0;
            for (int t = -r; t <= r; ++t)
                sum += w[std::size_t(t + r)] = float(std::exp(-0.5 * t * t / (s * s)));
            for (float& x : w)
                x /= sum;
            std::vector<float> g(f.size());
            for (int k = 0; k < d[2]; ++k)
                for (int j = 0; j < d[1]; ++j)
                    for (int i = 0; i < d[0]; ++i) {
                        std::array<int, 3> at{i, j, k};
                        float acc = 0;
                        for (int t = -r; t <= r; ++t) {
                            std::array<int, 3> q = at;
                            q[std::size_t(axis)] =
                                std::clamp(at[std::size_t(axis)] + t, 0, d[std::size_t(axis)] - 1);
                            acc +=
                                w[std::size_t(t + r)] * f[got.grid.linearIndex(q[0], q[1], q[2])];
                        }
                        g[got.grid.linearIndex(i, j, k)] = acc;
                    }
            f.swap(g);
        }
        // The level at each voxel: the value of the plain Gaussian that became 0.5 there.
        std::vector<double> level(f.size(), -1);
        for (std::size_t n = 0; n < f.size(); ++n) {
            const double plain = std::clamp(double(f[n]), 0.0, 1.0), u = got.voxels[n] / 32767.0;
            if (plain == 0 || plain == 1) {
                ASSERT_EQ(u, plain) << "segment " << labels.front() << " voxel " << n;
                continue;
            }
            if (plain < 0.02 || plain > 0.98 || u < 0.02 || u > 0.98)
                continue;  // too near 0 or 1 for the int16 to tell the power
            level[n] = std::exp(std::log(0.5) * std::log(plain) / std::log(u));
            ASSERT_GT(level[n], 0.009) << "segment " << labels.front() << " voxel " << n;
            ASSERT_LT(level[n], 0.991) << "segment " << labels.front() << " voxel " << n;
        }
        for (int k = 0; k < d[2]; ++k)
            for (int j = 0; j < d[1]; ++j)
                for (int i = 0; i + 1 < d[0]; ++i) {
                    const double a = level[got.grid.linearIndex(i, j, k)],
                                 b = level[got.grid.linearIndex(i + 1, j, k)];
                    if (a < 0 || b < 0)
                        continue;
                    ++compared;
                    ASSERT_LT(std::abs(a - b), 0.12)
                        << "segment " << labels.front() << " at " << i << "," << j << "," << k;
                }
    }
    EXPECT_GT(compared, 1000);
}

// The distance field against the brute-force distance to the nearest of the surface's crossings
// of the edges between voxel centres (0.5 of the segment's indicator): never farther than 0.15
// mm, nearer by no more than the gaps between crossings allow (each crossing stands for a
// disc of surface half a voxel wide); negative exactly where the indicator holds the voxel centre.
TEST_F(SegmentPrep, DistanceIsToTheNearestCrossingOfTheSurface) {
    const LabelMap m = organMap();
    setWorkerThreads(2, 1);
    double worstFar = 0, worstNear = 0;
    for (const auto& labels : std::vector<std::vector<int>>{{11}, {2}, {5, 9}}) {
        const seg::SignedDistanceField f = seg::signedDistance(m, labels, 6);
        const Volume u = seg::smoothedIndicator(m, labels);
        const Grid& g = u.grid;
        const double level = 0.5 * kIndicatorOne;
        std::vector<Vec3> crossings;
        for (int k = 0; k < g.dims[2]; ++k)
            for (int j = 0; j < g.dims[1]; ++j)
                for (int i = 0; i < g.dims[0]; ++i)
                    for (int a = 0; a < 3; ++a) {
                        std::array<int, 3> q{i, j, k};
                        ++q[std::size_t(a)];
                        if (q[std::size_t(a)] >= g.dims[a])
                            continue;
                        const double v0 = u.at(i, j, k), v1 = u.at(q[0], q[1], q[2]);
                        if ((v0 >= level) == (v1 >= level))
                            continue;
                        Vec3 p{double(i), double(j), double(k)};
                        p[a] += (level - v0) / (v1 - v0);
                        crossings.push_back(g.indexToLps(p));
                    }
        ASSERT_FALSE(crossings.empty());
        const double gap = std::max({m.grid.spacing.x, m.grid.spacing.y, m.grid.spacing.z});
        const std::array<int, 3> d = f.grid.dims;
        for (std::size_t n = 0; n < f.mm.size(); n += 7) {
            const int i = int(n % std::size_t(d[0])),
                      j = int(n / std::size_t(d[0]) % std::size_t(d[1])),
                      k = int(n / (std::size_t(d[0]) * std::size_t(d[1])));
            const Vec3 p = f.grid.indexToLps({double(i), double(j), double(k)});
            double best = std::numeric_limits<double>::infinity();
            for (const Vec3& c : crossings)
                best = std::min(best, length(p - c));
            const Vec3 at = g.lpsToIndex(p);
            const std::array<int, 3> ui{int(std::lround(at.x)), int(std::lround(at.y)),
                                        int(std::lround(at.z))};
            const bool in = ui[0] >= 0 && ui[1] >= 0 && ui[2] >= 0 && ui[0] < g.dims[0] &&
                            ui[1] < g.dims[1] && ui[2] < g.dims[2] &&
                            u.at(ui[0], ui[1], ui[2]) >= level;
            ASSERT_EQ(f.mm[n] < 0, in) << "segment " << labels.front() << " voxel " << n;
            const double got = std::abs(f.mm[n]);
            worstFar = std::max(worstFar, got - best);
            worstNear = std::max(worstNear, best - got);
            ASSERT_LE(got, best + 0.15) << "segment " << labels.front() << " voxel " << n;
            ASSERT_GE(got, best - 0.5 * gap) << "segment " << labels.front() << " voxel " << n;
        }
    }
    std::printf("against the crossings: at most %.3f mm farther, %.3f mm nearer\n", worstFar,
                worstNear);
}

// A field stops one voxel past the map's edges; within the map its values are those of the field
// over the whole margin, which the same map padded with background gives (two segments run into
// its corners, one is a single voxel by the map's edge), to 0.3 of the coarsest spacing: the
// nearest of the voxels at the ends of crossing edges may be another one on another crop (a tie
// kept the other way), and where the surface bends round the map's corner a crossing may lie
// past the field's ring.
TEST_F(SegmentPrep, DistanceFieldStopsPastTheMapWithTheSameValues) {
    LabelMap m = organMap();
    double worst = 0;
    for (int k = 0; k < 3; ++k)  // and a block in the map's first corner
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 5; ++i)
                m.labels[m.grid.linearIndex(i, j, k)] = 400;
    m.segments.push_back({400, "first corner", {}});
    constexpr int kPad = 30;  // more than 40 mm / 2.5 mm and 40 mm / 0.8 mm in each direction
    LabelMap padded = m;
    padded.grid.dims = {m.grid.dims[0] + 2 * kPad + 40, m.grid.dims[1] + 2 * kPad + 40,
                        m.grid.dims[2] + 2 * kPad};
    padded.grid.origin = m.grid.indexToLps({-kPad - 20.0, -kPad - 20.0, -double(kPad)});
    padded.labels.assign(padded.grid.voxelCount(), 0);
    padded.moreLayers.assign(1, std::vector<uint16_t>(padded.grid.voxelCount(), 0));
    const std::array<int, 3> shift{kPad + 20, kPad + 20, kPad};
    for (int k = 0; k < m.grid.dims[2]; ++k)
        for (int j = 0; j < m.grid.dims[1]; ++j)
            for (int i = 0; i < m.grid.dims[0]; ++i) {
                const std::size_t from = m.grid.linearIndex(i, j, k),
                                  to = padded.grid.linearIndex(i + shift[0], j + shift[1],
                                                               k + shift[2]);
                padded.labels[to] = m.labels[from];
                padded.moreLayers[0][to] = m.moreLayers[0][from];
            }
    for (const auto& labels : std::vector<std::vector<int>>{{300}, {400}, {5, 9}, {17}}) {
        const seg::SignedDistanceField f = seg::signedDistance(m, labels, 40);
        const seg::SignedDistanceField whole = seg::signedDistance(padded, labels, 40);
        const Vec3 s0 = m.grid.lpsToIndex(f.grid.origin);
        for (int a = 0; a < 3; ++a) {
            EXPECT_GE(s0[a], -1 - 1e-9) << "axis " << a;
            EXPECT_LE(s0[a] + f.grid.dims[a] - 1, m.grid.dims[a] + 1e-9) << "axis " << a;
            EXPECT_LT(f.grid.dims[a], whole.grid.dims[a]) << "axis " << a << ": not clipped";
        }
        const Vec3 w0 = whole.grid.lpsToIndex(f.grid.origin);
        const std::array<int, 3> at{int(std::lround(w0.x)), int(std::lround(w0.y)),
                                    int(std::lround(w0.z))};
        const std::array<int, 3> first{int(std::lround(s0.x)), int(std::lround(s0.y)),
                                       int(std::lround(s0.z))};
        for (int k = 0; k < f.grid.dims[2]; ++k)
            for (int j = 0; j < f.grid.dims[1]; ++j)
                for (int i = 0; i < f.grid.dims[0]; ++i) {
                    // The ring past the map's edges has no anatomy to measure to.
                    const int mi = first[0] + i, mj = first[1] + j, mk = first[2] + k;
                    if (mi < 0 || mj < 0 || mk < 0 || mi >= m.grid.dims[0] ||
                        mj >= m.grid.dims[1] || mk >= m.grid.dims[2])
                        continue;
                    const double
                        a = f.mm[f.grid.linearIndex(i, j, k)],
                        b = whole.mm[whole.grid.linearIndex(i + at[0], j + at[1], k + at[2])];
                    worst = std::max(worst, std::abs(a - b));
                    ASSERT_NEAR(a, b, 0.75)
                        << "segment " << labels.front() << " voxel " << i << "," << j << "," << k;
                }
    }
    std::printf("clipped against padded: at most %.3f mm apart\n", worst);
}

TEST(SegmentPrepParallel, CoversEveryItemOnceAndPassesErrorsOn) {
    setWorkerThreads(3, 1);
    std::vector<int> hits(1000, 0);
    parallelFor(1000, 1000, [&](int a, int b) {
        for (int i = a; i < b; ++i)
            ++hits[std::size_t(i)];
    });
    EXPECT_TRUE(std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; }));
    EXPECT_THROW(parallelFor(10, 10,
                             [](int a, int) {
                                 if (a > 0)
                                     throw InputError("a range failed");
                             }),
                 InputError);
    // Small work stays on the calling thread.
    setWorkerThreads(4);
    EXPECT_EQ(threadsFor(100, 1000), 1);
    EXPECT_EQ(threadsFor(100, std::size_t(1) << 30), 4);
    setWorkerThreads(0);
}

// The form with a worker index (the body mask's scratch per thread): every worker index lies
// within the threads asked for, each item is worked once, and a bad_alloc in a worker reaches
// the caller instead of ending the process.
TEST(SegmentPrepParallel, WorkersAreNumberedAndTheirBadAllocReachesTheCaller) {
    constexpr int kThreads = 4;
    std::vector<std::atomic<int>> hits(500);
    std::vector<std::atomic<int>> perWorker(kThreads);
    parallelRanges(500, kThreads, [&](int a, int b, int worker) {
        ASSERT_GE(worker, 0);
        ASSERT_LT(worker, kThreads);
        perWorker[std::size_t(worker)] += b - a;
        for (int i = a; i < b; ++i)
            ++hits[std::size_t(i)];
    });
    EXPECT_TRUE(
        std::all_of(hits.begin(), hits.end(), [](const std::atomic<int>& h) { return h == 1; }));
    int total = 0;
    for (const std::atomic<int>& n : perWorker)
        total += n;
    EXPECT_EQ(total, 500);
    EXPECT_THROW(parallelRanges(64, kThreads,
                                [](int a, int, int) {
                                    if (a >= 32)
                                        throw std::bad_alloc();
                                }),
                 std::bad_alloc);
}

}  // namespace
}  // namespace clearview
