// A corpus of bad input made from real files: every case ends with exit status 3, a message that
// names the file and the problem, no output file, no crash, within seconds.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "app/common/PngFile.h"
#include "support/ImageCompare.h"
#include "support/RunCli.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;

class BadInput : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::path(test::outputDir()) / "bad-input" /
              ::testing::UnitTest::GetInstance()->current_test_info()->name();
        fs::remove_all(dir);
        fs::remove_all(dir.string() + "-out");
        fs::create_directories(dir);
    }
    // Runs clearview-render on the input and checks the outcome every bad input must have.
    void expectRefused(const std::vector<std::string>& args, const std::string& mustName) {
        const fs::path outDir = dir.string() + "-out";  // never inside the input folder
        fs::create_directories(outDir);
        const fs::path out = outDir / "out.png";
        std::vector<std::string> withOut = args;
        withOut.insert(withOut.end(), {"--out", out.string()});
        const test::CliResult r = test::runCli(withOut);
        EXPECT_EQ(r.status, 3) << r.err;
        EXPECT_NE(r.err.find(mustName), std::string::npos)
            << "the message should name " << mustName << ": " << r.err;
        EXPECT_FALSE(fs::exists(out)) << "no output file, partial or not";
        EXPECT_LT(r.seconds, 20) << "refused within seconds";
    }
    // Loads a slice wholly (it is saved over itself), lets `change` edit it and saves it.
    template <typename F>
    void modify(const fs::path& slice, F change) {
        DcmFileFormat ff;
        ASSERT_TRUE(ff.loadFile(slice.c_str()).good());
        ASSERT_TRUE(ff.loadAllDataIntoMemory().good());
        change(*ff.getDataset());
        ASSERT_TRUE(ff.saveFile(slice.c_str(), EXS_LittleEndianExplicit).good());
    }
    void write(const fs::path& p, const std::string& bytes) {
        std::ofstream f(p, std::ios::binary);
        f << bytes;
    }
    fs::path copyOfSeries(const std::string& name) {
        fs::path d = dir / name;
        fs::create_directories(d);
        for (const auto& e : fs::directory_iterator(test::sharedData("ct/philips-phantom-5mm")))
            if (e.path().filename() != "DIRFILE")
                fs::copy_file(e.path(), d / e.path().filename());
        for (const auto& e : fs::directory_iterator(d))
            fs::permissions(e.path(), fs::perms::owner_write, fs::perm_options::add);
        return d;
    }
    fs::path dir;
};

TEST_F(BadInput, ZeroByteAndRandomFilesNamedDcm) {
    fs::create_directories(dir / "junk");
    write(dir / "junk/empty.dcm", "");
    std::mt19937 rng(3);
    std::string noise(20000, '\0');
    for (char& c : noise)
        c = char(rng());
    write(dir / "junk/noise.dcm", noise);
    expectRefused({"--dicom", (dir / "junk").string()}, "no DICOM image series");
}

TEST_F(BadInput, SliceTruncatedInItsPixelData) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("truncated");
    const fs::path victim = d / "I140";
    fs::resize_file(victim, fs::file_size(victim) / 2);
    expectRefused({"--dicom", d.string()}, d.string());
}

// Found by fuzzing (tests/fuzz/FuzzDicomSeg.cpp, FuzzDicomHeader.cpp): damaged DICOM files on which
// Debian's GDCM aborts or DCMTK throws; they must be refused, naming the file, whichever way they
// arrive (GDCM only ever sees files DCMTK has parsed cleanly).
TEST_F(BadInput, FilesThatAbortGdcmOrMakeDcmtkThrow) {
    REQUIRE_SHARED_DATA();
    int files = 0;
    for (const auto& e : fs::directory_iterator(CLEARVIEW_FUZZ_REGRESSIONS)) {
        if (e.path().extension() != ".dcm")
            continue;
        ++files;
        const std::string name = e.path().filename().string();
        const fs::path alone = dir / ("alone-" + name);
        fs::create_directories(alone);
        fs::copy_file(e.path(), alone / name);
        expectRefused({"--dicom", alone.string()}, name + ": damaged DICOM file");
        expectRefused({"--volume", (alone / name).string()}, name + ": damaged DICOM file");
        expectRefused({"--labels", (alone / name).string()}, name + ": damaged DICOM file");
    }
    EXPECT_EQ(files, 4);
    // Among the slices of a good series they are skipped, and the notice says so.
    const fs::path mixed = copyOfSeries("mixed");
    for (const auto& e : fs::directory_iterator(CLEARVIEW_FUZZ_REGRESSIONS))
        fs::copy_file(e.path(), mixed / e.path().filename());
    // (the README among them, as a README among slices would be; the file with damaged pixel data
    // still names its series, which is then refused if chosen, so it is not among the skipped)
    const test::CliResult r = test::runCli({"--dicom", mixed.string(), "--info"});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("4 file(s) that are not DICOM or are damaged were skipped"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.out.find("\"slices\": 28"), std::string::npos) << r.out;
}

// Patient data stays out of the console, the PNG and the session: a series whose patient
// is "DOE^JANE", ID "PID-4711-SECRET", rendered with every report the CLI prints.
TEST_F(BadInput, NoPatientDataInConsoleOrImageFiles) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("patient");
    for (const auto& e : fs::directory_iterator(d))
        modify(e.path(), [](DcmDataset& ds) {
            ds.putAndInsertString(DCM_PatientName, "DOE^JANE");
            ds.putAndInsertString(DCM_PatientID, "PID-4711-SECRET");
        });
    const fs::path outDir = dir.string() + "-out";
    fs::create_directories(outDir);
    const fs::path png = outDir / "view.png", session = outDir / "view.json";
    const test::CliResult info = test::runCli({"--dicom", d.string(), "--info"});
    const test::CliResult render =
        test::runCli({"--dicom", d.string(), "--size", "160x120", "--timing", "--measure", "80,60",
                      "--out", png.string(), "--save-session", session.string()});
    ASSERT_EQ(info.status, 0) << info.err;
    ASSERT_EQ(render.status, 0) << render.err;
    auto slurp = [](const fs::path& p) {
        std::ifstream f(p, std::ios::binary);
        return std::string{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
    };
    for (const std::string& text :
         {info.out, info.err, render.out, render.err, slurp(png), slurp(session)})
        for (const char* secret : {"DOE", "JANE", "PID-4711"})
            EXPECT_EQ(text.find(secret), std::string::npos) << secret;
}

TEST_F(BadInput, MatrixSizesDifferWithinASeries) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("sizes");
    modify(d / "I100", [](DcmDataset& ds) {
        ds.putAndInsertUint16(DCM_Rows, 256);
        ds.putAndInsertUint16(DCM_Columns, 1024);  // the same pixel count: the data fits
    });
    expectRefused({"--dicom", d.string()},
                  "mixes matrix sizes (512x512 and 1024x256 in " + (d / "I100").string());
}

TEST_F(BadInput, NegativePixelSpacingInDicom) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("spacing");
    modify(d / "I50",
           [](DcmDataset& ds) { ds.putAndInsertString(DCM_PixelSpacing, "-0.45\\0.45"); });
    expectRefused({"--dicom", d.string()}, (d / "I50").string() + ": pixel spacing -0.45");
}

TEST_F(BadInput, PixelModuleContradictsItsData) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("rows");
    modify(d / "I100", [](DcmDataset& ds) { ds.putAndInsertUint16(DCM_Rows, 2048); });
    expectRefused({"--dicom", d.string()},
                  (d / "I100").string() + ": the pixel data holds 524288 bytes where 2048x512");
    const fs::path b = copyOfSeries("bits");
    modify(b / "I100", [](DcmDataset& ds) { ds.putAndInsertUint16(DCM_BitsAllocated, 32); });
    expectRefused({"--dicom", b.string()},
                  (b / "I100").string() + ": 32-bit pixels are not supported");
}

TEST_F(BadInput, NrrdHeaderClaimingAbsurdSize) {
    write(dir / "huge.nrrd",
          "NRRD0004\ntype: short\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n\n" +
              std::string(64, '\0'));
    expectRefused({"--volume", (dir / "huge.nrrd").string()}, "huge.nrrd");
}

TEST_F(BadInput, TruncatedNrrdData) {
    write(
        dir / "short.nrrd",
        "NRRD0004\ntype: short\ndimension: 3\nsizes: 64 64 64\nencoding: raw\nendian: little\n\n" +
            std::string(1000, '\1'));
    expectRefused({"--volume", (dir / "short.nrrd").string()}, "short.nrrd");
}

TEST_F(BadInput, ZeroAndNonNumericSpacing) {
    const std::string body(std::size_t{8} * 4, '\0');
    write(dir / "zero.nrrd",
          "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nspacings: 1 0 1\nencoding: "
          "raw\nendian: little\n\n" +
              body);
    expectRefused({"--volume", (dir / "zero.nrrd").string()}, "zero.nrrd");
    write(dir / "nan-spacing.nrrd",
          "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nspacings: 1 nan 1\nencoding: "
          "raw\nendian: little\n\n" +
              body);
    expectRefused({"--volume", (dir / "nan-spacing.nrrd").string()}, "nan-spacing.nrrd");
}

TEST_F(BadInput, NanAndInfiniteValues) {
    std::string body;
    const float values[8] = {0,
                             1,
                             2,
                             std::numeric_limits<float>::quiet_NaN(),
                             4,
                             5,
                             std::numeric_limits<float>::infinity(),
                             7};
    body.assign(reinterpret_cast<const char*>(values), sizeof values);
    write(dir / "nan.nrrd",
          "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nendian: little\n\n" +
              body);
    expectRefused({"--volume", (dir / "nan.nrrd").string()}, "nan.nrrd");
}

TEST_F(BadInput, TextNamedNiftiAndMissingPaths) {
    write(dir / "notes.nii.gz", "patient notes, not a volume\n");
    expectRefused({"--volume", (dir / "notes.nii.gz").string()}, "notes.nii.gz");
    expectRefused({"--volume", (dir / "absent.nii.gz").string()}, "absent.nii.gz");
    expectRefused({"--dicom", (dir / "absent-folder").string()}, "absent-folder");
    expectRefused({"--labels", (dir / "absent-labels.nii.gz").string()}, "absent-labels.nii.gz");
}

TEST_F(BadInput, LabelMapThatDoesNotOverlapTheCt) {
    // One labelled voxel, 10 m away from the head.
    write(dir / "far.nrrd",
          "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nspace: left-posterior-superior\n"
          "space directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (10000,10000,10000)\nencoding: "
          "raw\n\n" +
              std::string("\1\0\0\0\0\0\0\0", 8));
    expectRefused({"--labels", (dir / "far.nrrd").string()}, "does not overlap");
}

TEST_F(BadInput, EmptyLabelMap) {
    write(dir / "empty.nrrd",
          "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n" +
              std::string(8, '\0'));
    expectRefused({"--labels", (dir / "empty.nrrd").string()}, "holds no labels");
}

TEST_F(BadInput, UnreadableFile) {
    if (::geteuid() == 0)
        GTEST_SKIP() << "running as root: file permissions do not keep root out";
    write(dir / "locked.nrrd", "NRRD0004\n");
    fs::permissions(dir / "locked.nrrd", fs::perms::none);
    expectRefused({"--volume", (dir / "locked.nrrd").string()}, "locked.nrrd");
}

// ---- Outputs (docs/CLI.md, View, cropping and output): every output of a run appears together or
// not at all, never over an input of the run, never onto a device, pipe or folder; a volume file's
// folder stays writable.

std::set<std::string> namesIn(const fs::path& d) {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(d))
        out.insert(e.path().filename().string());
    return out;
}

std::string bytesOf(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// A 24^3 CT of air with a 'bone' ball in it, as an attached NRRD.
void writeBallVolume(const fs::path& p) {
    std::string body;
    for (int k = 0; k < 24; ++k)
        for (int j = 0; j < 24; ++j)
            for (int i = 0; i < 24; ++i) {
                const int d2 = (i - 12) * (i - 12) + (j - 12) * (j - 12) + (k - 12) * (k - 12);
                const int16_t v = d2 < 64 ? 700 : -1000;
                body.append(reinterpret_cast<const char*>(&v), 2);
            }
    std::ofstream(p, std::ios::binary)
        << "NRRD0004\ntype: short\ndimension: 3\nsizes: 24 24 24\n"
           "space: left-posterior-superior\nspace directions: (2,0,0) (0,2,0) (0,0,2)\n"
           "space origin: (0,0,0)\nendian: little\nencoding: raw\n\n"
        << body;
}

TEST_F(BadInput, ALaterFailureLeavesNoEarlierOutput) {
    const fs::path out = dir.string() + "-out";
    fs::create_directories(out);
    // The surface is made first, the image next; the Secondary Capture then fails (the input is
    // no DICOM series): before, the STL and the PNG stayed.
    const test::CliResult r = test::runCli(
        {"--sample", "abdomen", "--size", "160x120", "--export-stl",
         "liver=" + (out / "liver.stl").string(), "--out", (out / "v.png").string(),
         "--save-session", (out / "v.json").string(), "--dicom-sc", (out / "v.dcm").string()});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find("--dicom-sc"), std::string::npos) << r.err;
    EXPECT_TRUE(namesIn(out).empty()) << "nothing written, no temporary left";

    // A write that fails late: a file size limit the PNG fits and the Secondary Capture does not.
    const fs::path probe = dir / "probe.png";
    ASSERT_EQ(test::runCli({"--size", "400x300", "--out", probe.string()}).status, 0);
    // The PNG's size rounded down to 512 bytes, and 4 KiB more: the PNG fits, the capture not.
    const std::uint64_t limitBytes = (fs::file_size(probe) / 512 + 8) * 512;
    ASSERT_LT(limitBytes, 350000u) << "the capture (360 kB of pixels) must exceed the limit";
    const test::CliResult late =
        test::runCli({"--size", "400x300", "--out", (out / "a.png").string(), "--dicom-sc",
                      (out / "a.dcm").string(), "--save-session", (out / "a.json").string()},
                     {}, {.fileSizeBytes = limitBytes});
    EXPECT_EQ(late.status, 3) << late.err;
    EXPECT_NE(late.err.find((out / "a.dcm").string()), std::string::npos)
        << "names the file: " << late.err;
    EXPECT_EQ(late.err.find(".clearview-tmp"), std::string::npos)
        << "not its temporary: " << late.err;
    EXPECT_TRUE(namesIn(out).empty()) << "the PNG written before the failure is not left";
}

TEST_F(BadInput, TwoOutputsNamingOneFileAreRefused) {
    const fs::path x = dir / "x.png";
    write(x, "keep");
    const test::CliResult r = test::runCli(
        {"--size", "64x48", "--out", x.string(), "--save-session", x.string(), "--force"});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find("named by two outputs of this run (--out and --save-session)"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(bytesOf(x), "keep");
}

TEST_F(BadInput, NoOutputReplacesAnInputOfTheRun) {
    REQUIRE_SHARED_DATA();
    const std::string abdomen = std::string(CLEARVIEW_SAMPLE_DIR) + "/abdomen/";
    for (const char* f : {"ct.nii.gz", "labels.nii.gz", "label-names.tsv"})
        fs::copy_file(abdomen + f, dir / f);
    fs::copy_file(test::sharedData("meshes/footbones.ply"), dir / "bones.ply");
    fs::copy_file(std::string(CLEARVIEW_SAMPLE_DIR) + "/../transfer-functions/ct-bone.json",
                  dir / "tf.json");
    const std::string ct = (dir / "ct.nii.gz").string(), labels = (dir / "labels.nii.gz").string(),
                      names = (dir / "label-names.tsv").string(),
                      mesh = (dir / "bones.ply").string(), tf = (dir / "tf.json").string(),
                      session = (dir / "s.json").string();
    const std::vector<std::string> base = {"--volume",      ct,    "--labels", labels,
                                           "--label-names", names, "--size",   "64x48"};
    auto with = [&](std::vector<std::string> extra) {
        std::vector<std::string> a = base;
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
    };
    ASSERT_EQ(test::runCli(with({"--save-session", session})).status, 0);
    const fs::path series = copyOfSeries("series");
    const std::string slice = (series / "I100").string();
    struct Case {
        std::vector<std::string> args;
        std::string file, says;
    };
    const std::vector<Case> cases = {
        {with({"--out", ct, "--force"}), ct, "is the volume of this run"},
        {with({"--out", labels, "--force"}), labels, "is the label map of this run"},
        {with({"--save-session", names, "--force"}), names, "is the label-names file of this run"},
        {with({"--focus", "mesh:" + mesh, "--out", mesh, "--force"}), mesh,
         "is the mesh file of a layer of this run"},
        {with({"--context", "volume,tf=" + tf, "--out", tf, "--force"}), tf,
         "is the transfer-function file of a layer"},
        {{"--session", session, "--save-session", session, "--force"},
         session,
         "is the session file of this run"},
        {with({"--export-stl", "liver=" + names, "--force"}), names,
         "is the label-names file of this run"},
        {{"--dicom", series.string(), "--size", "64x48", "--out", slice, "--force"},
         slice,
         "is a slice of the DICOM series of this run"},
    };
    for (const Case& c : cases) {
        const std::string& path = c.file;
        const std::string before = bytesOf(path);
        const test::CliResult r = test::runCli(c.args);
        EXPECT_EQ(r.status, 3) << c.args.back() << ": " << r.err;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
        EXPECT_EQ(bytesOf(path), before) << path << " is unchanged";
    }
    // Nor a new file in the DICOM series' folder.
    const test::CliResult r = test::runCli(
        {"--dicom", series.string(), "--size", "64x48", "--out", (series / "new.png").string()});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find("refusing to write into the DICOM folder"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(series / "new.png"));
}

TEST_F(BadInput, ForceNeverReplacesADevicePipeOrFolder) {
    ASSERT_EQ(::mkfifo((dir / "pipe.png").c_str(), 0600), 0);
    fs::create_directory(dir / "folder.png");
    fs::create_symlink("/dev/null", dir / "null.png");
    std::vector<fs::path> targets = {dir / "pipe.png", dir / "folder.png", dir / "null.png"};
    if (::geteuid() == 0 &&
        ::mknod((dir / "device.png").c_str(), S_IFCHR | 0600, makedev(1, 3)) == 0)
        targets.push_back(dir /
                          "device.png");  // a /dev/null of our own: the real one stays out of reach
    for (const fs::path& t : targets) {
        const test::CliResult r = test::runCli({"--size", "64x48", "--out", t.string(), "--force"});
        EXPECT_EQ(r.status, 3) << t << ": " << r.err;
        EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
        EXPECT_LT(r.seconds, 20);
    }
    struct stat st {};
    ASSERT_EQ(::lstat((dir / "pipe.png").c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
    EXPECT_TRUE(fs::is_directory(dir / "folder.png"));
    EXPECT_TRUE(fs::is_symlink(dir / "null.png"));
    ASSERT_EQ(::stat("/dev/null", &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
    if (targets.size() == 4) {
        ASSERT_EQ(::lstat((dir / "device.png").c_str(), &st), 0);
        EXPECT_TRUE(S_ISCHR(st.st_mode)) << "the device node is still one";
    }
}

TEST_F(BadInput, AVolumeFilesFolderIsNotProtectedButTheFileIs) {
    writeBallVolume(dir / "ct.nrrd");
    fs::create_directories(dir / "renders");
    for (const fs::path& out : {dir / "renders/a.png", dir / "a.png"}) {
        const test::CliResult r = test::runCli(
            {"--volume", (dir / "ct.nrrd").string(), "--size", "64x48", "--out", out.string()});
        EXPECT_EQ(r.status, 0) << out << ": " << r.err;
        EXPECT_TRUE(fs::exists(out));
    }
    const std::string before = bytesOf(dir / "ct.nrrd");
    const test::CliResult r =
        test::runCli({"--volume", (dir / "ct.nrrd").string(), "--size", "64x48", "--out",
                      (dir / "ct.nrrd").string(), "--force"});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_EQ(bytesOf(dir / "ct.nrrd"), before);
}

TEST_F(BadInput, ALegalOutputNameOf254CharactersWorks) {
    const fs::path out = dir / (std::string(250, 'v') + ".png");
    const test::CliResult r = test::runCli({"--size", "64x48", "--out", out.string()});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(app::readPng(out.string()).width, 64);
    EXPECT_EQ(namesIn(dir).size(), 1u) << "no temporary left";
}

TEST_F(BadInput, ASessionThatIsAPipeIsRefusedAtOnce) {
    ASSERT_EQ(::mkfifo((dir / "s.json").c_str(), 0600), 0);  // nobody ever writes to it
    expectRefused({"--session", (dir / "s.json").string()},
                  (dir / "s.json").string() + " (the session file): is a named pipe (FIFO)");
}

// Whatever --save-session writes, --session reads back; what the reader would refuse, the CLI
// refuses first, naming the option and the allowed range.
TEST_F(BadInput, WhatTheCliSavesItReopens) {
    const fs::path out = dir.string() + "-out";
    fs::create_directories(out);
    const fs::path s = out / "edges.json";
    const test::CliResult a = test::runCli({"--size",
                                            "64x48",
                                            "--context-weight",
                                            "0",
                                            "--border",
                                            "1",
                                            "--radius",
                                            "1000000",
                                            "--zoom",
                                            "0.001",
                                            "--rotate",
                                            "1000000,-1000000",
                                            "--debug-layer",
                                            "15",
                                            "--ambient",
                                            "1",
                                            "--step",
                                            "4",
                                            "--distance-scale",
                                            "1000000",
                                            "--hotspot-lps",
                                            "1000000,0,-1000000",
                                            "--out",
                                            (out / "a.png").string(),
                                            "--save-session",
                                            s.string()});
    ASSERT_EQ(a.status, 0) << a.err;
    const test::CliResult b =
        test::runCli({"--session", s.string(), "--out", (out / "b.png").string()});
    EXPECT_EQ(b.status, 0) << b.err;

    const std::pair<std::vector<std::string>, std::string> refused[] = {
        {{"--context-weight", "-5"},
         "--context-weight: -5 is out of range; allowed are values from 0 to 1000000"},
        {{"--border", "7"}, "--border: 7 is out of range; allowed are values from 0 to 1"},
        {{"--radius", "1e308"}, "--radius: 1e+308 is out of range"},
        {{"--zoom", "1e-9"}, "--zoom: 1e-09 is out of range"},
        {{"--rotate", "1e300,0"}, "--rotate: 1e+300 is out of range"},
        {{"--context", "iso:1e30"}, "iso:1e30: 1e+30 is out of range"},
        {{"--debug-layer", "99"},
         "--debug-layer: 99 is out of range; allowed are whole numbers from 0 to 15"},
        {{"--ambient", "5"}, "--ambient: 5 is out of range"},
        {{"--hotspot", "1e300,5"}, "--hotspot: pixel (1e+300, 5) lies outside the 800x600 image"},
    };
    for (const auto& [given, says] : refused) {
        std::vector<std::string> args = given;
        args.insert(args.end(), {"--out", (out / "refused.png").string()});
        const test::CliResult r = test::runCli(args);
        EXPECT_EQ(r.status, 2) << given[0] << ": " << r.err;
        EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    }
    // The session reader names the key.
    write(dir / "camera.json", R"({"version": 1, "camera": "front"})");
    expectRefused({"--session", (dir / "camera.json").string()}, "\"camera\" must be an object");
    write(dir / "unknown.json", R"({"version": 1, "radius": 30})");
    expectRefused({"--session", (dir / "unknown.json").string()}, "unknown key \"radius\"");
    write(dir / "weight.json", R"({"version": 1, "context_weight": -5})");
    expectRefused({"--session", (dir / "weight.json").string()},
                  "\"context_weight\" = -5 is out of range");
    EXPECT_FALSE(fs::exists(out / "refused.png"));
}

}  // namespace
}  // namespace clearview
