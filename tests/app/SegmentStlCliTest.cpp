// The CLI's --export-stl writes what app::writeSegmentStl writes for the same study, byte for
// byte: the window's export calls the same function, so both give one file. The exported closed
// surfaces of the abdomen sample's organs and vessels enclose their labels' volumes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "app/common/LayerData.h"
#include "app/common/SegmentSurface.h"
#include "app/common/Study.h"
#include "core/MeshTopology.h"
#include "io/MeshReader.h"
#include "segmentation/LabelOps.h"
#include "support/ImageCompare.h"
#include "support/RunCli.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;

std::string bytesOf(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(Cli, ExportStlIsTheSurfaceTheWindowExports) {
    const fs::path dir = fs::path(test::outputDir()) / "segment-stl";
    fs::create_directories(dir);
    const fs::path cli = dir / "cli.stl", direct = dir / "direct.stl";
    const test::CliResult r = test::runCli(
        {"--sample", "abdomen", "--export-stl", "kidney_left=" + cli.string(), "--force"});
    ASSERT_EQ(r.status, 0) << r.err;

    app::StudyRequest request;
    request.sample = "abdomen";
    const app::Study study = app::loadStudy(app::resolveSample(request));
    render::ViewSettings one;
    render::Layer layer;
    layer.source = render::LayerSource::Segment;
    layer.name = "kidney_left";
    one.layers = {layer};
    app::resolveSegmentLayers(one, study);
    EXPECT_GT(app::writeSegmentStl(direct.string(), study, one.layers[0].segments), 1000u);
    const std::string a = bytesOf(cli), b = bytesOf(direct);
    EXPECT_GT(a.size(), 10000u);
    EXPECT_TRUE(a == b) << "the CLI's STL (" << a.size()
                        << " bytes) differs from writeSegmentStl's (" << b.size() << " bytes)";
}

// The volume a closed triangle mesh encloses (mm^3), by the divergence theorem: the sum of the
// signed volumes of the tetrahedra from the origin to each triangle.
double enclosedVolume(const Mesh& mesh) {
    double v = 0;
    for (const auto& t : mesh.triangles) {
        const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
        v += dot(a, cross(b, c)) / 6;
    }
    return std::abs(v);
}

// The abdomen sample (3 mm voxels): each exported surface against its label's voxels x voxel
// volume, within 5 % from 15 mL up and 15 % from 5 to 15 mL; the smallest, the left adrenal
// gland (about 4 mL, a plate one or two voxels thick), within 15 % as well.
TEST(Cli, ExportedSurfacesEncloseTheirLabelsVolumes) {
    const std::vector<std::string> organs = {"liver",
                                             "spleen",
                                             "kidney_left",
                                             "gallbladder",
                                             "aorta",
                                             "pancreas",
                                             "portal_vein_and_splenic_vein",
                                             "iliac_artery_left",
                                             "adrenal_gland_left"};
    const fs::path dir = fs::path(test::outputDir()) / "segment-volumes";
    fs::create_directories(dir);
    std::vector<std::string> args = {"--sample", "abdomen", "--force"};
    for (const std::string& organ : organs)
        args.insert(args.end(), {"--export-stl", organ + "=" + (dir / (organ + ".stl")).string()});
    const test::CliResult r = test::runCli(args);
    ASSERT_EQ(r.status, 0) << r.err;

    app::StudyRequest request;
    request.sample = "abdomen";
    const app::Study study = app::loadStudy(app::resolveSample(request));
    const LabelMap& map = study.labelsAsStored ? *study.labelsAsStored : *study.labels;
    const double voxelMl = map.grid.spacing.x * map.grid.spacing.y * map.grid.spacing.z / 1000.0;
    const std::vector<seg::SegmentStats> stats = seg::segmentStats(map);
    for (const std::string& organ : organs) {
        render::ViewSettings one;
        render::Layer layer;
        layer.source = render::LayerSource::Segment;
        layer.name = organ;
        one.layers = {layer};
        app::resolveSegmentLayers(one, study);
        const int value = one.layers[0].segments.front();
        double labelMl = 0;
        for (const seg::SegmentStats& st : stats)
            if (st.value == value)
                labelMl = double(st.voxels) * voxelMl;
        const Mesh mesh = io::readMesh((dir / (organ + ".stl")).string());
        ASSERT_TRUE(isClosed(mesh)) << organ;
        const double surfaceMl = enclosedVolume(mesh) / 1000.0;
        const double error = surfaceMl / labelMl - 1;
        std::printf("%-30s label %8.2f mL  surface %8.2f mL  %+6.1f %%\n", organ.c_str(), labelMl,
                    surfaceMl, 100 * error);
        EXPECT_LT(std::abs(error), labelMl >= 15 ? 0.05 : 0.15)
            << organ << ": " << surfaceMl << " mL against the label's " << labelMl << " mL";
    }
}

}  // namespace
}  // namespace clearview
