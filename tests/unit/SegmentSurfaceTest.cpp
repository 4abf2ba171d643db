// app::writeSegmentStl, the one STL export of the window and the CLI: a label-map
// sphere of known radius on its own fine grid, with a coarser CT beside it. The exported surface
// lies on the true sphere (the label map's own grid); the same segment resampled onto the CT's
// grid, as the window's export once took it, lies measurably off.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "app/common/SegmentSurface.h"
#include "core/Error.h"
#include "io/MeshReader.h"
#include "io/SurfaceExport.h"
#include "segmentation/LabelOps.h"
#include "segmentation/SmoothedIndicator.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;

constexpr double kRadiusMm = 12;
const Vec3 kCentre{20.3, 19.8, 20.1};  // off the voxel centres of both grids

// A study as loadStudy leaves it: the label map as stored (1 mm voxels, a ball of label 1) and
// resampled by nearest label onto the CT's 3 mm grid, shifted by a third of a CT voxel.
app::Study sphereStudy() {
    LabelMap map;
    map.grid.dims = {41, 41, 41};
    map.grid.spacing = {1, 1, 1};
    map.grid.origin = {0, 0, 0};
    map.labels.assign(map.grid.voxelCount(), 0);
    for (int k = 0; k < 41; ++k)
        for (int j = 0; j < 41; ++j)
            for (int i = 0; i < 41; ++i)
                if (length(map.grid.indexToLps({double(i), double(j), double(k)}) - kCentre) <=
                    kRadiusMm)
                    map.labels[map.grid.linearIndex(i, j, k)] = 1;
    map.segments = {Segment{1, "ball", {200, 80, 80}}};
    map.sourcePath = "ball.nrrd";

    app::Study study;
    study.volume.grid.dims = {15, 15, 15};
    study.volume.grid.spacing = {3, 3, 3};
    study.volume.grid.origin = {-1, -1, -1};
    study.volume.voxels.assign(study.volume.grid.voxelCount(), 0);
    study.labels = seg::resampleNearest(map, study.volume.grid);
    study.labelsAsStored = map;
    return study;
}

struct RadialError {
    double maxMm = 0, meanMm = 0;
    std::size_t vertices = 0;
};

RadialError radialError(const Mesh& mesh) {
    RadialError e;
    for (const Vec3& v : mesh.vertices) {
        const double d = std::abs(length(v - kCentre) - kRadiusMm);
        e.maxMm = std::max(e.maxMm, d);
        e.meanMm += d;
    }
    e.vertices = mesh.vertices.size();
    if (e.vertices)
        e.meanMm /= double(e.vertices);
    return e;
}

fs::path scratch(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("cv-segment-surface-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d / name;
}

std::string bytesOf(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(SegmentStl, TheExportLiesOnTheTrueSphere) {
    const app::Study study = sphereStudy();
    const fs::path stl = scratch("ball.stl");
    const std::size_t triangles = app::writeSegmentStl(stl.string(), study, {1});
    EXPECT_GT(triangles, 1000u);
    const Mesh mesh = io::readMesh(stl.string());
    ASSERT_GT(mesh.vertices.size(), 500u);
    const RadialError e = radialError(mesh);
    // Within half the label map's voxel everywhere, a tenth of it on average: what is left of the
    // voxels' stairs after the smoothing, and its inward shift (about sigma^2 / R = 0.08 mm).
    EXPECT_LT(e.maxMm, 0.5) << "mean " << e.meanMm;
    EXPECT_LT(e.meanMm, 0.15);
    // LPS mm: the surface is centred where the sphere is.
    Vec3 mean{0, 0, 0};
    for (const Vec3& v : mesh.vertices)
        mean = mean + v * (1.0 / double(mesh.vertices.size()));
    EXPECT_LT(length(mean - kCentre), 0.1);
    fs::remove_all(stl.parent_path());
}

TEST(SegmentStl, TheLabelMapsOwnGridIsTruerThanTheCtGrid) {
    const app::Study study = sphereStudy();
    const fs::path own = scratch("own.stl"), onCt = scratch("on-ct.stl");
    app::writeSegmentStl(own.string(), study, {1});
    io::writeSurfaceStl(onCt.string(), seg::smoothedIndicator(*study.labels, {1}), true);
    const RadialError a = radialError(io::readMesh(own.string()));
    const RadialError b = radialError(io::readMesh(onCt.string()));
    std::printf("radial error: own grid max %.2f mean %.2f mm; CT grid max %.2f mean %.2f mm\n",
                a.maxMm, a.meanMm, b.maxMm, b.meanMm);
    EXPECT_GT(b.maxMm, 2 * a.maxMm);
    EXPECT_GT(b.meanMm, 2 * a.meanMm);
    EXPECT_GT(b.maxMm, 0.5) << "the CT grid's export misses the tolerance the own grid keeps";
    fs::remove_all(own.parent_path());
}

TEST(SegmentStl, EveryCallerGetsTheSameFile) {
    // The window and the CLI both call writeSegmentStl with the study and the segment's values:
    // the same study gives the same bytes, whichever asks and however often.
    const app::Study study = sphereStudy();
    const fs::path a = scratch("a.stl"), b = scratch("b.stl");
    app::writeSegmentStl(a.string(), study, {1});
    app::writeSegmentStl(b.string(), study, {1});
    EXPECT_EQ(bytesOf(a), bytesOf(b));
    // A study whose label map was never resampled (on the CT's own grid) exports from it.
    app::Study same = study;
    same.labelsAsStored.reset();
    EXPECT_GT(app::writeSegmentStl(b.string(), same, {1}), 0u);
    fs::remove_all(a.parent_path());
}

// A straight tube of `diameter` mm along an oblique axis, voxelised on 1 mm voxels (a voxel is
// labelled where its centre lies within the radius of the axis), 60 mm long.
struct Tube {
    app::Study study;
    Vec3 from, axis;  // a point of the axis, its unit direction
    double lengthMm = 60;
};

Tube tube(double diameter) {
    Tube t;
    t.axis = normalize(Vec3{1, 0.45, 0.3});
    LabelMap map;
    map.grid.dims = {70, 44, 38};
    map.grid.origin = {0, 0, 0};
    t.from = Vec3{5.3, 8.1, 9.7};
    map.labels.assign(map.grid.voxelCount(), 0);
    for (int k = 0; k < map.grid.dims[2]; ++k)
        for (int j = 0; j < map.grid.dims[1]; ++j)
            for (int i = 0; i < map.grid.dims[0]; ++i) {
                const Vec3 p = map.grid.indexToLps({double(i), double(j), double(k)}) - t.from;
                const double along = dot(p, t.axis);
                if (along >= 0 && along <= t.lengthMm && length(p - t.axis * along) <= diameter / 2)
                    map.labels[map.grid.linearIndex(i, j, k)] = 1;
            }
    map.segments = {Segment{1, "vessel", {200, 60, 60}}};
    map.sourcePath = "tube.nrrd";
    t.study.volume.grid = map.grid;
    t.study.volume.voxels.assign(map.grid.voxelCount(), 0);
    t.study.labels = map;
    return t;
}

// Thin vessels keep their width: the exported surface of tubes of 3, 5 and 8 mm lies at their
// radius (the mean distance of its vertices from the axis, away from the ends) within 0.3 mm.
TEST(SegmentStl, TubesKeepTheirRadius) {
    for (const double diameter : {3.0, 5.0, 8.0}) {
        const Tube t = tube(diameter);
        const fs::path stl = scratch("tube.stl");
        app::writeSegmentStl(stl.string(), t.study, {1});
        const Mesh mesh = io::readMesh(stl.string());
        double sum = 0;
        int n = 0;
        for (const Vec3& v : mesh.vertices) {
            const Vec3 p = v - t.from;
            const double along = dot(p, t.axis);
            if (std::abs(along - t.lengthMm / 2) > t.lengthMm / 4)
                continue;
            sum += length(p - t.axis * along);
            ++n;
        }
        ASSERT_GT(n, 50);
        const double fitted = sum / n;
        std::printf("tube of %.0f mm: fitted radius %.3f mm (%d vertices)\n", diameter, fitted, n);
        EXPECT_NEAR(fitted, diameter / 2, 0.3) << diameter << " mm";
        fs::remove_all(stl.parent_path());
    }
}

TEST(SegmentStl, RefusesWithoutALabelMapOrTheSegment) {
    app::Study none = sphereStudy();
    none.labels.reset();
    none.labelsAsStored.reset();
    EXPECT_THROW(app::segmentSurfaceIndicator(none, {1}), InputError);
    EXPECT_THROW(app::segmentSurfaceIndicator(sphereStudy(), {7}), InputError);
}

}  // namespace
}  // namespace clearview
