// Report images (docs/CLI.md, View, cropping and output): annotations drawn with a real font
// (antialiased, scaled to the image), the header block's text, the scale bar's label; DICOM
// Secondary Captures of every shared series at a chosen size with the annotations, valid by
// dciodvfy; orbit movies read back frame by frame against stills at the same angles, and no file
// from a movie that did not finish.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <thread>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include "app/common/Annotations.h"
#include "app/common/Movie.h"
#include "app/common/PngFile.h"
#include "app/common/Presets.h"
#include "app/common/Study.h"
#include "io/VolumeReaders.h"
#include "render/Camera.h"
#include "support/DicomChecks.h"
#include "support/ImageCompare.h"
#include "support/MovieRead.h"
#include "support/RunCli.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::runCli;

fs::path scratch(const std::string& name) {
    return test::freshOutputPath("report-scratch", name);
}

render::RgbaImage uniform(int w, int h, uint8_t grey) {
    render::RgbaImage im;
    im.width = w;
    im.height = h;
    im.pixels.assign(std::size_t(w) * std::size_t(h) * 4, grey);
    for (std::size_t i = 3; i < im.pixels.size(); i += 4)
        im.pixels[i] = 255;
    return im;
}

// A 200 mm cube of a CT with the study fields a header shows (no DICOM files behind it).
Volume phantom() {
    Volume v;
    v.grid.dims = {200, 200, 200};
    v.study.modality = "CT";
    v.study.studyDate = "20190304";
    v.study.studyDescription = "ABDOMEN";
    v.study.patientName = "Doe^Jane";
    v.study.patientId = "X123";
    v.study.sourcePath = "/data/phantom.nrrd";
    return v;
}

render::ViewSettings view() {
    render::ViewSettings s = app::skinBonePreset();
    s.hasFocusPoint = true;
    s.focusPoint = {100, 100, 100};
    s.radiusMm = 40;
    return s;
}

render::RgbaImage annotated(int w, int h, uint8_t grey, const app::AnnotationOptions& o,
                            const render::ViewSettings& s = view()) {
    const Volume v = phantom();
    render::RgbaImage im = uniform(w, h, grey);
    app::burnAnnotations(im, render::makeCamera(s.camera, v.grid, w, h), s, v, o);
    return im;
}

// The height in pixels of what is brighter than `level` in the box {x0, y0, x1, y1}.
int inkHeight(const render::RgbaImage& im, int x0, int y0, int x1, int y1, int level = 160) {
    int top = y1, bottom = y0 - 1;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            if (im.at(x, y)[0] > level) {
                top = std::min(top, y);
                bottom = std::max(bottom, y);
            }
    return bottom - top + 1;
}

TEST(ReportImage, LettersAreAntialiased) {
    // On mid grey: a bitmap font gives three values (outline, grey, white); a rasterised one
    // blends its edges into many.
    const render::RgbaImage im = annotated(800, 600, 128, {true, false, false, false});
    std::set<int> levels;
    for (int y = 250; y < 350; ++y)
        for (int x = 0; x < 80; ++x)  // the left edge's "R"
            levels.insert(im.at(x, y)[0]);
    EXPECT_GE(levels.size(), 30u) << "grey levels at the glyph's edges";
    EXPECT_TRUE(levels.count(255)) << "the letter itself is white";
}

TEST(ReportImage, GlyphsScaleWithTheImage) {
    const app::AnnotationOptions letters{true, false, false, false};
    const render::RgbaImage small = annotated(800, 600, 0, letters);
    const render::RgbaImage large = annotated(4000, 3000, 0, letters);
    // The top edge's letter ("S" in an anterior view), in the top middle of the image.
    const int hs = inkHeight(small, 340, 0, 460, 100);
    const int hl = inkHeight(large, 1700, 0, 2300, 500);
    EXPECT_GE(hs, 16) << "legible at 800x600";
    EXPECT_NEAR(double(hl) / hs, 5.0, 0.3) << hs << " and " << hl << " pixels high";
    EXPECT_NEAR(app::annotationSizes(3000).letterPx / double(app::annotationSizes(600).letterPx), 5,
                0.05);
}

TEST(ReportImage, AnnotationsMatchTheirBaseline) {
    const render::RgbaImage im = annotated(800, 600, 70, {true, true, true, true});
    const std::string diff = test::matchesBaseline(im, "annotations-header-800x600", 8, 0.002);
    EXPECT_TRUE(diff.empty()) << diff;
}

TEST(ReportImage, ScaleBarSaysWhereItHolds) {
    EXPECT_EQ(app::scaleBarLabel(50, true), "50 mm at the hotspot's depth");
    EXPECT_EQ(app::scaleBarLabel(20, false), "20 mm at the volume's centre");
    // The label is drawn: with and without a hotspot the bottom left differs.
    render::ViewSettings none = view();
    none.hasFocusPoint = false;
    const render::RgbaImage a = annotated(800, 600, 0, {false, true, false, false});
    const render::RgbaImage b = annotated(800, 600, 0, {false, true, false, false}, none);
    int differing = 0;
    for (int y = 520; y < 600; ++y)
        for (int x = 0; x < 400; ++x)
            differing += a.at(x, y)[0] != b.at(x, y)[0];
    EXPECT_GT(differing, 100);
}

TEST(ReportImage, HeaderOfTheGeHead) {
    REQUIRE_SHARED_DATA();
    app::StudyRequest r;
    r.dicomFolder = test::sharedData("ct/ge-head-tilt-gaps");
    const app::Study study = app::loadStudy(r);
    DcmFileFormat f;
    ASSERT_TRUE(f.loadFile(study.volume.study.files.front().c_str()).good());
    OFString number, date, id;
    f.getDataset()->findAndGetOFString(DCM_SeriesNumber, number);
    f.getDataset()->findAndGetOFString(DCM_StudyDate, date);
    f.getDataset()->findAndGetOFString(DCM_PatientID, id);
    ASSERT_FALSE(id.empty());
    render::ViewSettings s = view();
    s.radiusMm = 60;
    const auto lines = app::headerLines(s, study.volume, {true, true, false, true});
    std::string all;
    for (const std::string& l : lines)
        all += l + "\n";
    EXPECT_EQ(lines.front().rfind("CT", 0), 0u) << all;
    if (date.size() == 8) {
        EXPECT_NE(all.find(std::string(date.c_str()).substr(0, 4) + "-"), std::string::npos) << all;
    }
    EXPECT_NE(all.find("Series " + std::string(number.c_str())), std::string::npos) << all;
    EXPECT_NE(all.find("28 slices"), std::string::npos) << all;
    EXPECT_NE(all.find("Context: iso -500 HU (skin)"), std::string::npos) << all;
    EXPECT_NE(all.find("Focus: iso 200 HU (bone)"), std::string::npos) << all;
    EXPECT_NE(all.find("radius 60 mm"), std::string::npos) << all;
    EXPECT_NE(all.find("Window/level 400/40 HU"), std::string::npos) << all;
    // The view it shows and what the picture reconstructs, one line each, at the end.
    EXPECT_NE(all.find("View: anterior"), std::string::npos) << all;
    EXPECT_NE(all.find("\ngantry tilt of 18.5 degrees corrected\n"), std::string::npos) << all;
    EXPECT_NE(all.find("\ninterpolated between 19.4 and 110.4 mm (slices up to 7.00 mm apart)\n"),
              std::string::npos)
        << all;
    EXPECT_NE(all.find("\nresampled onto a regular grid of 1.08 mm"), std::string::npos) << all;
    EXPECT_EQ(all.find(id.c_str()), std::string::npos) << "no patient data unless asked";
    const auto withPatient = app::headerLines(s, study.volume, {true, true, true, true});
    EXPECT_EQ(withPatient.front().rfind("Patient:", 0), 0u);
    EXPECT_NE(withPatient.front().find(id.c_str()), std::string::npos);
    // The patient alone, without the header: one line.
    EXPECT_EQ(app::headerLines(s, study.volume, {true, true, true, false}).size(), 1u);
}

TEST(ReportImage, MissingFontIsAClearError) {
    setenv("CLEARVIEW_FONT", "/no/such/font.ttf", 1);
    render::RgbaImage im = uniform(64, 48, 0);
    const Volume v = phantom();
    const render::ViewSettings s = view();
    try {
        app::burnAnnotations(im, render::makeCamera(s.camera, v.grid, 64, 48), s, v, {});
        ADD_FAILURE() << "no error without the font";
    } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find("/no/such/font.ttf"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("fonts-dejavu-core"), std::string::npos) << e.what();
    }
    unsetenv("CLEARVIEW_FONT");
}

// ---- Secondary Captures of every shared series, annotated, at a chosen size

std::string tag(DcmFileFormat& f, const DcmTagKey& k) {
    OFString v;
    f.getDataset()->findAndGetOFStringArray(k, v);
    return v.c_str();
}

TEST(ReportImage, AnnotatedSecondaryCaptureOfEverySharedSeriesPassesDciodvfy) {
    REQUIRE_SHARED_DATA();
    if (!test::haveDciodvfy())
        GTEST_SKIP() << "dciodvfy (dicom3tools) is not installed";
    const auto check = [](const std::string& folder, const fs::path& sc, const test::CliResult& r) {
        DcmFileFormat capture, source;
        ASSERT_TRUE(capture.loadFile(sc.c_str()).good());
        // 270 rows, and the header's strip above them where it found no room beside the body.
        EXPECT_GE(std::stoi(tag(capture, DCM_Rows)), 270) << folder;
        EXPECT_EQ(tag(capture, DCM_Columns), "360") << folder;
        // The source's patient and study, where it has them.
        std::string first;
        for (const auto& e : fs::recursive_directory_iterator(folder))
            if (e.is_regular_file() && source.loadFile(e.path().c_str()).good() &&
                !tag(source, DCM_Modality).empty()) {
                first = e.path().string();
                break;
            }
        ASSERT_FALSE(first.empty()) << folder;
        EXPECT_EQ(tag(capture, DCM_PatientID), tag(source, DCM_PatientID)) << folder;
        EXPECT_EQ(tag(capture, DCM_PatientName), tag(source, DCM_PatientName)) << folder;
        EXPECT_EQ(tag(capture, DCM_StudyDate), tag(source, DCM_StudyDate)) << folder;
        if (!tag(source, DCM_StudyInstanceUID).empty()) {
            EXPECT_EQ(tag(capture, DCM_StudyInstanceUID), tag(source, DCM_StudyInstanceUID))
                << folder;
        } else {
            EXPECT_NE(r.err.find("carries no Study Instance UID, so the Secondary Capture was "
                                 "given a new one"),
                      std::string::npos)
                << folder << ": " << r.err;
        }
        EXPECT_FALSE(tag(capture, DCM_StudyInstanceUID).empty()) << folder;
        if (folder.find("totalseg-abdomen-j2k") != std::string::npos) {
            EXPECT_TRUE(tag(source, DCM_StudyInstanceUID).empty())
                << "the shared series without a Study Instance UID";
        }
    };
    const int captured = test::captureEverySharedSeries(
        scratch("every-series"), {"--size", "360x270", "--annotate-header", "--annotate-patient"},
        check);
    EXPECT_GE(captured, 15) << "the CT series, the bundled head and most single-file syntaxes";
}

TEST(ReportImage, SecondaryCaptureCarriesTheHeader) {
    const fs::path plain = scratch("plain.dcm"), header = scratch("header.dcm");
    ASSERT_EQ(runCli({"--size", "400x300", "--dicom-sc", plain.string()}).status, 0);
    ASSERT_EQ(
        runCli({"--size", "400x300", "--dicom-sc", header.string(), "--annotate-header"}).status,
        0);
    DcmFileFormat a, b;
    ASSERT_TRUE(a.loadFile(plain.c_str()).good());
    ASSERT_TRUE(b.loadFile(header.c_str()).good());
    const Uint8 *pa = nullptr, *pb = nullptr;
    unsigned long na = 0, nb = 0;
    ASSERT_TRUE(a.getDataset()->findAndGetUint8Array(DCM_PixelData, pa, &na).good());
    ASSERT_TRUE(b.getDataset()->findAndGetUint8Array(DCM_PixelData, pb, &nb).good());
    // As many rows, or more: the header's strip above the picture where it has no room beside it.
    ASSERT_GE(nb, na);
    ASSERT_EQ((nb - na) % (std::size_t(400) * 3), 0u);
    // The header's panel in the top left darkens the background there, and its text is white.
    int white = 0, changed = 0;
    for (int y = 4; y < 100; ++y)
        for (int x = 4; x < 160; ++x) {
            const std::size_t i = (std::size_t(y) * 400 + std::size_t(x)) * 3;
            changed += pa[i] != pb[i];
            white += pb[i] > 230 && pb[i + 1] > 230 && pb[i + 2] > 230;
        }
    EXPECT_GT(changed, 3000);
    EXPECT_GT(white, 150) << "the header's letters";
}

TEST(ReportImage, EachCaptureIsASeriesOfItsOwnThatSaysWhatItShows) {
    // Numbers kept in a state folder of the test's own: 9001, then 9002 in the same study.
    const fs::path state = scratch("capture-state");
    fs::remove_all(state);
    const std::vector<std::string> env{"XDG_STATE_HOME=" + state.string()};
    const std::string head = test::sharedData("ct/ge-head-tilt-gaps");
    const fs::path first = scratch("sc-first.dcm"), second = scratch("sc-second.dcm"),
                   named = scratch("sc-named.dcm");
    ASSERT_EQ(
        runCli({"--dicom", head, "--size", "200x150", "--dicom-sc", first.string(), "--force"}, env)
            .status,
        0);
    ASSERT_EQ(runCli({"--dicom", head, "--size", "200x150", "--view", "left", "--dicom-sc",
                      second.string(), "--force", "--annotate"},
                     env)
                  .status,
              0);
    ASSERT_EQ(runCli({"--dicom", head, "--size", "200x150", "--dicom-sc", named.string(), "--force",
                      "--annotate-patient"},
                     env)
                  .status,
              0);
    DcmFileFormat a, b, c;
    ASSERT_TRUE(a.loadFile(first.c_str()).good());
    ASSERT_TRUE(b.loadFile(second.c_str()).good());
    ASSERT_TRUE(c.loadFile(named.c_str()).good());
    EXPECT_EQ(tag(a, DCM_SeriesNumber), "9001");
    EXPECT_EQ(tag(b, DCM_SeriesNumber), "9002");
    EXPECT_EQ(tag(c, DCM_SeriesNumber), "9003");
    EXPECT_NE(tag(a, DCM_SeriesInstanceUID), tag(b, DCM_SeriesInstanceUID));
    EXPECT_EQ(tag(a, DCM_StudyInstanceUID), tag(b, DCM_StudyInstanceUID));
    EXPECT_EQ(tag(a, DCM_ImageType), "DERIVED\\SECONDARY");
    EXPECT_NE(tag(a, DCM_SeriesDescription).find("anterior"), std::string::npos);
    EXPECT_NE(tag(b, DCM_SeriesDescription).find("left"), std::string::npos);
    EXPECT_NE(tag(a, DCM_SeriesDescription).find("not for diagnosis"), std::string::npos);
    // Every reconstruction the picture shows: the GE head's tilt and its resampling.
    const std::string derivation = tag(a, DCM_DerivationDescription);
    EXPECT_NE(derivation.find("gantry tilt of 18.5 degrees corrected"), std::string::npos)
        << derivation;
    EXPECT_NE(derivation.find("resampled onto a regular grid"), std::string::npos) << derivation;
    // Patient data drawn in only where asked, and then said.
    EXPECT_EQ(tag(a, DCM_BurnedInAnnotation), "NO");
    EXPECT_EQ(tag(b, DCM_BurnedInAnnotation), "NO")
        << "letters and a scale bar are no patient data";
    EXPECT_EQ(tag(c, DCM_BurnedInAnnotation), "YES");
}

// ---- Orbit movies

// The bundled head's centre in LPS mm, where the hotspot of a movie and its stills stays.
std::string headCentre() {
    const test::CliResult r = runCli({"--info"});
    const json j = json::parse(r.out);
    const json &d = j["dims"], &sp = j["spacing"], &o = j["origin"], &m = j["direction"];
    std::string out;
    for (int a = 0; a < 3; ++a) {
        double v = o[a].get<double>();
        for (int b = 0; b < 3; ++b)
            v += m[3 * a + b].get<double>() * sp[b].get<double>() * (d[b].get<double>() - 1) / 2;
        out += (a ? "," : "") + std::to_string(v);
    }
    return out;
}

TEST(ReportImage, MovieFramesAreTheStillsAtTheirAngles) {
    const fs::path movie = scratch("orbit.mp4"), first = scratch("first.png"),
                   last = scratch("last.png");
    const std::string centre = headCentre();
    const std::vector<std::string> common{"--size", "192x144",  "--hotspot-lps",
                                          centre,   "--radius", "50"};
    auto with = [&](std::vector<std::string> more) {
        more.insert(more.begin(), common.begin(), common.end());
        return more;
    };
    const test::CliResult r =
        runCli(with({"--movie", movie.string(), "--frames", "6", "--out", first.string()}));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("orbit.mp4 (6 frames)"), std::string::npos) << r.err;
    ASSERT_EQ(runCli(with({"--rotate", "300,0", "--out", last.string()})).status, 0);
    const test::MovieContents m = test::readMovie(movie.string());
    EXPECT_EQ(m.codec, "h264");
    EXPECT_EQ(m.frames, 6);
    EXPECT_EQ(m.width, 192);
    EXPECT_EQ(m.height, 144);
    EXPECT_NEAR(m.fps, app::kMovieFps, 1e-6);
    const render::RgbaImage a = app::readPng(first.string()), b = app::readPng(last.string());
    // H.264 at CRF 15: within a few levels but for edges.
    const test::ImageDiff dFirst = test::compareImages(m.first, a, 40);
    const test::ImageDiff dLast = test::compareImages(m.last, b, 40);
    EXPECT_LT(dFirst.fractionOverTolerance, 0.02) << "max " << dFirst.maxChannelDiff;
    EXPECT_LT(dLast.fractionOverTolerance, 0.02) << "max " << dLast.maxChannelDiff;
    // And the comparison tells angles apart.
    EXPECT_GT(test::compareImages(m.last, a, 40).fractionOverTolerance, 0.05);
    if (dFirst.fractionOverTolerance >= 0.02 || dLast.fractionOverTolerance >= 0.02) {
        test::writeComparison("movie-first", m.first, a);
        test::writeComparison("movie-last", m.last, b);
    }
}

// docs/CLI.md, Movies: --movie-hotspot follow puts each frame's hotspot on the focus under the
// image's centre, as a still of that frame's view places it; the default keeps it where it was.
TEST(ReportImage, MovieHotspotFollowsTheFocusUnderTheCentre) {
    const fs::path movie = scratch("follow.mp4"), fixed = scratch("fixed.mp4");
    const test::CliResult r = runCli({"--size", "160x120", "--movie", movie.string(), "--frames",
                                      "8", "--movie-hotspot", "follow"});
    ASSERT_EQ(r.status, 0) << r.err;
    const json followed = json::parse(r.out)["movie_hotspots_lps"];
    ASSERT_EQ(followed.size(), 8u);
    EXPECT_EQ(test::readMovie(movie.string()).frames, 8);
    const test::CliResult f =
        runCli({"--size", "160x120", "--movie", fixed.string(), "--frames", "8"});
    ASSERT_EQ(f.status, 0) << f.err;
    EXPECT_EQ(f.out.find("movie_hotspots_lps"), std::string::npos);
    auto point = [](const json& p) { return Vec3{p[0], p[1], p[2]}; };
    Vec3 fixedPoint{};
    int fixedOffFocus = 0;
    for (int i = 0; i < 8; ++i) {
        // The still of frame i's view: its hotspot and the focus surface under the centre.
        const fs::path session = scratch("follow-" + std::to_string(i) + ".json");
        const test::CliResult still =
            runCli({"--size", "160x120", "--rotate", std::to_string(45 * i) + ",0", "--measure",
                    "80,60", "--save-session", session.string()});
        ASSERT_EQ(still.status, 0) << still.err;
        const json saved = json::parse(std::ifstream(session));
        const Vec3 hotspot = point(saved["hotspot_lps"]);
        if (i == 0)
            fixedPoint = hotspot;
        EXPECT_LT(length(point(followed[std::size_t(i)]) - hotspot), 0.5) << "frame " << i;
        const json measured = json::parse(still.out);
        const json& bone = measured["measures"][0]["layers"][1];
        ASSERT_EQ(bone["role"], "focus");
        ASSERT_FALSE(bone["hit_lps"].is_null()) << "frame " << i;
        EXPECT_LT(length(point(followed[std::size_t(i)]) - point(bone["hit_lps"])), 1.0)
            << "frame " << i << ": the hotspot on the bone under the centre";
        fixedOffFocus += length(fixedPoint - point(bone["hit_lps"])) > 20 ? 1 : 0;
    }
    EXPECT_GE(fixedOffFocus, 5) << "the fixed hotspot lies far from the focus under the centre";
    // With a header every frame carries one strip above the picture: taller, even, one size.
    const fs::path headed = scratch("headed.mp4");
    ASSERT_EQ(runCli({"--size", "160x120", "--movie", headed.string(), "--frames", "8",
                      "--annotate-header", "--movie-hotspot", "follow"})
                  .status,
              0);
    const test::MovieContents h = test::readMovie(headed.string());
    EXPECT_EQ(h.frames, 8);
    EXPECT_EQ(h.width, 160);
    EXPECT_GT(h.height, 120);
    EXPECT_EQ(h.height % 2, 0);
    EXPECT_EQ(runCli({"--size", "160x120", "--movie-hotspot", "follow", "--out",
                      scratch("x.png").string()})
                  .status,
              2)
        << "--movie-hotspot without --movie";
}

// Side letters between two axes read alike turned either way.
TEST(ReportImage, SideLettersAtFortyFiveDegrees) {
    const Volume v = phantom();
    for (double az : {45.0, -45.0, 135.0, -135.0}) {
        render::CameraSettings c;
        c.azimuthDeg = az;
        const auto l = app::edgeLetters(render::makeCamera(c, v.grid, 800, 600));
        EXPECT_TRUE((l[0] == "R" && l[1] == "L") || (l[0] == "L" && l[1] == "R"))
            << az << ": " << l[0] << " " << l[1];
        EXPECT_EQ(l[2], "S");
    }
}

TEST(ReportImage, MovieRefusesWhatItCannotWrite) {
    const fs::path odd = scratch("odd.mp4"), gif = scratch("orbit.gif");
    const test::CliResult r = runCli({"--size", "191x144", "--movie", odd.string()});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("even"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(odd));
    EXPECT_EQ(runCli({"--movie", gif.string()}).status, 2);
    EXPECT_EQ(runCli({"--movie", odd.string(), "--frames", "100000"}).status, 2);
    EXPECT_FALSE(fs::exists(gif));
}

TEST(ReportImage, InterruptedMovieLeavesNoFile) {
    // A folder of its own: the other report tests, run beside this one, write (and stage
    // temporaries) in the scratch folder.
    const fs::path folder = scratch("interrupted");
    fs::create_directories(folder);
    const fs::path movie = folder / "interrupted.mp4";
    // Stopped part-way through its frames (SIGTERM, as a cancelled job is).
    const test::CliResult r = runCli(
        {"--size", "320x240", "--movie", movie.string(), "--frames", "2000"}, {}, {.seconds = 8});
    EXPECT_NE(r.status, 0) << "the movie should not have finished in 8 s";
    EXPECT_FALSE(fs::exists(movie));
    for (const auto& e : fs::directory_iterator(folder))
        EXPECT_NE(e.path().filename().string().rfind(".clearview-tmp-", 0), 0u)
            << "a temporary was left: " << e.path();
}

// docs/CLI.md, "Report images": the header (and the legend) lie beside what was drawn or in a
// strip above it, never over it. Each study from four sides: the picture with the header equals
// the one without it wherever the rendering drew, and the box of what the header changed lies
// clear of the drawn box.
struct Placed {
    app::PixelBox body;     // what the rendering drew, in the annotated image's rows
    app::PixelBox changed;  // what the header or legend changed there
    int strip = 0;
    int unchangedOverBody = 0, changedOverBody = 0;
};

Placed placeOnto(const std::vector<std::string>& input, const std::string& view,
                 const std::string& name, const std::vector<std::string>& extra) {
    Placed p;
    const fs::path plain = scratch(name + "-plain.png"), letters = scratch(name + "-letters.png"),
                   header = scratch(name + "-header.png");
    std::vector<std::string> base = input;
    for (const char* a : {"--size", "640x480", "--view"})
        base.emplace_back(a);
    base.push_back(view);
    auto run = [&](const fs::path& out, std::vector<std::string> more) {
        std::vector<std::string> args = base;
        args.insert(args.end(), more.begin(), more.end());
        args.insert(args.end(), {"--out", out.string()});
        const test::CliResult r = runCli(args);
        EXPECT_EQ(r.status, 0) << r.err;
        return app::readPng(out.string());
    };
    const render::RgbaImage a = run(plain, {});
    const render::RgbaImage b = run(letters, {"--annotate"});
    std::vector<std::string> more = {"--annotate-header"};
    more.insert(more.end(), extra.begin(), extra.end());
    const render::RgbaImage c = run(header, more);
    EXPECT_EQ(c.width, b.width);
    p.strip = c.height - b.height;
    EXPECT_GE(p.strip, 0);
    p.body = app::drawnBounds(a, render::ViewSettings{});
    EXPECT_FALSE(p.body.empty()) << name;
    p.body.y0 += p.strip;
    p.body.y1 += p.strip;
    p.changed = {c.width, c.height, 0, 0};
    const uint8_t background[3] = {20, 20, 26};  // the default background, 0.08 0.08 0.1
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            const uint8_t* now = c.at(x, y);
            const bool changed = y < p.strip ? std::memcmp(now, background, 3) != 0
                                             : std::memcmp(now, b.at(x, y - p.strip), 4) != 0;
            const bool overBody =
                x >= p.body.x0 && x < p.body.x1 && y >= p.body.y0 && y < p.body.y1;
            if (overBody)
                ++(changed ? p.changedOverBody : p.unchangedOverBody);
            if (changed) {
                p.changed.x0 = std::min(p.changed.x0, x);
                p.changed.y0 = std::min(p.changed.y0, y);
                p.changed.x1 = std::max(p.changed.x1, x + 1);
                p.changed.y1 = std::max(p.changed.y1, y + 1);
            }
        }
    return p;
}

TEST(ReportImage, HeaderNeverCoversTheBody) {
    REQUIRE_SHARED_DATA();
    const std::vector<std::pair<std::string, std::vector<std::string>>> studies = {
        {"ge-head", {"--dicom", test::sharedData("ct/ge-head-tilt-gaps")}},
        {"abdomen", {"--volume", test::sharedData("labels/totalseg-abdomen-ct.nii.gz")}},
        {"lidc-chest", {"--volume", test::sharedData("volumes/lidc-chest-8bit.mha")}}};
    // Zoomed out, where the header finds room beside the body, and from the front as framed by
    // default, where it mostly takes a strip.
    int inStrip = 0, beside = 0;
    for (const auto& [name, study] : studies)
        for (const std::string view : {"anterior", "posterior", "left", "right", "front"}) {
            std::vector<std::string> input = study;
            if (view != "front")
                input.insert(input.end(), {"--zoom", "0.5"});
            const Placed p =
                placeOnto(input, view == "front" ? "anterior" : view, name + "-" + view, {});
            EXPECT_EQ(p.changedOverBody, 0) << name << " " << view << ": header over the body";
            EXPECT_GT(p.unchangedOverBody, 1000) << name << " " << view;
            ASSERT_FALSE(p.changed.x1 <= p.changed.x0) << name << " " << view << ": no header";
            EXPECT_FALSE(p.changed.overlaps(p.body))
                << name << " " << view << ": header box " << p.changed.x0 << "," << p.changed.y0
                << "-" << p.changed.x1 << "," << p.changed.y1 << ", body " << p.body.x0 << ","
                << p.body.y0 << "-" << p.body.x1 << "," << p.body.y1;
            (p.strip > 0 ? inStrip : beside) += 1;
        }
    std::cout << "header beside the body in " << beside << " of 15 images, in a strip in "
              << inStrip << "\n";
    EXPECT_GE(beside, 6) << "the room beside the body is used where there is some";
}

// The legend: each focus segment's colour, name and volume, placed as the header is.
TEST(ReportImage, LegendListsTheFocusSegmentsClearOfTheBody) {
    REQUIRE_SHARED_DATA();
    const std::vector<std::string> input = {
        "--volume", test::sharedData("labels/totalseg-abdomen-ct.nii.gz"),
        "--labels", test::sharedData("labels/totalseg-abdomen-seg.nii.gz"),
        "--preset", "organs"};
    const Placed p = placeOnto(input, "anterior", "legend", {"--annotate-legend"});
    EXPECT_EQ(p.changedOverBody, 0);
    EXPECT_FALSE(p.changed.overlaps(p.body));
    // The volumes, counted here on the map's own grid.
    const LabelMap map = io::readLabelMap(test::sharedData("labels/totalseg-abdomen-seg.nii.gz"));
    render::ViewSettings v;
    render::Layer liver;
    liver.role = render::LayerRole::Focus;
    liver.source = render::LayerSource::Segment;
    liver.name = "liver";
    liver.segments = {5};
    liver.color = {0.5f, 0.2f, 0.1f};
    v.layers = {app::skinBonePreset().layers[0], liver};
    const std::vector<app::LegendEntry> legend = app::legendEntries(v, map);
    ASSERT_EQ(legend.size(), 1u);
    EXPECT_EQ(legend[0].name, "liver");
    const double voxels = double(std::count(map.labels.begin(), map.labels.end(), uint16_t(5)));
    EXPECT_NEAR(legend[0].volumeMl,
                voxels * map.grid.spacing.x * map.grid.spacing.y * map.grid.spacing.z / 1000, 1e-6);
    EXPECT_GT(legend[0].volumeMl, 500) << "an adult liver";
}

}  // namespace
}  // namespace clearview
