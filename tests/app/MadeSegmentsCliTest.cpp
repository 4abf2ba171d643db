// Segments made on the command line (docs/CLI.md, "Making segments"): --segment-add on real
// bodies, used at once as layers, saved as a Slicer segmentation and as DICOM-SEG, and read back.
//  - The abdomen sample (TotalSegmentator's example CT, no contrast: its aorta's blood lies at a
//    median 41 HU, as the muscles and organs about it): a segment grown from one seed in the aorta
//    against TotalSegmentator's aorta label (Dice).
//  - A real adult chest (../shared/data/volumes/lidc-chest-8bit.mha, bytes): bone in the file's
//    own values, and the same chest written at test time as a DICOM CT series (HU = 8 x byte -
//    1000, so the bone:threshold=200..3000 HU is byte 150 and up): the DICOM-SEG passes
//    dciodvfy, lies in the chest's study, references its series, and reads back with exactly the
//    voxels an independent count finds (the series' pixels read with DCMTK here, the largest
//    26-connected component found by a plain flood fill).
#include <gtest/gtest.h>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "app/common/MadeSegments.h"
#include "app/common/Session.h"
#include "io/VolumeReaders.h"
#include "segmentation/SegmentEditing.h"
#include "support/ImageCompare.h"
#include "support/Paths.h"
#include "support/RunCli.h"
#include "support/SeriesWriter.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

fs::path outDir(const std::string& name) {
    fs::path d = test::freshOutputPath("made-segments", name);
    fs::create_directories(d);
    return d;
}

json infoOf(const std::vector<std::string>& args) {
    std::vector<std::string> a = args;
    a.emplace_back("--info");
    const test::CliResult r = test::runCli(a);
    EXPECT_EQ(r.status, 0) << r.err;
    if (r.status != 0)
        return json::object();
    return json::parse(r.out);
}

// Label name -> voxels, from --info.
std::map<std::string, std::size_t> voxelsByName(const json& info) {
    std::map<std::string, std::size_t> out;
    for (const json& l : info.value("labels", json::array()))
        out[l["name"].get<std::string>()] = l["voxels"].get<std::size_t>();
    return out;
}

// The abdomen's aorta: a seed at its centre on slice 90 (LPS mm), blood from 15 to 100 HU (the
// aorta label's values lie at 7..67 HU from the 5th to the 95th percentile, median 41), grown
// outside the organs, veins, psoas muscles and iliac arteries beside it that the map names (the
// Segment Editor's "edit outside these segments": on this CT without contrast the blood touches
// them at the same HU), a 3 mm opening cutting the contacts left, a 3 mm closing.
const std::string kSeed = "seed=16,-161.3,364.3";
const std::string kNeighbours =
    "liver+spleen+stomach+inferior_vena_cava+portal_vein_and_splenic_vein+iliopsoas_left+"
    "iliopsoas_right+iliac_vena_left+iliac_vena_right+iliac_artery_left+iliac_artery_right";
const std::string kAorta =
    "grown:threshold=15..100:minus=" + kNeighbours + ":opening=3:" + kSeed + ":closing=3";

double dice(const std::string& recipe) {
    const json info = infoOf({"--sample", "abdomen", "--segment-add", recipe, "--segment-add",
                              "both:plus=aorta:within=grown"});
    auto n = voxelsByName(info);
    EXPECT_GT(n["aorta"], 1000u);
    return 2.0 * double(n["both"]) / double(n["aorta"] + n["grown"]);
}

TEST(MadeSegmentsCli, AortaGrownFromASeedMatchesTotalSegmentator) {
    const double d = dice(kAorta);
    EXPECT_GE(d, 0.8) << kAorta;
    // Threshold and seed alone run into every organ at blood's HU: said here, measured.
    const double plain = dice("grown:threshold=15..100:" + kSeed);
    EXPECT_LT(plain, 0.1);
    std::cout << "aorta Dice " << d << " (threshold and seed alone: " << plain << ")\n";
}

TEST(MadeSegmentsCli, MadeSegmentIsALayerAtOnce) {
    const fs::path d = outDir("layer");
    const std::string png = (d / "aorta.png").string();
    const test::CliResult r =
        test::runCli({"--sample", "abdomen", "--segment-add", kAorta, "--focus", "segment:grown",
                      "--importance", "distance", "--closest", "grown", "--measure", "200,150",
                      "--out", png, "--size", "400x300", "--view", "anterior"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::is_regular_file(png));
    const json j = json::parse(r.out);
    ASSERT_TRUE(j.contains("closest")) << r.out;
    EXPECT_GT(j["closest"]["distance_mm"].get<double>(), 0);
    EXPECT_LT(j["closest"]["distance_mm"].get<double>(), 150);
    ASSERT_TRUE(j.contains("measures"));
    EXPECT_NE(r.err.find("segment \"grown\" made"), std::string::npos) << r.err;
}

// The chest as HU: byte b -> 8 b - 1000 (air 0 -> -1000 HU, soft tissue ~130 -> 40 HU).
const Volume& chestBytes() {
    static const Volume v = io::readVolumeFile(test::sharedData("volumes/lidc-chest-8bit.mha"));
    return v;
}

// One series per test: ctest may run tests side by side.
fs::path chestSeries(const std::string& name) {
    test::SeriesOptions o;  // the bytes stored, read as 8 x byte - 1000 HU
    o.slope = 8;
    o.intercept = -1000;
    return test::writeCtSeriesOnce(chestBytes(),
                                   fs::path(test::outputDir()) / "made-segments" / name, o);
}

struct SeriesFacts {
    std::string study, series, patient;
    std::set<std::string> instances;
    std::size_t largestBone = 0;  // voxels of 200..3000 HU, the largest 26-connected part
};

// The series read with DCMTK alone (stored values x slope + intercept), slices ordered along
// their normal, and a flood fill over 26 neighbours.
SeriesFacts readSeriesFacts(const fs::path& dir) {
    SeriesFacts f;
    struct Slice {
        double along;
        std::vector<uint8_t> bone;
    };
    std::vector<Slice> slices;
    int rows = 0, cols = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        DcmFileFormat ff;
        EXPECT_TRUE(ff.loadFile(e.path().c_str()).good()) << e.path();
        DcmDataset* ds = ff.getDataset();
        OFString s;
        ds->findAndGetOFString(DCM_StudyInstanceUID, s);
        f.study = s.c_str();
        ds->findAndGetOFString(DCM_SeriesInstanceUID, s);
        f.series = s.c_str();
        ds->findAndGetOFString(DCM_PatientID, s);
        f.patient = s.c_str();
        ds->findAndGetOFString(DCM_SOPInstanceUID, s);
        f.instances.insert(s.c_str());
        Uint16 r = 0, c = 0;
        ds->findAndGetUint16(DCM_Rows, r);
        ds->findAndGetUint16(DCM_Columns, c);
        rows = r;
        cols = c;
        Float64 slope = 1, intercept = 0, o[6], p[3];
        ds->findAndGetFloat64(DCM_RescaleSlope, slope);
        ds->findAndGetFloat64(DCM_RescaleIntercept, intercept);
        for (unsigned long i = 0; i < 6; ++i)
            ds->findAndGetFloat64(DCM_ImageOrientationPatient, o[i], i);
        for (unsigned long i = 0; i < 3; ++i)
            ds->findAndGetFloat64(DCM_ImagePositionPatient, p[i], i);
        const Vec3 n = cross(Vec3{o[0], o[1], o[2]}, Vec3{o[3], o[4], o[5]});
        // Pixel Representation 1: the 16-bit words are signed.
        const Uint16* px = nullptr;
        if (!ds->findAndGetUint16Array(DCM_PixelData, px).good() || !px) {
            ADD_FAILURE() << e.path() << ": no pixel data";
            return f;
        }
        Slice sl{dot(Vec3{p[0], p[1], p[2]}, n), std::vector<uint8_t>(std::size_t(r) * c)};
        for (std::size_t i = 0; i < sl.bone.size(); ++i) {
            const double hu = int16_t(px[i]) * slope + intercept;
            sl.bone[i] = hu >= 200 && hu <= 3000;
        }
        slices.push_back(std::move(sl));
    }
    std::sort(slices.begin(), slices.end(),
              [](const Slice& a, const Slice& b) { return a.along < b.along; });
    const int nz = int(slices.size());
    std::vector<int> seen(std::size_t(rows) * cols * nz, 0);
    auto at = [&](int x, int y, int z) { return (std::size_t(z) * rows + y) * cols + x; };
    std::vector<std::array<int, 3>> stack;
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < rows; ++y)
            for (int x = 0; x < cols; ++x) {
                if (!slices[std::size_t(z)].bone[std::size_t(y) * cols + x] || seen[at(x, y, z)])
                    continue;
                std::size_t size = 0;
                stack.push_back({x, y, z});
                seen[at(x, y, z)] = 1;
                while (!stack.empty()) {
                    const auto [a, b, c] = stack.back();
                    stack.pop_back();
                    ++size;
                    for (int dz = -1; dz <= 1; ++dz)
                        for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx) {
                                const int u = a + dx, v = b + dy, w = c + dz;
                                if (u < 0 || v < 0 || w < 0 || u >= cols || v >= rows || w >= nz)
                                    continue;
                                if (!slices[std::size_t(w)].bone[std::size_t(v) * cols + u] ||
                                    seen[at(u, v, w)])
                                    continue;
                                seen[at(u, v, w)] = 1;
                                stack.push_back({u, v, w});
                            }
                }
                f.largestBone = std::max(f.largestBone, size);
            }
    return f;
}

TEST(MadeSegmentsCli, ChestBoneInTheFilesOwnValues) {
    // Bytes 150..255 are 200..1040 HU of the DICOM chest below: the same voxels.
    const SeriesFacts facts = readSeriesFacts(chestSeries("chest-series-a"));
    ASSERT_GT(facts.largestBone, 5000u);
    const json info = infoOf({"--volume", test::sharedData("volumes/lidc-chest-8bit.mha"),
                              "--segment-add", "bone:threshold=150..255:islands=largest"});
    EXPECT_EQ(info["values"], "not HU");
    EXPECT_EQ(voxelsByName(info)["bone"], facts.largestBone);
    for (const json& l : info["labels"])
        if (l["name"] == "bone") {
            EXPECT_NEAR(l["volume_ml"].get<double>(),
                        double(facts.largestBone) * 1.40625 * 1.40625 * 2.5 / 1000, 1);
            EXPECT_EQ(l["centroid_lps"].size(), 3u);
        }
}

TEST(MadeSegmentsCli, ChestBoneAsDicomSegInTheStudyReadsBackWithTheSameVoxels) {
    const fs::path series = chestSeries("chest-series-b");
    const SeriesFacts facts = readSeriesFacts(series);
    const fs::path d = outDir("chest");
    const std::string seg = (d / "bone-seg.dcm").string(), nrrd = (d / "bone.seg.nrrd").string(),
                      png = (d / "bone.png").string();
    const test::CliResult r = test::runCli({"--dicom", series.string(), "--segment-add",
                                            "bone:threshold=200..3000:islands=largest", "--focus",
                                            "segment:bone", "--out", png, "--size", "320x240",
                                            "--save-segments", nrrd, "--export-seg", seg});
    ASSERT_EQ(r.status, 0) << r.err;
    for (const std::string& f : {seg, nrrd, png})
        EXPECT_TRUE(fs::is_regular_file(f)) << f;

    // dciodvfy finds no error.
    if (std::system("command -v dciodvfy >/dev/null 2>&1") == 0) {
        const std::string report = seg + ".dciodvfy";
        std::system(
            ("dciodvfy " + test::shellQuote(seg) + " >" + test::shellQuote(report) + " 2>&1")
                .c_str());
        std::ifstream in(report);
        int lines = 0;
        for (std::string line; std::getline(in, line); ++lines)
            EXPECT_NE(line.rfind("Error", 0), 0u) << line;
        EXPECT_GT(lines, 0);
    } else {
        ADD_FAILURE() << "dciodvfy (Debian dicom3tools) is not installed";
    }

    // In the chest's study, for its patient, referencing its series and every slice.
    DcmFileFormat ff;
    ASSERT_TRUE(ff.loadFile(seg.c_str()).good());
    DcmDataset* ds = ff.getDataset();
    OFString v;
    ds->findAndGetOFString(DCM_StudyInstanceUID, v);
    EXPECT_EQ(v.c_str(), facts.study);
    ds->findAndGetOFString(DCM_PatientID, v);
    EXPECT_EQ(v.c_str(), facts.patient);
    ds->findAndGetOFString(DCM_SeriesInstanceUID, v);
    EXPECT_NE(v.c_str(), facts.series);
    ds->findAndGetOFString(DCM_Modality, v);
    EXPECT_EQ(v, "SEG");
    DcmItem* ref = nullptr;
    ASSERT_TRUE(ds->findAndGetSequenceItem(DCM_ReferencedSeriesSequence, ref, 0).good());
    ref->findAndGetOFString(DCM_SeriesInstanceUID, v);
    EXPECT_EQ(v.c_str(), facts.series);
    DcmSequenceOfItems* instances = nullptr;
    ASSERT_TRUE(ref->findAndGetSequence(DCM_ReferencedInstanceSequence, instances).good());
    std::set<std::string> referenced;
    for (unsigned long i = 0; i < instances->card(); ++i) {
        instances->getItem(i)->findAndGetOFString(DCM_ReferencedSOPInstanceUID, v);
        referenced.insert(v.c_str());
    }
    EXPECT_EQ(referenced, facts.instances);
    // Each frame's source slice is one of the series'.
    DcmItem* frame = nullptr;
    ASSERT_TRUE(ds->findAndGetSequenceItem(DCM_PerFrameFunctionalGroupsSequence, frame, 0).good());
    DcmItem *derivation = nullptr, *source = nullptr;
    ASSERT_TRUE(frame->findAndGetSequenceItem(DCM_DerivationImageSequence, derivation, 0).good());
    ASSERT_TRUE(derivation->findAndGetSequenceItem(DCM_SourceImageSequence, source, 0).good());
    source->findAndGetOFString(DCM_ReferencedSOPInstanceUID, v);
    EXPECT_TRUE(facts.instances.count(v.c_str())) << v;
    // The segment's label, its codes (SCT bone tissue), colour.
    DcmItem* segment = nullptr;
    ASSERT_TRUE(ds->findAndGetSequenceItem(DCM_SegmentSequence, segment, 0).good());
    segment->findAndGetOFString(DCM_SegmentLabel, v);
    EXPECT_EQ(v, "bone");
    DcmItem* type = nullptr;
    ASSERT_TRUE(
        segment->findAndGetSequenceItem(DCM_SegmentedPropertyTypeCodeSequence, type, 0).good());
    type->findAndGetOFString(DCM_CodeValue, v);
    EXPECT_EQ(v, "272673000");
    EXPECT_TRUE(segment->tagExists(DCM_RecommendedDisplayCIELabValue));

    // Read back through our own reader, from either file: exactly the independent count.
    for (const std::string& labels : {seg, nrrd}) {
        const json info = infoOf({"--dicom", series.string(), "--labels", labels});
        EXPECT_EQ(voxelsByName(info)["bone"], facts.largestBone) << labels;
    }
    std::cout << "chest bone: " << facts.largestBone << " voxels (200..3000 HU, largest)\n";
}

TEST(MadeSegmentsCli, BadInputNamesTheRuleAndWritesNothing) {
    const fs::path d = outDir("bad");
    const std::string out = (d / "x.seg.nrrd").string();
    struct Case {
        std::string recipe;
        int status;
        std::string says;
    };
    const std::vector<Case> cases = {
        {"x:threshold=150..600:seed=900,0,0", 3, "seed=900,0,0 lies outside the volume"},
        {"x:threshold=150..600:" + kSeed, 3, "lies at 45 HU, outside threshold=150..600"},
        {"x:threshold=5000..6000", 3, "threshold=5000..6000 leaves no voxel"},
        {"liver:threshold=0..100", 3, "has a segment named \"liver\" already"},
        {"x:threshold=0..100:minus=nothing", 3, "no segment named \"nothing\""},
        {"x:thresold=0..100", 2, "rule \"thresold=0..100\" is not one of"},
        {"x:threshold=100", 2, "rule \"threshold=100\" needs LO..HI"},
        {"x:margin=3", 2, "the rules make no voxel"},
        {"x:threshold=0..100:islands=seeded", 2, "give seed=X,Y,Z before it"},
        {"x:seed=1,2", 2, "rule \"seed=1,2\" needs X,Y,Z"},
        {"x:seed=1,2,3", 2, "rule \"seed=1,2,3\" needs a segment to work on"},
        {"a,b:threshold=0..100", 2, "holds one of : , + ="},
    };
    for (const Case& c : cases) {
        const test::CliResult r =
            test::runCli({"--sample", "abdomen", "--segment-add", "ok:threshold=200..3000",
                          "--segment-add", c.recipe, "--save-segments", out});
        EXPECT_EQ(r.status, c.status) << c.recipe << ": " << r.err;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << c.recipe << ": " << r.err;
        EXPECT_FALSE(fs::exists(out)) << c.recipe;
    }
    // The same name twice, and --export-seg from a volume file (no series to reference).
    test::CliResult r = test::runCli({"--sample", "abdomen", "--segment-add", "a:threshold=0..100",
                                      "--segment-add", "a:threshold=0..50", "--info"});
    EXPECT_EQ(r.status, 2) << r.err;
    r = test::runCli({"--sample", "abdomen", "--segment-add", "a:threshold=200..3000",
                      "--export-seg", (d / "x.dcm").string()});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find("the input must be a DICOM series"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "x.dcm"));
}

TEST(MadeSegmentsCli, SessionReplaysTheSameVoxels) {
    const fs::path d = outDir("session");
    const std::string session = (d / "s.json").string();
    const test::CliResult r =
        test::runCli({"--sample", "abdomen", "--segment-add", kAorta, "--focus", "segment:grown",
                      "--size", "160x120", "--save-session", session});
    ASSERT_EQ(r.status, 0) << r.err;
    const json saved = json::parse(std::ifstream(session));
    ASSERT_EQ(saved["input"]["made_segments"].size(), 1u);
    EXPECT_EQ(saved["input"]["made_segments"][0], kAorta);
    const auto direct = voxelsByName(infoOf({"--sample", "abdomen", "--segment-add", kAorta}));
    const auto replayed = voxelsByName(infoOf({"--session", session}));
    EXPECT_EQ(replayed.at("grown"), direct.at("grown"));
}

// A made segment edited by hand (a brush dab, as the window's Segment Editor paints it) is no
// recipe any more: a session keeps its voxels in SESSION.segments.seg.nrrd beside it, and opening
// the session makes it again, voxel for voxel.
TEST(MadeSegmentsCli, HandMadeSegmentsKeptBesideTheSessionOpenAgain) {
    const fs::path d = outDir("by-hand");
    app::StudyRequest request;
    request.sample = "abdomen";
    request.segmentRecipes = {kAorta};
    app::Study study = app::loadStudy(request);
    ASSERT_EQ(study.made.size(), 1u);
    const int value = study.made[0].value;
    seg::BitMask mask = app::studySegmentMask(study, value);
    const std::size_t grown = mask.count();
    seg::paintBrush(mask, {{16, -161.3, 390}, 12, std::nullopt}, false);
    ASSERT_GT(mask.count(), grown);
    app::setMadeSegmentVoxels(study, value, mask);
    EXPECT_TRUE(study.made[0].recipe.empty());
    EXPECT_EQ(app::studySegmentMask(study, "grown"), mask);

    const std::string sessionPath = (d / "case.json").string();
    const std::string kept = app::madeSegmentsFileFor(sessionPath);
    EXPECT_EQ(fs::path(kept).filename(), "case.segments.seg.nrrd");
    app::writeMadeSegments(kept, study);
    app::Session session;
    session.study.sample = "abdomen";
    session.study.madeSegmentsFile = kept;
    app::writeSession(sessionPath, session, true);

    const app::Study again = app::loadStudy(app::readSession(sessionPath).study);
    ASSERT_EQ(again.made.size(), 1u);
    EXPECT_TRUE(again.made[0].recipe.empty());
    EXPECT_EQ(app::studySegmentMask(again, "grown"), mask);
    EXPECT_EQ(voxelsByName(infoOf({"--session", sessionPath}))["grown"], mask.count());
    // The kept file is an input of the session: nothing writes over it.
    const test::CliResult r =
        test::runCli({"--session", sessionPath, "--save-segments", kept, "--force"});
    EXPECT_EQ(r.status, 3) << r.err;
}

}  // namespace
}  // namespace clearview
