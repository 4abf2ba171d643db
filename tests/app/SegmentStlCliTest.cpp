// The CLI's --export-stl writes what app::writeSegmentStl writes for the same study, byte for
// byte: the window's export calls the same function, so both give one file (issue 13).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "app/RunCli.h"
#include "app/common/LayerData.h"
#include "app/common/SegmentSurface.h"
#include "app/common/Study.h"
#include "support/ImageCompare.h"

namespace cv {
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

}  // namespace
}  // namespace cv
