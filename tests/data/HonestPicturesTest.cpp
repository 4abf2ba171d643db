// Pictures that never lie (docs/RENDERING.md, "No data" and "Values that are not HU"): what the
// picture shows must be in the data. A real adult chest
// (../shared/data/volumes/lidc-chest-8bit.mha, bytes 0-255) is written at test time as a DICOM CT
// series of its own values, whole and with 30 of its slices taken out; the abdomen sample (HU) and
// the GE head are written again as bytes of (HU + 1024) / 8, values that are not HU; the GE head's
// coarse stretch is slices, not a gap.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "app/common/PngFile.h"
#include "app/common/Study.h"
#include "io/DicomSeries.h"
#include "io/VolumeReaders.h"
#include "support/ImageCompare.h"
#include "support/RunCli.h"
#include "support/SeriesWriter.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const std::string kChestFile = "volumes/lidc-chest-8bit.mha";
constexpr int kFirstOut = 50, kLastOut = 79;  // the slices taken out, 30 of 133

const Volume& chestBytes() {
    static const Volume v = io::readVolumeFile(test::sharedData(kChestFile));
    return v;
}

// The chest as a DICOM series of its bytes, without the slices in `leaveOut`; once per run.
fs::path chestSeries(const std::string& name, const std::set<int>& leaveOut) {
    test::SeriesOptions o;
    o.leaveOut = leaveOut;
    return test::writeCtSeriesOnce(chestBytes(),
                                   fs::path(test::outputDir()) / "honest-pictures" / name, o);
}

std::set<int> takenOut() {
    std::set<int> k;
    for (int i = kFirstOut; i <= kLastOut; ++i)
        k.insert(i);
    return k;
}

// mm along the slice normal (as gaps_mm and the notices give positions) of chest slice k.
double alongNormal(int k) {
    const Grid& g = chestBytes().grid;
    const Vec3 n = normalize(cross(g.direction * Vec3{1, 0, 0}, g.direction * Vec3{0, 1, 0}));
    return dot(g.indexToLps({0, 0, double(k)}), n);
}

json runJson(const std::vector<std::string>& args, int expectStatus = 0) {
    const test::CliResult r = test::runCli(args);
    EXPECT_EQ(r.status, expectStatus) << r.err;
    if (r.status != 0)
        return json();
    return json::parse(r.out);
}

bool anyWarning(const json& info, const std::string& words) {
    for (const auto& w : info["warnings"])
        if (w.get<std::string>().find(words) != std::string::npos)
            return true;
    return false;
}

std::string point(Vec3 p) {
    char s[96];
    std::snprintf(s, sizeof s, "%.4f,%.4f,%.4f", p.x, p.y, p.z);
    return s;
}

TEST(HonestPictures, SlicesTakenOutAreNoDataAndTheKeptOnesExact) {
    REQUIRE_SHARED_DATA();
    const Volume& bytes = chestBytes();
    const Grid& g = bytes.grid;
    const fs::path whole = chestSeries("chest-whole", {});
    const fs::path gapped = chestSeries("chest-gap", takenOut());
    // Read in-process: every kept slice's voxels are the files' own, bit for bit.
    const Volume v = io::readDicomSeries(gapped.string(), "");
    ASSERT_EQ(v.gaps.size(), 1u);
    EXPECT_FALSE(v.gaps[0].filled);
    const double from = std::min(alongNormal(kFirstOut - 1), alongNormal(kLastOut + 1));
    const double to = std::max(alongNormal(kFirstOut - 1), alongNormal(kLastOut + 1));
    EXPECT_NEAR(v.gaps[0].fromMm, from, 1e-3);
    EXPECT_NEAR(v.gaps[0].toMm, to, 1e-3);
    EXPECT_NEAR(to - from, 31 * g.spacing.z, 1e-3) << "30 slices out: 31 slice distances";
    EXPECT_EQ(v.grid.dims[2], g.dims[2]) << "the grid keeps the slices' own distance";
    EXPECT_EQ(v.gaps[0].lastPlane - v.gaps[0].firstPlane + 1, 30);
    int compared = 0;
    for (int k = 0; k < g.dims[2]; ++k) {
        if (k >= kFirstOut && k <= kLastOut)
            continue;
        for (int j = 0; j < g.dims[1]; j += 17)
            for (int i = 0; i < g.dims[0]; i += 13) {
                const Vec3 idx = v.grid.lpsToIndex(g.indexToLps({double(i), double(j), double(k)}));
                const int ii = int(std::lround(idx.x)), jj = int(std::lround(idx.y)),
                          kk = int(std::lround(idx.z));
                ASSERT_LT(length(idx - Vec3{double(ii), double(jj), double(kk)}), 1e-3);
                ASSERT_EQ(v.at(ii, jj, kk), bytes.at(i, j, k))
                    << "slice " << k << " voxel " << i << ", " << j;
                ++compared;
            }
    }
    EXPECT_GT(compared, 10000);

    // The CLI: gaps_mm names the stretch, a probe in it answers null with the reason, kept
    // slices answer their own values; the whole series has no gap.
    const Vec3 inside = g.indexToLps({128, 128, 65}), kept = g.indexToLps({128, 128, 30});
    const std::vector<std::string> probes{"--probe-lps", point(inside), "--probe-lps", point(kept)};
    std::vector<std::string> args{"--dicom", gapped.string(), "--info"};
    args.insert(args.end(), probes.begin(), probes.end());
    const json info = runJson(args);
    ASSERT_EQ(info["gaps_mm"].size(), 1u);
    EXPECT_NEAR(info["gaps_mm"][0][0].get<double>(), from, 1e-3);
    EXPECT_NEAR(info["gaps_mm"][0][1].get<double>(), to, 1e-3);
    EXPECT_TRUE(info["probes"][0]["value"].is_null());
    EXPECT_EQ(info["probes"][0]["reason"], "no data");
    EXPECT_NEAR(info["probes"][1]["value"].get<double>(), bytes.at(128, 128, 30), 1e-6);
    EXPECT_TRUE(anyWarning(info, "no data there, not interpolated"));
    std::vector<std::string> wholeArgs{"--dicom", whole.string(), "--info"};
    wholeArgs.insert(wholeArgs.end(), probes.begin(), probes.end());
    const json all = runJson(wholeArgs);
    EXPECT_TRUE(all["gaps_mm"].empty());
    EXPECT_FALSE(anyWarning(all, "no slices between"));
    EXPECT_FALSE(anyWarning(all, "resampled"));
    EXPECT_FALSE(all["probes"][0]["value"].is_null());
}

TEST(HonestPictures, NoDataIsDrawnAsNothingAndItsFarSideAsACut) {
    REQUIRE_SHARED_DATA();
    const fs::path gapped = chestSeries("chest-gap", takenOut());
    const std::string out = test::outputDir() + "/honest-chest-gap-";
    // From the side, level, the centre ray runs inside the stretch: no surface there. With
    // --fill-gaps the interpolated skin is met (and the header says so).
    auto centre = [&](const std::vector<std::string>& extra, const std::string& png) {
        std::vector<std::string> args{"--dicom", gapped.string(), "--measure", "400,300",
                                      "--out",   out + png,       "--force",   "--annotate-header"};
        args.insert(args.end(), extra.begin(), extra.end());
        return runJson(args);
    };
    const json side = centre({"--view", "left"}, "left.png");
    ASSERT_FALSE(side.is_null());
    for (const auto& layer : side["measures"][0]["layers"])
        EXPECT_TRUE(layer["hit_lps"].is_null()) << "anatomy drawn where no slice is";
    const json filled = centre({"--view", "left", "--fill-gaps"}, "left-filled.png");
    ASSERT_FALSE(filled.is_null());
    EXPECT_FALSE(filled["measures"][0]["layers"][0]["hit_lps"].is_null());
    // From above at 40 degrees, down the image's middle column: the rays that cross the stretch
    // meet the lower part's top, a cut face on the stretch's side, with no proximity figure.
    std::vector<std::string> column{"--dicom", gapped.string(), "--rotate", "0,40"};
    for (int y = 300; y < 560; y += 10)
        for (const std::string& a : {std::string("--measure"), "400," + std::to_string(y)})
            column.push_back(a);
    const json above = runJson(column);
    ASSERT_FALSE(above.is_null());
    // The inferior part's top: the kept slice next to the stretch with the smaller z.
    const Grid& g = chestBytes().grid;
    const double lower = std::min(g.indexToLps({0, 0, double(kFirstOut - 1)}).z,
                                  g.indexToLps({0, 0, double(kLastOut + 1)}).z);
    int cuts = 0;
    for (const json& m : above["measures"]) {
        const json& hit = m["layers"][0]["hit_lps"];
        if (hit.is_null() || !m["layers"][0]["on_cut"].get<bool>())
            continue;
        const Vec3 p{hit[0].get<double>(), hit[1].get<double>(), hit[2].get<double>()};
        EXPECT_NEAR(p.z, lower, 0.1) << "a cut face is the stretch's side";
        EXPECT_TRUE(m["normal_distance_mm"].is_null());
        ++cuts;
    }
    EXPECT_GE(cuts, 3) << above.dump();
}

// A thick slab (--slice with --slab, the window's reslicer) that reaches into the stretch without
// slices is no data, hatched, not a projection of the slices on either side of it; one that stays
// among the kept slices is theirs.
TEST(HonestPictures, ASlabReachingIntoMissingSlicesIsNoData) {
    REQUIRE_SHARED_DATA();
    const fs::path gapped = chestSeries("chest-gap", takenOut());
    const Grid& g = chestBytes().grid;
    // Three kept slices from the stretch, through the middle of the slice.
    const Vec3 at = g.indexToLps({(g.dims[0] - 1) / 2.0, (g.dims[1] - 1) / 2.0, kFirstOut - 3.0});
    auto hatchedShare = [&](double slabMm) {
        const fs::path out = fs::path(test::outputDir()) / "honest-chest-gap-slab.png";
        fs::remove(out);
        const test::CliResult r =
            test::runCli({"--dicom", gapped.string(), "--slice", "axial:" + point(at), "--slab",
                          std::to_string(slabMm), "--window", "255,128", "--out", out.string()});
        EXPECT_EQ(r.status, 0) << r.err;
        if (r.status != 0)
            return -1.0;
        const render::RgbaImage im = app::readPng(out.string());
        int hatched = 0;
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x) {
                const uint8_t* p = im.at(x, y);
                hatched += (p[0] == 58 && p[1] == 44 && p[2] == 44) ||
                           (p[0] == 30 && p[1] == 24 && p[2] == 24);
            }
        return double(hatched) / (im.width * im.height);
    };
    const double s = g.spacing.z;
    EXPECT_EQ(hatchedShare(0), 0) << "a kept slice is data";
    EXPECT_EQ(hatchedShare(2 * s), 0) << "+-1 slice: all kept";
    EXPECT_EQ(hatchedShare(8 * s), 1) << "+-4 slices reach two missing ones: no data throughout";
}

// The same study with its HU stored as bytes of (HU + 1024) / 8, no rescale, as a DICOM series.
void writeAsBytes(const Volume& hu, const fs::path& to) {
    Volume bytes = hu;
    for (int16_t& v : bytes.voxels)
        v = int16_t(std::clamp<long>(std::lround((v + 1024) / 8.0), 0, 255));
    test::writeCtSeries(bytes, to);
}

// The default skin's and bone's hits under the image's centre.
std::array<Vec3, 2> centreHits(const std::vector<std::string>& input) {
    std::vector<std::string> args = input;
    for (const char* a : {"--measure", "400,300"})
        args.emplace_back(a);
    const json j = runJson(args);
    std::array<Vec3, 2> p{};
    for (int l = 0; l < 2; ++l) {
        const json& h = j["measures"][0]["layers"][l]["hit_lps"];
        EXPECT_FALSE(h.is_null()) << "layer " << l << " misses the centre";
        if (!h.is_null())
            p[std::size_t(l)] = {h[0].get<double>(), h[1].get<double>(), h[2].get<double>()};
    }
    return p;
}

TEST(HonestPictures, BytesOfHuAreNotHuAndTheirLevelsLandWhereTheHuOnesDo) {
    REQUIRE_SHARED_DATA();
    struct Case {
        const char* name;
        std::vector<std::string> input;  // the study in HU
    };
    const Case cases[] = {
        {"abdomen", {"--volume", test::sharedData("labels/totalseg-abdomen-ct.nii.gz")}},
        {"ge-head", {"--dicom", test::sharedData("ct/ge-head-tilt-gaps")}}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        app::StudyRequest request;
        (c.input[0] == "--volume" ? request.volumeFile : request.dicomFolder) = c.input[1];
        const app::Study study = app::loadStudy(request);
        ASSERT_TRUE(study.volume.values.hounsfield);
        const fs::path bytes =
            fs::path(test::outputDir()) / "honest-pictures" / (std::string(c.name) + "-bytes");
        fs::remove_all(bytes);
        writeAsBytes(study.volume, bytes);
        const json info = runJson({"--dicom", bytes.string(), "--info"});
        EXPECT_TRUE(anyWarning(info, "values are not Hounsfield units"));
        EXPECT_EQ(info["values"], "not HU");
        EXPECT_FALSE(anyWarning(runJson({c.input[0], c.input[1], "--info"}),
                                "values are not Hounsfield units"));
        const auto b = centreHits({"--dicom", bytes.string()}), h = centreHits(c.input);
        EXPECT_LT(length(b[0] - h[0]), 3.0) << "the skin";
        EXPECT_LT(length(b[1] - h[1]), 5.0) << "the bone";
    }
}

TEST(HonestPictures, TheLidcChestIsNotHuAndShowsItsSkinOverItsBones) {
    REQUIRE_SHARED_DATA();
    const std::string bytes = test::sharedData(kChestFile);
    const json info = runJson({"--volume", bytes, "--info"});
    EXPECT_TRUE(anyWarning(info, "values are not Hounsfield units"));
    EXPECT_EQ(info["values"], "not HU");
    // The skin at the centre lies in front of the bone (was: the box itself the skin, or the
    // ribs); look at honest-lidc-chest.png.
    const auto p =
        centreHits({"--volume", bytes, "--out", test::outputDir() + "/honest-lidc-chest.png",
                    "--force", "--annotate-header"});
    // Over the lower sternum of this thin chest, whose fat lies at the floor with the air, 2.1 mm.
    EXPECT_GT(p[1].y - p[0].y, 1.5) << "the skin lies in front of the bone it covers";
    // The levels as fitted (docs/RENDERING.md, "Values that are not HU"): soft tissue at its
    // heaviest peak (about 20), not the bump of contrast and dense bone at 129; the bone where
    // the ribs are whole, seen from the front at each level: 40 to 65 (broken at 100,
    // moth-eaten at 149).
    EXPECT_TRUE(anyWarning(info, "soft tissue at about 19)")) << info.dump();
    const fs::path session = fs::path(test::outputDir()) / "honest-pictures" / "lidc-levels.json";
    const test::CliResult saved = test::runCli({"--volume", bytes, "--size", "80x60", "--out",
                                                test::outputDir() + "/honest-lidc-levels.png",
                                                "--save-session", session.string(), "--force"});
    ASSERT_EQ(saved.status, 0) << saved.err;
    std::ifstream in(session);
    const json levels = json::parse(in);
    const double skin = levels["layers"][0]["iso_hu"].get<double>(),
                 bone = levels["layers"][1]["iso_hu"].get<double>();
    EXPECT_NEAR(skin, 10, 2);
    EXPECT_GE(bone, 40);
    EXPECT_LE(bone, 65);
    // Table removal's level is fitted too: the table under the back goes.
    const test::CliResult removed = test::runCli({"--volume", bytes, "--remove-table", "--info"});
    EXPECT_EQ(removed.status, 0) << removed.err;
    EXPECT_NE(removed.err.find("table removal: removed"), std::string::npos) << removed.err;
}

TEST(HonestPictures, TheGeHeadsCoarseStretchIsSlicesAndFourTakenOutAreNot) {
    REQUIRE_SHARED_DATA();
    // Between 19.4 and 110.4 mm the GE head has 14 slices 7 mm thick and 7 mm apart (4 mm
    // elsewhere): every millimetre is covered by a slice, and the rule (wider than twice the
    // usual 4 mm) says so. Interpolated, and said so; no gap.
    const std::string head = test::sharedData("ct/ge-head-tilt-gaps");
    const json info = runJson({"--dicom", head, "--info"});
    EXPECT_TRUE(info["gaps_mm"].empty()) << info.dump();
    EXPECT_TRUE(anyWarning(info, "farther apart than the usual 4.00 mm between 19.4 and 110.4 mm"));
    // Four of those slices taken out (files 18 to 21): 35 mm without a slice is no data.
    const fs::path copy = fs::path(test::outputDir()) / "honest-pictures" / "ge-head-gap";
    fs::remove_all(copy);
    fs::create_directories(copy);
    for (const auto& f : fs::directory_iterator(head)) {
        const std::string name = f.path().filename().string();
        if (name != "18.dcm" && name != "19.dcm" && name != "20.dcm" && name != "21.dcm")
            fs::copy_file(f.path(), copy / name);
    }
    const json gapped = runJson({"--dicom", copy.string(), "--info"});
    ASSERT_EQ(gapped["gaps_mm"].size(), 1u) << gapped.dump();
    const double from = gapped["gaps_mm"][0][0].get<double>(),
                 to = gapped["gaps_mm"][0][1].get<double>();
    EXPECT_NEAR(to - from, 35.0, 0.1);
    bool said = false;
    for (const auto& r : gapped["reconstructions"])
        said = said || r.get<std::string>().rfind("no data between", 0) == 0;
    EXPECT_TRUE(said) << gapped["reconstructions"].dump();
}

}  // namespace
}  // namespace clearview
