// Table removal (segmentation/BodyMask.h) on phantoms with exact truth: an ellipsoid body with
// lungs, a table slab behind an air gap or joined by a thin pad, a separate leg, a loose cable.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

#include "app/common/Study.h"
#include "segmentation/BodyMask.h"

namespace clearview::seg {
namespace {

constexpr int16_t kAir = -1000, kSoft = 40, kLung = -850, kTable = 200, kBone = 700;

// What each voxel of the phantom is.
enum class Part { Air, Body, Lung, Table, Pad, Leg, Cable };

int16_t huOf(Part p) {
    switch (p) {
        case Part::Air:
            return kAir;
        case Part::Lung:
            return kLung;
        case Part::Table:
            return kTable;
        case Part::Pad:
            return kSoft;
        case Part::Leg:
            return kBone;
        case Part::Cable:
            return kTable;
        default:
            return kSoft;
    }
}

struct Phantom {
    Volume volume;
    std::vector<Part> parts;
};

// A 1 mm grid of 160 x 130 x 70 voxels; part(x, y, z) at the voxel centres (LPS mm = index).
// `order` permutes the storage: the phantom's axis x, y, z is stored along grid axis order[0..2],
// with the grid's direction columns set so that every voxel keeps its LPS position.
Phantom makePhantom(const std::function<Part(double, double, double)>& part,
                    std::array<int, 3> order = {0, 1, 2}) {
    const int dims[3] = {160, 130, 70};
    Phantom ph;
    Grid& g = ph.volume.grid;
    Vec3 cols[3];
    for (int a = 0; a < 3; ++a) {
        g.dims[order[a]] = dims[a];
        Vec3 c;
        c[a] = 1;
        cols[order[a]] = c;
    }
    g.direction = Mat3::fromColumns(cols[0], cols[1], cols[2]);
    ph.volume.voxels.resize(g.voxelCount());
    ph.parts.resize(g.voxelCount());
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const Vec3 p = g.indexToLps({double(i), double(j), double(k)});
                const Part t = part(p.x, p.y, p.z);
                ph.parts[g.linearIndex(i, j, k)] = t;
                ph.volume.voxels[g.linearIndex(i, j, k)] = huOf(t);
            }
    return ph;
}

double sq(double v) {
    return v * v;
}

// A supine patient (posterior is +y): an ellipsoid body centred at (80, 55, 35), semi-axes
// 60 x 40 x 45 mm, cut by the scan's end faces (z 0..69) as a real body is; two lungs inside.
// The body's back is at y = 95.
Part body(double x, double y, double z) {
    if (sq((x - 80) / 60) + sq((y - 55) / 40) + sq((z - 35) / 45) > 1)
        return Part::Air;
    for (const double cx : {55.0, 105.0})
        if (sq((x - cx) / 18) + sq((y - 50) / 20) + sq((z - 35) / 25) <= 1)
            return Part::Lung;
    return Part::Body;
}

// The table: a slab 10 mm thick, 3 mm behind the back (y 98..107), wider than the body.
bool table(double x, double y, double) {
    return y >= 98 && y <= 107 && x >= 5 && x <= 155;
}

Part bodyOnTable(double x, double y, double z) {
    const Part b = body(x, y, z);
    if (b != Part::Air)
        return b;
    return table(x, y, z) ? Part::Table : Part::Air;
}

// The same with a pad 3 mm wide (x 79..81) and 16 mm long (z 27..42) joining back and table.
Part bodyOnPad(double x, double y, double z) {
    const Part b = bodyOnTable(x, y, z);
    if (b != Part::Air)
        return b;
    return x >= 79 && x <= 81 && z >= 27 && z <= 42 && y >= 85 && y < 98 ? Part::Pad : Part::Air;
}

struct Count {
    std::size_t kept = 0, removed = 0;
};

// Per part: voxels whose value stayed, and voxels set to the air value.
std::map<Part, Count> outcome(const Phantom& before, const Volume& after, int16_t air) {
    std::map<Part, Count> c;
    for (std::size_t n = 0; n < after.voxels.size(); ++n) {
        if (after.voxels[n] == before.volume.voxels[n])
            ++c[before.parts[n]].kept;
        else if (after.voxels[n] == air)
            ++c[before.parts[n]].removed;
        else
            ADD_FAILURE() << "voxel " << n << " has a value that is neither its own nor air";
    }
    return c;
}

TEST(BodyMask, TableBehindAnAirGapGoesBodyAndLungsStay) {
    const Phantom ph = makePhantom(bodyOnTable);
    Volume v = ph.volume;
    const BodyRemoval r = removeOutsideBody(v);
    auto c = outcome(ph, v, r.air);
    EXPECT_EQ(r.air, kAir) << "the volume's minimum, -1000, is its air";
    EXPECT_EQ(c[Part::Body].removed, 0u);
    EXPECT_EQ(c[Part::Lung].removed, 0u);
    EXPECT_GT(c[Part::Lung].kept, 20000u);
    EXPECT_EQ(c[Part::Table].kept, 0u);
    EXPECT_GT(c[Part::Table].removed, 100000u);
    EXPECT_EQ(r.removedTissue, c[Part::Table].removed);
    EXPECT_EQ(r.tissueVoxels, c[Part::Body].kept + c[Part::Table].removed);
    EXPECT_NEAR(r.removedFraction, double(r.removedTissue) / double(r.tissueVoxels), 1e-12);
    EXPECT_NE(r.notice.find("% of the voxels at or above -500 HU"), std::string::npos) << r.notice;
    EXPECT_NE(r.notice.find(std::to_string(r.removedTissue)), std::string::npos) << r.notice;
}

TEST(BodyMask, ThinPadIsCutAndTheTableGoesWhole) {
    // The opening cuts the 3 mm pad; pad and table are then one large piece touching the body by
    // the pad's end alone, so it stays out, whole.
    const Phantom ph = makePhantom(bodyOnPad);
    Volume v = ph.volume;
    const BodyRemoval r = removeOutsideBody(v);
    auto c = outcome(ph, v, r.air);
    EXPECT_EQ(c[Part::Body].removed, 0u);
    EXPECT_EQ(c[Part::Lung].removed, 0u);
    EXPECT_EQ(c[Part::Table].kept, 0u);
    const Grid& g = v.grid;
    for (int k = 27; k <= 42; ++k)
        for (int i = 79; i <= 81; ++i)
            EXPECT_EQ(v.voxels[g.linearIndex(i, 97, k)], r.air) << "pad at " << i << ",97," << k;
}

TEST(BodyMask, WithoutTheOpeningAThinPadKeepsTheTable) {
    // The opening is what cuts the pad: without it, table and body are one component.
    const Phantom ph = makePhantom(bodyOnPad);
    BodyMaskOptions o;
    o.openingRadiusMm = 0;
    const BodyMask m = findBody(ph.volume, o);
    EXPECT_EQ(m.tissueOutside, 0u);
}

// A hollow body (a skull without skin, as in a phantom): an ellipsoidal shell 8 mm thick, only
// 3 mm at its right end (x over 122), which the opening detaches although it is body.
Part shell(double x, double y, double z) {
    if (sq((x - 80) / 60) + sq((y - 60) / 45) + sq((z - 35) / 45) > 1)
        return Part::Air;
    if (sq((x - 80) / 52) + sq((y - 60) / 37) + sq((z - 35) / 37) <= 1)
        return Part::Lung;
    if (x > 122 && sq((x - 80) / 57) + sq((y - 60) / 37) + sq((z - 35) / 37) <= 1)
        return Part::Lung;
    return x > 122 ? Part::Pad : Part::Body;
}

TEST(BodyMask, DetachedPartWithBroadContactReturns) {
    // The thin end is one piece touching the rest of the shell along its whole rim: it returns by
    // its contact even when it is too large to return by its size; without the contact rule it
    // goes, and without the opening it never left.
    const Phantom ph = makePhantom(shell);
    BodyMaskOptions o;
    o.keepDetachedCm3 = 0.1;
    Volume v = ph.volume;
    BodyRemoval r = removeOutsideBody(v, o);
    auto c = outcome(ph, v, r.air);
    EXPECT_EQ(c[Part::Body].removed, 0u);
    EXPECT_GT(c[Part::Pad].kept, 1000u);
    EXPECT_EQ(c[Part::Pad].removed, 0u);
    o.keepContactFraction = 2;  // never by contact
    v = ph.volume;
    r = removeOutsideBody(v, o);
    c = outcome(ph, v, r.air);
    EXPECT_LT(c[Part::Body].removed, c[Part::Body].kept / 100)
        << "only the thick wall's edge at the cut goes with it";
    EXPECT_GT(c[Part::Pad].removed, 1000u);
}

TEST(BodyMask, SeparateLegStaysLooseCableGoes) {
    // A leg (a cylinder of 20 mm radius along z, not touching the body) is thick, so it is body;
    // a cable 2 mm across lying free is not.
    const Phantom ph = makePhantom([](double x, double y, double z) {
        if (sq(x - 22) + sq(y - 108) <= sq(20))
            return Part::Leg;  // 10 mm from the body
        if (sq(x - 150) + sq(y - 110) <= 1.0)
            return Part::Cable;
        return body(x, y, z);
    });
    Volume v = ph.volume;
    const BodyRemoval r = removeOutsideBody(v);
    auto c = outcome(ph, v, r.air);
    EXPECT_EQ(c[Part::Body].removed, 0u);
    EXPECT_EQ(c[Part::Leg].removed, 0u);
    EXPECT_GT(c[Part::Leg].kept, 20000u);
    EXPECT_EQ(c[Part::Cable].kept, 0u);
    EXPECT_GT(c[Part::Cable].removed, 200u);
}

TEST(BodyMask, ThinLegOfTheSameSizeIsNotBody) {
    // A separate part is body only where it is thick: the leg of radius 12 mm (air 13 mm from its
    // axis) is body with a threshold of 10 mm, not with 14 mm. The rule is thickness, not size.
    const Phantom ph = makePhantom([](double x, double y, double z) {
        if (sq(x - 20) + sq(y - 110) <= sq(12))
            return Part::Leg;
        return body(x, y, z);
    });
    BodyMaskOptions o;
    o.bodyThicknessMm = 14;
    EXPECT_EQ(findBody(ph.volume, o).keptCandidates, 1);
    o.bodyThicknessMm = 10;
    EXPECT_EQ(findBody(ph.volume, o).keptCandidates, 2);
}

TEST(BodyMask, SkinPartialVolumeIsKept) {
    // The air just outside the skin keeps its values (the margin), so the skin's iso-surface does
    // not move: a voxel of -700 next to the body stays, one of -700 far away becomes air.
    Phantom ph = makePhantom(bodyOnTable);
    const std::size_t near = ph.volume.grid.linearIndex(80, 14, 35);  // the front skin is at y = 15
    const std::size_t far = ph.volume.grid.linearIndex(80, 5, 35);
    ASSERT_EQ(ph.parts[near], Part::Air);
    ASSERT_EQ(ph.parts[near + ph.volume.grid.linearIndex(0, 1, 0)], Part::Body);
    ph.volume.voxels[near] = ph.volume.voxels[far] = -700;
    Volume v = ph.volume;
    removeOutsideBody(v);
    EXPECT_EQ(v.voxels[near], -700);
    EXPECT_EQ(v.voxels[far], kAir);
}

TEST(BodyMask, SameResultWhateverTheStorageOrderAndThreads) {
    // The phantom stored with its axes permuted (the slices then lie across another grid axis,
    // found from the direction) and run on one or several threads gives the same body.
    const Phantom a = makePhantom(bodyOnPad);
    const Phantom b = makePhantom(bodyOnPad, {2, 0, 1});
    BodyMaskOptions one;
    one.threads = 1;
    const BodyMask ma = findBody(a.volume, one), mb = findBody(b.volume),
                   mb1 = findBody(b.volume, one);
    EXPECT_EQ(ma.sliceAxis, 2);
    EXPECT_EQ(mb.sliceAxis, 1);
    EXPECT_EQ(mb.labels, mb1.labels);
    EXPECT_EQ(ma.tissueVoxels, mb.tissueVoxels);
    EXPECT_EQ(ma.tissueOutside, mb.tissueOutside);
    const Grid& ga = a.volume.grid;
    const Grid& gb = b.volume.grid;
    std::size_t differ = 0;
    for (int z = 0; z < ga.dims[2]; ++z)
        for (int y = 0; y < ga.dims[1]; ++y)
            for (int x = 0; x < ga.dims[0]; ++x)
                differ += ma.labels[ga.linearIndex(x, y, z)] != mb.labels[gb.linearIndex(y, z, x)];
    EXPECT_EQ(differ, 0u);
}

TEST(BodyMask, RemovingTwiceRemovesNothingMore) {
    const Phantom ph = makePhantom(bodyOnPad);
    Volume v = ph.volume;
    const BodyRemoval first = removeOutsideBody(v);
    const std::vector<int16_t> once = v.voxels;
    const BodyRemoval second = removeOutsideBody(v);
    EXPECT_GT(first.removedTissue, 0u);
    EXPECT_EQ(second.removedTissue, 0u);
    EXPECT_EQ(v.voxels, once);
    EXPECT_NE(second.notice.find("nothing removed"), std::string::npos) << second.notice;
}

TEST(BodyMask, AirValue) {
    Volume v = makePhantom(bodyOnTable).volume;
    EXPECT_EQ(airValue(v), kAir);
    v.voxels[0] = -3024;  // outside the reconstruction circle
    EXPECT_EQ(airValue(v), -1024);
    Volume mr;
    mr.grid.dims = {2, 2, 2};
    mr.voxels.assign(8, 300);
    mr.voxels[3] = 12;
    EXPECT_EQ(airValue(mr), 12);
}

TEST(BodyMask, NothingToFindNothingRemoved) {
    Volume air;
    air.grid.dims = {20, 20, 20};
    air.voxels.assign(air.grid.voxelCount(), -1000);
    BodyRemoval r = removeOutsideBody(air);
    EXPECT_EQ(r.tissueVoxels, 0u);
    EXPECT_EQ(r.removedTissue, 0u);
    EXPECT_NE(r.notice.find("nothing removed"), std::string::npos) << r.notice;
    // A volume that is all "tissue" (not a CT in HU) is one body: nothing goes.
    Volume flat = air;
    flat.voxels.assign(flat.grid.voxelCount(), 100);
    r = removeOutsideBody(flat);
    EXPECT_EQ(r.removedTissue, 0u);
    EXPECT_EQ(flat.voxels, std::vector<int16_t>(flat.grid.voxelCount(), 100));
}

TEST(BodyMask, StudyRemovesTheTableInMemoryWithANotice) {
    app::Study s;
    s.volume = makePhantom(bodyOnTable).volume;
    const BodyRemoval r = app::removeTable(s);
    ASSERT_TRUE(s.tableRemoval);
    EXPECT_EQ(s.tableRemoval->removedTissue, r.removedTissue);
    ASSERT_FALSE(s.notices.empty());
    EXPECT_EQ(s.notices.back(), r.notice);
    EXPECT_GT(r.removedFraction, 0.1);
}

}  // namespace
}  // namespace clearview::seg
