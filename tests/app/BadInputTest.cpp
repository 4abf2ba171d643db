// A corpus of bad input made from real files: every case ends with exit status 3, a message that
// names the file and the problem, no output file, no crash, within seconds.
#include <gtest/gtest.h>
#include <unistd.h>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "app/RunCli.h"
#include "support/ImageCompare.h"

namespace cv {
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
        EXPECT_NE(r.err.find(mustName), std::string::npos) << "the message should name " << mustName << ": " << r.err;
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
        const fs::path d = dir / name;
        fs::create_directories(d);
        for (const auto& e : fs::directory_iterator(test::sharedData("ct/philips-phantom-5mm")))
            if (e.path().filename() != "DIRFILE") fs::copy_file(e.path(), d / e.path().filename());
        for (const auto& e : fs::directory_iterator(d)) fs::permissions(e.path(), fs::perms::owner_write, fs::perm_options::add);
        return d;
    }
    fs::path dir;
};

TEST_F(BadInput, ZeroByteAndRandomFilesNamedDcm) {
    fs::create_directories(dir / "junk");
    write(dir / "junk/empty.dcm", "");
    std::mt19937 rng(3);
    std::string noise(20000, '\0');
    for (char& c : noise) c = char(rng());
    write(dir / "junk/noise.dcm", noise);
    expectRefused({"--dicom", (dir / "junk").string()}, "no DICOM image series");
}

TEST_F(BadInput, SliceTruncatedInItsPixelData) {
    const fs::path d = copyOfSeries("truncated");
    const fs::path victim = d / "I140";
    fs::resize_file(victim, fs::file_size(victim) / 2);
    expectRefused({"--dicom", d.string()}, d.string());
}

// Found by fuzzing (tests/fuzz/FuzzDicomSeg.cpp, FuzzDicomHeader.cpp): damaged DICOM files on which
// Debian's GDCM aborts or DCMTK throws; they must be refused, naming the file, whichever way they
// arrive (GDCM only ever sees files DCMTK has parsed cleanly).
TEST_F(BadInput, FilesThatAbortGdcmOrMakeDcmtkThrow) {
    int files = 0;
    for (const auto& e : fs::directory_iterator(CLEARVIEW_FUZZ_REGRESSIONS)) {
        if (e.path().extension() != ".dcm") continue;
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
    for (const auto& e : fs::directory_iterator(CLEARVIEW_FUZZ_REGRESSIONS)) fs::copy_file(e.path(), mixed / e.path().filename());
    // (the README among them, as a README among slices would be; the file with damaged pixel data
    // still names its series, which is then refused if chosen, so it is not among the skipped)
    const test::CliResult r = test::runCli({"--dicom", mixed.string(), "--info"});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("4 file(s) that are not DICOM or are damaged were skipped"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("\"slices\": 28"), std::string::npos) << r.out;
}

// Patient data stays out of the console, the PNG and the session (issue 7): a series whose patient
// is "DOE^JANE", ID "PID-4711-SECRET", rendered with every report the CLI prints.
TEST_F(BadInput, NoPatientDataInConsoleOrImageFiles) {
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
    const test::CliResult render = test::runCli({"--dicom", d.string(), "--size", "160x120", "--timing", "--measure",
                                                 "80,60", "--out", png.string(), "--save-session", session.string()});
    ASSERT_EQ(info.status, 0) << info.err;
    ASSERT_EQ(render.status, 0) << render.err;
    auto slurp = [](const fs::path& p) {
        std::ifstream f(p, std::ios::binary);
        return std::string{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
    };
    for (const std::string& text : {info.out, info.err, render.out, render.err, slurp(png), slurp(session)})
        for (const char* secret : {"DOE", "JANE", "PID-4711"}) EXPECT_EQ(text.find(secret), std::string::npos) << secret;
}

TEST_F(BadInput, MatrixSizesDifferWithinASeries) {
    const fs::path d = copyOfSeries("sizes");
    modify(d / "I100", [](DcmDataset& ds) {
        ds.putAndInsertUint16(DCM_Rows, 256);
        ds.putAndInsertUint16(DCM_Columns, 1024);  // the same pixel count: the data fits
    });
    expectRefused({"--dicom", d.string()}, "mixes matrix sizes (512x512 and 1024x256 in " + (d / "I100").string());
}

TEST_F(BadInput, NegativePixelSpacingInDicom) {
    const fs::path d = copyOfSeries("spacing");
    modify(d / "I50", [](DcmDataset& ds) { ds.putAndInsertString(DCM_PixelSpacing, "-0.45\\0.45"); });
    expectRefused({"--dicom", d.string()}, (d / "I50").string() + ": pixel spacing -0.45");
}

TEST_F(BadInput, PixelModuleContradictsItsData) {
    const fs::path d = copyOfSeries("rows");
    modify(d / "I100", [](DcmDataset& ds) { ds.putAndInsertUint16(DCM_Rows, 2048); });
    expectRefused({"--dicom", d.string()}, (d / "I100").string() + ": the pixel data holds 524288 bytes where 2048x512");
    const fs::path b = copyOfSeries("bits");
    modify(b / "I100", [](DcmDataset& ds) { ds.putAndInsertUint16(DCM_BitsAllocated, 32); });
    expectRefused({"--dicom", b.string()}, (b / "I100").string() + ": 32-bit pixels are not supported");
}

TEST_F(BadInput, NrrdHeaderClaimingAbsurdSize) {
    write(dir / "huge.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n\n" + std::string(64, '\0'));
    expectRefused({"--volume", (dir / "huge.nrrd").string()}, "huge.nrrd");
}

TEST_F(BadInput, TruncatedNrrdData) {
    write(dir / "short.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 64 64 64\nencoding: raw\nendian: little\n\n" + std::string(1000, '\1'));
    expectRefused({"--volume", (dir / "short.nrrd").string()}, "short.nrrd");
}

TEST_F(BadInput, ZeroAndNonNumericSpacing) {
    const std::string body(8 * 4, '\0');
    write(dir / "zero.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nspacings: 1 0 1\nencoding: raw\nendian: little\n\n" + body);
    expectRefused({"--volume", (dir / "zero.nrrd").string()}, "zero.nrrd");
    write(dir / "nan-spacing.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nspacings: 1 nan 1\nencoding: raw\nendian: little\n\n" + body);
    expectRefused({"--volume", (dir / "nan-spacing.nrrd").string()}, "nan-spacing.nrrd");
}

TEST_F(BadInput, NanAndInfiniteValues) {
    std::string body;
    const float values[8] = {0, 1, 2, std::numeric_limits<float>::quiet_NaN(), 4, 5, std::numeric_limits<float>::infinity(), 7};
    body.assign(reinterpret_cast<const char*>(values), sizeof values);
    write(dir / "nan.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nendian: little\n\n" + body);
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
    write(dir / "far.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nspace: left-posterior-superior\n"
                            "space directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (10000,10000,10000)\nencoding: raw\n\n" +
                                std::string("\1\0\0\0\0\0\0\0", 8));
    expectRefused({"--labels", (dir / "far.nrrd").string()}, "does not overlap");
}

TEST_F(BadInput, EmptyLabelMap) {
    write(dir / "empty.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n" + std::string(8, '\0'));
    expectRefused({"--labels", (dir / "empty.nrrd").string()}, "holds no labels");
}

TEST_F(BadInput, UnreadableFile) {
    if (::geteuid() == 0) GTEST_SKIP() << "running as root: file permissions do not keep root out";
    write(dir / "locked.nrrd", "NRRD0004\n");
    fs::permissions(dir / "locked.nrrd", fs::perms::none);
    expectRefused({"--volume", (dir / "locked.nrrd").string()}, "locked.nrrd");
}

}  // namespace
}  // namespace cv
