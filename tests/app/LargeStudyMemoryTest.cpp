// A study beyond the volume budget (docs/CLI.md, Input): a 256x256x800 DICOM series (100 MiB of
// voxels) made at test time from the phantom's slices, rendered by clearview-render with
// --volume-budget 24: it is reduced with a notice that says so, and the process's peak memory
// (VmHWM, the child's ru_maxrss) stays within 1.5x the budget above a baseline: the same program
// rendering a 4-slice series of the same slices (0.5 MiB of voxels), which measures what the
// process costs without a volume (libraries, the GL context, llvmpipe's threads, shader
// compilation, the layer images). On llvmpipe the texture is a second copy of the volume in main
// memory: without counting it (seg::VolumeLimits::textureInMainMemory) the volume and its texture
// take 2x the budget, and this fails.
#include <gtest/gtest.h>
#include <unistd.h>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "core/Process.h"
#include "support/ImageCompare.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;

// `slices` slices 1 mm apart, 256 x 256 (the phantom's 512 x 512 slices taken every other pixel,
// 0.9 mm pixels), slice k a copy of phantom slice k % 28: one regular series.
void writeSeries(const fs::path& dir, int slices) {
    fs::create_directories(dir);
    std::vector<fs::path> sources;
    for (const auto& e : fs::directory_iterator(test::sharedData("ct/philips-phantom-5mm")))
        if (e.path().filename() != "DIRFILE")
            sources.push_back(e.path());
    std::sort(sources.begin(), sources.end());
    std::vector<DcmFileFormat> halves(sources.size());
    for (std::size_t i = 0; i < sources.size(); ++i) {
        DcmFileFormat& ff = halves[i];
        ASSERT_TRUE(ff.loadFile(sources[i].c_str()).good());
        ASSERT_TRUE(ff.loadAllDataIntoMemory().good());
        DcmDataset* ds = ff.getDataset();
        const Uint16* pixels = nullptr;
        ASSERT_TRUE(ds->findAndGetUint16Array(DCM_PixelData, pixels).good());
        std::vector<Uint16> half(std::size_t(256) * 256);
        for (int y = 0; y < 256; ++y)
            for (int x = 0; x < 256; ++x)
                half[std::size_t(y) * 256 + std::size_t(x)] =
                    pixels[std::size_t(2 * y) * 512 + std::size_t(2 * x)];
        ASSERT_TRUE(ds->putAndInsertUint16Array(DCM_PixelData, half.data(), half.size()).good());
        ds->putAndInsertUint16(DCM_Rows, 256);
        ds->putAndInsertUint16(DCM_Columns, 256);
        ds->putAndInsertString(DCM_PixelSpacing, "0.9\\0.9");
    }
    char series[100];
    dcmGenerateUniqueIdentifier(series, SITE_SERIES_UID_ROOT);
    for (int k = 0; k < slices; ++k) {
        DcmFileFormat& ff = halves[std::size_t(k) % halves.size()];
        DcmDataset* ds = ff.getDataset();
        char sop[100];
        dcmGenerateUniqueIdentifier(sop, SITE_INSTANCE_UID_ROOT);
        ds->putAndInsertString(DCM_SeriesInstanceUID, series);
        ds->putAndInsertString(DCM_SOPInstanceUID, sop);
        ds->putAndInsertString(DCM_ImagePositionPatient,
                               ("-115.5\\-1.85\\" + std::to_string(double(k))).c_str());
        ds->putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0\\1\\0");
        ds->putAndInsertString(DCM_InstanceNumber, std::to_string(k + 1).c_str());
        ds->putAndInsertString(DCM_SliceLocation, std::to_string(double(k)).c_str());
        ds->putAndInsertString(DCM_SliceThickness, "1");
        ff.getMetaInfo()->putAndInsertString(DCM_MediaStorageSOPInstanceUID, sop);
        char name[32];
        std::snprintf(name, sizeof name, "IM%04d.dcm", k);
        ASSERT_TRUE(ff.saveFile((dir / name).c_str(), EXS_LittleEndianExplicit).good());
    }
}

struct ChildRun {
    int status = -1;
    double peakMb = 0;
    std::string err;
};

ChildRun render(const std::vector<std::string>& args, const fs::path& errFile) {
    std::vector<std::string> all{CLEARVIEW_RENDER_EXE};
    all.insert(all.end(), args.begin(), args.end());
    const ChildEnd end = runProcess(all, {.err = ChildStream::file(errFile.string())});
    ChildRun r;
    r.status = end.status();
    r.peakMb = end.peakRssKb / 1024.0;
    std::ifstream in(errFile);
    r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return r;
}

TEST(LargeStudy, ReducedWithANoticeAndWithinOneAndAHalfTimesTheBudget) {
    REQUIRE_SHARED_DATA();
    const fs::path dir = fs::temp_directory_path() / ("cv-large-study-" + std::to_string(getpid()));
    writeSeries(dir / "tall", 800);
    writeSeries(dir / "short", 4);
    if (HasFatalFailure())
        return;
    const std::string png = (dir / "out.png").string();
    const std::vector<std::string> common{"--size", "320x240", "--out", png, "--force"};
    auto with = [&](std::vector<std::string> args) {
        args.insert(args.end(), common.begin(), common.end());
        return args;
    };
    const ChildRun base = render(with({"--dicom", (dir / "short").string()}), dir / "err.txt");
    ASSERT_EQ(base.status, 0) << base.err;
    constexpr double kBudgetMb = 24;
    const ChildRun tall = render(
        with({"--dicom", (dir / "tall").string(), "--volume-budget", "24"}), dir / "err.txt");
    ASSERT_EQ(tall.status, 0) << tall.err;
    EXPECT_NE(tall.err.find("shown averaged over"), std::string::npos) << tall.err;
    EXPECT_NE(tall.err.find("volume memory budget of 24 MB"), std::string::npos) << tall.err;
    EXPECT_TRUE(fs::exists(png));
    // The reduced grid the notice names: on llvmpipe it and its texture fit the budget together.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(tall.err, m, std::regex(R"(blocks \((\d+)x(\d+)x(\d+) voxels)")))
        << tall.err;
    const double reducedMb = std::stod(m[1]) * std::stod(m[2]) * std::stod(m[3]) * 2 / (1 << 20);
    const bool software = tall.err.find("main memory") != std::string::npos;
    EXPECT_LE(reducedMb * (software ? 2 : 1), kBudgetMb) << tall.err;
    std::printf(
        "peak memory: baseline %.0f MB, 256x256x800 with a %.0f MB budget %.0f MB "
        "(%.2f x the budget above the baseline)\n",
        base.peakMb, kBudgetMb, tall.peakMb, (tall.peakMb - base.peakMb) / kBudgetMb);
    EXPECT_LE(tall.peakMb, 1.5 * kBudgetMb + base.peakMb);
    fs::remove_all(dir);
}

}  // namespace
}  // namespace clearview
