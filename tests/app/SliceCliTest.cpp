// clearview-render --slice (docs/CLI.md, "Slices for reports"): thick slabs of the shared abdomen
// against slabs computed here, voxel by voxel, from the CT as ITK itself reads it (not through
// ClearView's readers), the window written out here; bad slab options refused, nothing written.
#include <gtest/gtest.h>

#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkNiftiImageIO.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include "app/common/PngFile.h"
#include "support/Paths.h"
#include "support/RunCli.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;
using CtImage = itk::Image<float, 3>;

// The abdomen-pelvis CT, 122 x 101 x 112 at 3 mm (../shared/data/SOURCES.md).
std::string abdomen() {
    return test::sharedData("labels/totalseg-abdomen-ct.nii.gz");
}

fs::path scratch(const std::string& name) {
    return test::freshOutputPath("slice-cli", name);
}

enum class Mode { Max, Min, Mean };

// The axial slab about voxel slice k: every voxel slice whose centre lies within halfMm of slice
// k's (along S), combined voxel by voxel, then windowed. Pixel x runs toward the patient's left,
// y toward posterior (the radiological view from the feet), one pixel a voxel: the voxels' LPS
// positions place them.
struct Grey {
    int width = 0, height = 0;
    std::vector<int> pixels;
    int slices = 0;  // how many voxel slices the slab took
};

Grey referenceSlab(const CtImage* ct, int k, double halfMm, Mode mode, double window,
                   double level) {
    const auto size = ct->GetLargestPossibleRegion().GetSize();
    const int ni = int(size[0]), nj = int(size[1]), nk = int(size[2]);
    auto lps = [&](int i, int j, int kk) {
        CtImage::PointType p;
        ct->TransformIndexToPhysicalPoint(itk::Index<3>{{i, j, kk}}, p);
        return p;
    };
    double minX = 1e30, maxX = -1e30, minY = 1e30, maxY = -1e30;
    for (int i : {0, ni - 1})
        for (int j : {0, nj - 1}) {
            const auto p = lps(i, j, k);
            minX = std::min(minX, p[0]);
            maxX = std::max(maxX, p[0]);
            minY = std::min(minY, p[1]);
            maxY = std::max(maxY, p[1]);
        }
    const double sx = ct->GetSpacing()[0], sy = ct->GetSpacing()[1];
    Grey g;
    g.width = int(std::lround((maxX - minX) / sx)) + 1;
    g.height = int(std::lround((maxY - minY) / sy)) + 1;
    std::vector<double> acc(std::size_t(g.width) * g.height,
                            mode == Mode::Max   ? -std::numeric_limits<double>::infinity()
                            : mode == Mode::Min ? std::numeric_limits<double>::infinity()
                                                : 0.0);
    const double z = lps(0, 0, k)[2];
    for (int kk = 0; kk < nk; ++kk) {
        if (std::abs(lps(0, 0, kk)[2] - z) > halfMm + 1e-6)
            continue;
        ++g.slices;
        for (int j = 0; j < nj; ++j)
            for (int i = 0; i < ni; ++i) {
                const auto p = lps(i, j, kk);
                const int x = int(std::lround((p[0] - minX) / sx));
                const int y = int(std::lround((p[1] - minY) / sy));
                const double v = ct->GetPixel(itk::Index<3>{{i, j, kk}});
                double& a = acc[std::size_t(y) * g.width + x];
                a = mode == Mode::Max ? std::max(a, v) : mode == Mode::Min ? std::min(a, v) : a + v;
            }
    }
    for (double a : acc) {
        const double v = mode == Mode::Mean ? a / g.slices : a;
        const double grey = (v - (level - window / 2)) / window * 255.0;
        g.pixels.push_back(int(std::lround(std::clamp(grey, 0.0, 255.0))));
    }
    return g;
}

CtImage::Pointer readWithItk() {
    auto reader = itk::ImageFileReader<CtImage>::New();
    reader->SetImageIO(itk::NiftiImageIO::New());
    reader->SetFileName(abdomen());
    reader->Update();
    return reader->GetOutput();
}

// The image's grey levels against the reference: how many pixels differ by more than 1/255, and
// the red, green and blue channels equal (a grey picture).
void expectSame(const render::RgbaImage& image, const Grey& ref, const std::string& what) {
    ASSERT_EQ(image.width, ref.width) << what;
    ASSERT_EQ(image.height, ref.height) << what;
    int off = 0, worst = 0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const uint8_t* p = image.at(x, y);
            ASSERT_TRUE(p[0] == p[1] && p[1] == p[2]) << what << " at " << x << "," << y;
            const int d = std::abs(int(p[0]) - ref.pixels[std::size_t(y) * ref.width + x]);
            worst = std::max(worst, d);
            off += d > 1;
        }
    EXPECT_EQ(off, 0) << what << ": the largest difference is " << worst << "/255";
}

render::RgbaImage runSlice(const std::vector<std::string>& extra, const std::string& name) {
    const fs::path out = scratch(name);
    std::vector<std::string> args = {"--volume", abdomen(), "--slice",
                                     "axial:57", "--out",   out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const test::CliResult r = test::runCli(args);
    EXPECT_EQ(r.status, 0) << r.err;
    return r.status == 0 ? app::readPng(out.string()) : render::RgbaImage{};
}

TEST(SliceCli, AxialSlabsEqualSlabsOfTheVoxelSlicesComputedHere) {
    REQUIRE_SHARED_DATA();
    const CtImage::Pointer ct = readWithItk();
    const double window = 500, level = 100;  // bright vessels and bone, soft tissue grey
    const std::vector<std::string> wl = {"--window", "500,100"};
    // Slice 57 alone: the voxels themselves.
    const Grey thin = referenceSlab(ct, 57, 0, Mode::Max, window, level);
    ASSERT_EQ(thin.slices, 1);
    expectSame(runSlice(wl, "thin.png"), thin, "axial:57");
    // 20 mm about it: the 3 mm slices 54 to 60, whose centres lie within 10 mm.
    const Grey mip = referenceSlab(ct, 57, 10, Mode::Max, window, level);
    EXPECT_EQ(mip.slices, 7);
    std::vector<std::string> a = {"--slab", "20", "--slab-mode", "mip"};
    a.insert(a.end(), wl.begin(), wl.end());
    expectSame(runSlice(a, "mip.png"), mip, "axial:57 MIP 20 mm");
    // The slab shows more than the slice: vessels and bone from the slices about it.
    int brighter = 0;
    for (std::size_t i = 0; i < mip.pixels.size(); ++i) {
        EXPECT_GE(mip.pixels[i], thin.pixels[i]);
        brighter += mip.pixels[i] > thin.pixels[i] + 10;
    }
    EXPECT_GT(brighter, 500);
    a[3] = "minip";
    expectSame(runSlice(a, "minip.png"), referenceSlab(ct, 57, 10, Mode::Min, window, level),
               "axial:57 MinIP 20 mm");
    a[3] = "mean";
    expectSame(runSlice(a, "mean.png"), referenceSlab(ct, 57, 10, Mode::Mean, window, level),
               "axial:57 mean 20 mm");
    // A slice centre on the slab's face counts: 18 mm takes 54 to 60 too, 17.9 mm only 55 to 59.
    a[1] = "18";
    expectSame(runSlice(a, "mean-18.png"), referenceSlab(ct, 57, 9, Mode::Mean, window, level),
               "axial:57 mean 18 mm");
    a[1] = "17.9";
    expectSame(runSlice(a, "mean-thinner.png"),
               referenceSlab(ct, 57, 17.9 / 2, Mode::Mean, window, level), "axial:57 mean 17.9 mm");
}

TEST(SliceCli, TheSameSliceThroughAnLpsPoint) {
    REQUIRE_SHARED_DATA();
    const CtImage::Pointer ct = readWithItk();
    CtImage::PointType p;
    ct->TransformIndexToPhysicalPoint(itk::Index<3>{{40, 50, 57}}, p);
    const fs::path byIndex = scratch("by-index.png"), byPoint = scratch("by-point.png");
    ASSERT_EQ(test::runCli({"--volume", abdomen(), "--slice", "axial:57", "--slab", "20", "--out",
                            byIndex.string()})
                  .status,
              0);
    // A point 1 mm off the slice's plane: the view goes onto the nearest slice, as in the window.
    const std::string at =
        std::to_string(p[0]) + "," + std::to_string(p[1]) + "," + std::to_string(p[2] + 1.0);
    const test::CliResult r = test::runCli({"--volume", abdomen(), "--slice", "axial:" + at,
                                            "--slab", "20", "--out", byPoint.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("axial 58/112, MIP 20 mm (7 samples)"), std::string::npos) << r.err;
    const render::RgbaImage a = app::readPng(byIndex.string()), b = app::readPng(byPoint.string());
    EXPECT_EQ(a.pixels, b.pixels);
}

// A session's slab and window (the window's slice views) are --slice's unless given.
TEST(SliceCli, TheSessionsSlabAndWindowAreTheSlices) {
    REQUIRE_SHARED_DATA();
    const fs::path session = scratch("slab-session.json");
    std::ofstream(session) << R"({"version": 1, "slices": {"window": 500, "level": 100},
        "slice_views": {"slab_mm": 20, "slab_mode": "minip"}})";
    const render::RgbaImage given =
        runSlice({"--slab", "20", "--slab-mode", "minip", "--window", "500,100"}, "given.png");
    const render::RgbaImage fromSession = runSlice({"--session", session.string()}, "session.png");
    EXPECT_EQ(given.pixels, fromSession.pixels);
    const render::RgbaImage overridden =
        runSlice({"--session", session.string(), "--slab", "0"}, "overridden.png");
    EXPECT_NE(overridden.pixels, fromSession.pixels) << "the command line overrides the session";
}

// The slice as a Secondary Capture of the DICOM head, described as the slice it is (not as a 3D
// view), its pixels the PNG's; a volume file has no study to file it in: refused before any work.
TEST(SliceCli, ASliceSecondaryCaptureSaysWhatItShows) {
    const fs::path png = scratch("sc.png"), dcm = scratch("sc.dcm");
    const test::CliResult r =
        test::runCli({"--sample", "head", "--slice", "coronal", "--slab", "10", "--slab-mode",
                      "mean", "--out", png.string(), "--dicom-sc", dcm.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    DcmFileFormat sc;
    ASSERT_TRUE(sc.loadFile(dcm.c_str()).good());
    auto tag = [&](const DcmTagKey& k) {
        OFString v;
        sc.getDataset()->findAndGetOFStringArray(k, v);
        return std::string(v.c_str());
    };
    EXPECT_EQ(tag(DCM_SOPClassUID), UID_SecondaryCaptureImageStorage);
    const std::string series = tag(DCM_SeriesDescription);
    EXPECT_EQ(series, "ClearView coronal Mean 10 mm - research, not for diagnosis");
    EXPECT_NE(tag(DCM_DerivationDescription).find("ClearView slice (coronal"), std::string::npos)
        << tag(DCM_DerivationDescription);
    const render::RgbaImage img = app::readPng(png.string());
    EXPECT_EQ(tag(DCM_Columns), std::to_string(img.width));
    EXPECT_EQ(tag(DCM_Rows), std::to_string(img.height));
    const Uint8* pixels = nullptr;
    unsigned long count = 0;
    ASSERT_TRUE(sc.getDataset()->findAndGetUint8Array(DCM_PixelData, pixels, &count).good());
    ASSERT_EQ(count, std::size_t(img.width) * img.height * 3);
    for (int i = 0; i < img.width * img.height; i += 37)
        for (int c = 0; c < 3; ++c)
            ASSERT_EQ(pixels[3 * i + c], img.pixels[std::size_t(4 * i + c)]) << i;

    const fs::path none = scratch("none.dcm"), nonePng = scratch("none.png");
    const test::CliResult refused =
        test::runCli({"--volume", abdomen(), "--slice", "axial:57", "--out", nonePng.string(),
                      "--dicom-sc", none.string()});
    EXPECT_EQ(refused.status, 3);
    EXPECT_NE(refused.err.find("--dicom-sc"), std::string::npos) << refused.err;
    EXPECT_FALSE(fs::exists(none));
    EXPECT_FALSE(fs::exists(nonePng));
}

TEST(SliceCli, BadSlabOptionsAreRefusedNamingTheOptionAndWriteNothing) {
    const fs::path out = scratch("refused.png");
    struct Case {
        std::vector<std::string> args;
        int status;
        std::string named;
    };
    const std::vector<Case> cases = {
        {{"--slice", "axial:57", "--slab", "20", "--slab-mode", "maximum"}, 2, "--slab-mode"},
        {{"--slice", "axial:57", "--slab", "-5"}, 2, "--slab"},
        {{"--slice", "axial:57", "--slab", "thick"}, 2, "--slab"},
        {{"--slice", "axial:57", "--window", "0,40"}, 2, "--window"},
        {{"--slice", "axial:57", "--window", "400"}, 2, "--window"},
        {{"--slice", "diagonal:3"}, 2, "--slice"},
        {{"--slice", "oblique:3"}, 2, "--slice"},
        {{"--slab", "20"}, 2, "--slab"},  // without --slice
        {{"--slice", "axial:57", "--movie", "m.mp4"}, 2, "--movie"},
        // Known only once the volume is read: the study has no such slice or point.
        {{"--slice", "axial:112"}, 3, "112 axial slices"},
        {{"--slice", "coronal:0,5000,0"}, 3, "outside the volume"},
    };
    for (const Case& c : cases) {
        std::vector<std::string> args = {"--volume", abdomen(), "--out", out.string()};
        args.insert(args.end(), c.args.begin(), c.args.end());
        const test::CliResult r = test::runCli(args);
        std::string given;
        for (const std::string& s : c.args)
            given += s + " ";
        EXPECT_EQ(r.status, c.status) << given << r.err;
        EXPECT_NE(r.err.find(c.named), std::string::npos) << given << r.err;
        EXPECT_FALSE(fs::exists(out)) << given;
    }
}

}  // namespace
}  // namespace clearview
