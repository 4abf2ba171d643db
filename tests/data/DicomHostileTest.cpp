// Hostile DICOM input (docs/CLI.md, Input; docs/TESTING.md, Hostile inputs), each case
// made at test time from the shared series by editing tags with DCMTK, or written as a small file,
// with the outcome the contract asks for: refused with exit status 3 and a message naming the file
// and the real problem, within seconds and before anything large is decoded or allocated; or read,
// with a notice saying what was done. Nothing here is merged, stacked, wrapped or zero-filled
// silently.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <dirent.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <regex>

#include "app/common/InfoReport.h"
#include "app/common/Study.h"
#include "core/Error.h"
#include "io/DicomSeg.h"
#include "io/DicomSeries.h"
#include "io/MeshReader.h"
#include "io/NiftiHeader.h"
#include "io/VolumeReaders.h"
#include "io/VoxelData.h"
#include "segmentation/VolumeFit.h"
#include "support/DicomChecks.h"
#include "support/HostileDicom.h"
#include "support/ImageCompare.h"
#include "support/RunCli.h"

#include <zlib.h>

namespace clearview {
namespace {

namespace fs = std::filesystem;

std::string uid() {
    char buffer[100];
    return dcmGenerateUniqueIdentifier(buffer, SITE_INSTANCE_UID_ROOT);
}

std::string triple(double x, double y, double z) {
    char s[160];
    std::snprintf(s, sizeof s, "%.6f\\%.6f\\%.6f", x, y, z);
    return s;
}

Vec3 position(DcmDataset& ds) {
    Vec3 p;
    for (int a = 0; a < 3; ++a)
        ds.findAndGetFloat64(DCM_ImagePositionPatient, p[a], unsigned(a));
    return p;
}

class DicomHostile : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::path(test::outputDir()) / "dicom-hostile" /
              ::testing::UnitTest::GetInstance()->current_test_info()->name();
        fs::remove_all(dir);
        fs::create_directories(dir);
        quiet();
    }
    static void quiet() { OFLog::configure(OFLogger::FATAL_LOG_LEVEL); }

    // The shared makers of hostile DICOM (tests/support/HostileDicom.h), in this fixture's folder.
    fs::path copyOfSeries(const std::string& name,
                          const std::string& shared = "ct/philips-phantom-5mm",
                          std::size_t count = 0) {
        return test::dicom::copyOfSeries(dir / name, shared, count);
    }
    static std::vector<fs::path> slices(const fs::path& folder) {
        return test::dicom::slicesOf(folder);
    }
    static void modify(const fs::path& file, const std::function<void(DcmDataset&)>& change,
                       const fs::path& to = {}) {
        test::dicom::modify(file, change, to);
    }
    static void modifyAll(const fs::path& folder, const std::function<void(DcmDataset&)>& change) {
        test::dicom::modifyAll(folder, change);
    }
    // The CLI's outcome on `args` (under a time limit, so that a hang is a failure and not a
    // stuck test).
    test::CliResult cli(const std::vector<std::string>& args,
                        const std::vector<std::string>& env = {}) {
        return test::runCli(args, env, {.seconds = 120});
    }
    void expectRefused(const std::vector<std::string>& args,
                       const std::vector<std::string>& fragments,
                       const std::vector<std::string>& env = {}) {
        const test::CliResult r = cli(args, env);
        EXPECT_EQ(r.status, 3) << r.err;
        for (const std::string& f : fragments)
            EXPECT_NE(r.err.find(f), std::string::npos) << "expected \"" << f << "\" in: " << r.err;
        EXPECT_EQ(r.err.find(": not DICOM"), std::string::npos)
            << "no file called not DICOM: " << r.err;
        EXPECT_LT(r.seconds, 30) << "refused within seconds";
    }
    fs::path dir;
};

// ---- 1. Compressed slices whose Rows and Columns lie; the volume budget -----------------------

TEST_F(DicomHostile, Jpeg2000SlicesClaiming30000x30000AreRefusedBeforeDecoding) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("j2k", "ct/totalseg-abdomen-j2k", 2);
    modifyAll(d, [](DcmDataset& ds) {
        ds.putAndInsertUint16(DCM_Rows, 30000);
        ds.putAndInsertUint16(DCM_Columns, 30000);
    });
    const fs::path first = slices(d).front();
    const std::vector<std::string> why = {
        first.string(), "the header says 30000x30000 pixels, but its compressed image",
        "is 512x512"};
    // Under a 3 GB address-space limit: a decoder that allocated what the header claims would fail.
    const test::CliResult r = test::runCli({"--dicom", d.string(), "--info"}, {},
                                           {.addressSpaceBytes = 3'072'000'000, .seconds = 120});
    EXPECT_EQ(r.status, 3) << r.err;
    for (const std::string& f : why)
        EXPECT_NE(r.err.find(f), std::string::npos) << f << " in: " << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
    EXPECT_LT(r.seconds, 30);
    expectRefused({"--volume", first.string(), "--info"}, why);
    EXPECT_THROW(io::readDicomSeries(d.string(), ""), InputError);
}

TEST_F(DicomHostile, RleAndJpegLsHeadersThatLieAreRefused) {
    REQUIRE_SHARED_DATA();
    const fs::path rle = dir / "rle.dcm";
    modify(
        test::sharedData("syntax/emri_small_RLE.dcm"),
        [](DcmDataset& ds) { ds.putAndInsertUint16(DCM_Rows, 30000); }, rle);
    expectRefused({"--volume", rle.string(), "--info"},
                  {"rle.dcm: its RLE data", "cannot hold 64x30000 pixels"});
    const fs::path jls = dir / "jls.dcm";
    modify(
        test::sharedData("syntax/dicomParser/encapsulated/single-frame/"
                         "CT1_UNC.not_fragmented_bot_jpeg_ls.80.dcm"),
        [](DcmDataset& ds) { ds.putAndInsertUint16(DCM_Columns, 20000); }, jls);
    expectRefused({"--volume", jls.string(), "--info"},
                  {"jls.dcm: the header says 20000x512 pixels", "is 512x512"});
}

TEST_F(DicomHostile, SeriesBeyondTwiceTheVolumeBudgetIsRefusedBeforeDecoding) {
    REQUIRE_SHARED_DATA();
    // 28 slices of 512x512: 14 MB of 16-bit voxels, against a 4 MB budget (8 MB held at most).
    const std::string folder = test::sharedData("ct/philips-phantom-5mm");
    expectRefused({"--dicom", folder, "--info"}, {folder, "more than twice the volume budget"},
                  {"CLEARVIEW_VOLUME_BUDGET_MB=4"});
    try {
        (void)io::readDicomSeries(folder, "", {}, nullptr, std::size_t(4) << 20);
        FAIL() << "beyond the budget";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("twice the volume budget"), std::string::npos)
            << e.what();
    }
    EXPECT_NO_THROW(io::readDicomSeries(folder, "", {}, nullptr, std::size_t(8) << 20));
}

TEST_F(DicomHostile, SeriesBeyondTheBudgetIsReducedWhileItIsRead) {
    REQUIRE_SHARED_DATA();
    // The same 14 MB series against a 4 MB budget, this time with a reduction asked for (as
    // rendering and --volume-budget do): averaged slab by slab as the slices are decoded, so it is
    // never held whole (held whole it would be refused, above). The voxels are exactly those of
    // the whole series reduced afterwards.
    const std::string folder = test::sharedData("ct/philips-phantom-5mm");
    const std::array<int, 3> factors{2, 3, 2};
    Grid asked;
    const Volume whileRead =
        io::readDicomSeries(folder, "", {}, nullptr, std::size_t(4) << 20, [&](const Grid& g) {
            asked = g;
            return factors;
        });
    const Volume whole = io::readDicomSeries(folder, "");
    EXPECT_TRUE(asked.sameAs(whole.grid)) << "the plan is asked with the series' own grid";
    const Volume after = seg::downsample(whole, factors);
    EXPECT_EQ(whileRead.grid.dims, (std::array<int, 3>{256, 171, 14}));
    EXPECT_TRUE(whileRead.grid.sameAs(after.grid));
    EXPECT_EQ(whileRead.voxels, after.voxels);

    // Rendering with --volume-budget 4 reads it so, says what was reduced, and makes the image.
    const fs::path png = dir / "reduced.png";
    const test::CliResult r =
        cli({"--dicom", folder, "--volume-budget", "4", "--size", "64x64", "--out", png.string()});
    EXPECT_EQ(r.status, 0) << r.err;
    // 14.7 MB into 4: 2x2 blocks (3.7 MB) on a GPU of its own; 4x3 (1.2 MB, three times 3.5)
    // where the texture and the smoothed copy of these thick slices are copies in main memory
    // (llvmpipe), as the notice then says.
    const bool shared = r.err.find("share the budget") != std::string::npos;
    EXPECT_NE(r.err.find(shared ? "averaged over 4x3x1 voxel blocks (128x171x28 voxels"
                                : "averaged over 2x2x1 voxel blocks (256x256x28 voxels"),
              std::string::npos)
        << r.err;
    EXPECT_TRUE(fs::exists(png));
}

// ---- 2. Files that used to hang the folder scan ------------------------------------------------

TEST_F(DicomHostile, HugeFilesOfZerosAmongTheSlicesAreSkippedAtOnce) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("zeros");
    // Sparse: 4 GB each on paper, nothing on disk.
    std::ofstream(d / "zeros.dcm").close();
    {
        std::ofstream magic(d / "dicm-then-zeros", std::ios::binary);
        magic << std::string(128, '\0') << "DICM";
    }
    fs::resize_file(d / "zeros.dcm", std::uintmax_t(4) << 30);
    fs::resize_file(d / "dicm-then-zeros", std::uintmax_t(4) << 30);
    const test::CliResult r = cli({"--dicom", d.string(), "--info"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_LT(r.seconds, 20) << "two 4 GB files are told apart without being parsed";
    EXPECT_NE(r.err.find("2 file(s) that are not DICOM or are damaged were skipped"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("zeros.dcm: not DICOM"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("dicm-then-zeros: damaged DICOM file (holds only zeros"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.out.find("\"slices\": 28"), std::string::npos) << r.out;

    // A slice followed by 3 GB of zeros is damaged: its series is refused, naming it, at once.
    const fs::path t = copyOfSeries("tail");
    fs::resize_file(t / "I100", std::uintmax_t(3) << 30);
    expectRefused({"--dicom", t.string(), "--info"},
                  {(t / "I100").string() + ": damaged DICOM file", "GB of zeros"});
}

// A deflated data set (1.2.840.10008.1.2.1.99) of 1.5 GB of zeros in a 1.5 MB file: DCMTK would
// inflate and hold all of it while scanning the folder.
TEST_F(DicomHostile, DeflateBombAmongTheSlicesIsSkipped) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("deflate", "ct/philips-phantom-5mm", 4);
    const fs::path bomb = d / "bomb.dcm";
    {
        DcmFileFormat ff;
        ff.getDataset()->putAndInsertString(DCM_SOPClassUID, UID_SecondaryCaptureImageStorage);
        ff.getDataset()->putAndInsertString(DCM_SOPInstanceUID, uid().c_str());
        ASSERT_TRUE(ff.saveFile(bomb.c_str(), EXS_DeflatedLittleEndianExplicit).good());
    }
    // Keep the meta header (group length at byte 140), replace the data set by the bomb.
    std::string bytes;
    {
        std::ifstream in(bomb, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    ASSERT_EQ(bytes.substr(128, 4), "DICM");
    const uint32_t group = uint8_t(bytes[140]) | uint8_t(bytes[141]) << 8 |
                           uint8_t(bytes[142]) << 16 | uint32_t(uint8_t(bytes[143])) << 24;
    bytes.resize(144 + group);
    z_stream z{};
    ASSERT_EQ(deflateInit2(&z, 1, Z_DEFLATED, -MAX_WBITS, 9, Z_RLE), Z_OK);
    std::vector<uint8_t> zeros(1 << 20, 0), out(1 << 16);
    for (int mb = 0; mb < 1536; ++mb) {
        z.next_in = zeros.data();
        z.avail_in = unsigned(zeros.size());
        const int flush = mb == 1535 ? Z_FINISH : Z_NO_FLUSH;
        do {
            z.next_out = out.data();
            z.avail_out = unsigned(out.size());
            deflate(&z, flush);
            bytes.append(reinterpret_cast<const char*>(out.data()), out.size() - z.avail_out);
        } while (z.avail_out == 0);
    }
    deflateEnd(&z);
    ASSERT_LT(bytes.size(), std::size_t(4) << 20);
    std::ofstream(bomb, std::ios::binary) << bytes;
    const test::CliResult r = test::runCli({"--dicom", d.string(), "--info"}, {},
                                           {.addressSpaceBytes = 3'072'000'000, .seconds = 120});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_LT(r.seconds, 20);
    EXPECT_NE(
        r.err.find(
            "bomb.dcm: damaged DICOM file (its deflated data set inflates to more than 1.0 GB"),
        std::string::npos)
        << r.err;
    EXPECT_NE(r.out.find("\"slices\": 4"), std::string::npos) << r.out;
}

TEST_F(DicomHostile, FifosAndDevicesInTheFolderAreNeverOpened) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("fifo");
    ASSERT_EQ(::mkfifo((d / "pipe.dcm").c_str(), 0644), 0);
    fs::create_symlink("/dev/zero", d / "zero.dcm");
    fs::create_symlink("/dev/null", d / "null.dcm");
    const test::CliResult r = cli({"--dicom", d.string(), "--info"});
    ASSERT_EQ(r.status, 0) << "a blocking read ends in timeout's 124: " << r.err;
    EXPECT_LT(r.seconds, 20);
    EXPECT_NE(r.err.find("pipe.dcm: a FIFO (named pipe), not a file: not read"), std::string::npos)
        << r.err;
    EXPECT_NE(
        r.err.find("3 file(s) that are not DICOM, are damaged or cannot be read were skipped"),
        std::string::npos)
        << r.err;
    EXPECT_NE(r.out.find("\"slices\": 28"), std::string::npos) << r.out;
}

// ---- 3. Geometry: one validator for every series -----------------------------------------------

TEST_F(DicomHostile, OrientationThatIsNotTwoPerpendicularUnitVectorsIsRefused) {
    REQUIRE_SHARED_DATA();
    const fs::path nan = copyOfSeries("nan");
    modify(nan / "I100", [](DcmDataset& ds) {
        ds.putAndInsertString(DCM_ImageOrientationPatient, "nan\\0\\0\\0\\1\\0");
    });
    expectRefused({"--dicom", nan.string(), "--info"},
                  {(nan / "I100").string() + ": Image Orientation (Patient)"});
    const fs::path zeros = copyOfSeries("zeros");
    modifyAll(zeros, [](DcmDataset& ds) {
        ds.putAndInsertString(DCM_ImageOrientationPatient, "0\\0\\0\\0\\0\\0");
    });
    expectRefused({"--dicom", zeros.string(), "--info"},
                  {"Image Orientation (Patient) \"0\\0\\0\\0\\0\\0\" is not two unit vectors"});
    const fs::path skew = copyOfSeries("skew");
    modifyAll(skew, [](DcmDataset& ds) {
        ds.putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0.5\\0.8660254\\0");
    });
    expectRefused({"--dicom", skew.string(), "--info"},
                  {"is not two perpendicular directions (60 degrees apart)"});
    // A series of one slice is held to the same rule.
    const fs::path one = copyOfSeries("one", "ct/philips-phantom-5mm", 1);
    modifyAll(one, [](DcmDataset& ds) {
        ds.putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0\\0\\0");
    });
    expectRefused({"--dicom", one.string(), "--info"},
                  {slices(one).front().string() + ": Image Orientation (Patient)"});
}

TEST_F(DicomHostile, SliceMovedSidewaysIsRefusedNotStacked) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("sideways");
    modify(d / "I100", [](DcmDataset& ds) {
        const Vec3 p = position(ds);
        ds.putAndInsertString(DCM_ImagePositionPatient, triple(p.x + 100, p.y, p.z).c_str());
    });
    expectRefused({"--dicom", d.string(), "--info"},
                  {(d / "I100").string() + " lies 100.0 mm off the line through the other slices"});
    const fs::path far = copyOfSeries("far");
    modify(far / "I100", [](DcmDataset& ds) {
        ds.putAndInsertString(DCM_ImagePositionPatient, "1e308\\-1.85\\741.21");
    });
    expectRefused({"--dicom", far.string(), "--info"},
                  {(far / "I100").string() + ": Image Position (Patient)", "more than 100 m"});
    // A fraction of a pixel off the line: read, each slice resampled where its tags put it, and
    // said so.
    const fs::path nudged = copyOfSeries("nudged");
    modify(nudged / "I100", [](DcmDataset& ds) {
        const Vec3 p = position(ds);
        ds.putAndInsertString(DCM_ImagePositionPatient, triple(p.x + 0.2, p.y, p.z).c_str());
    });
    const Volume v = io::readDicomSeries(nudged.string(), "");
    EXPECT_TRUE(std::any_of(v.warnings.begin(), v.warnings.end(), [](const std::string& w) {
        return w.find("off a straight line: resampled") != std::string::npos;
    }));
}

TEST_F(DicomHostile, AllSlicesAtOnePositionSayWhy) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("one-place");
    modifyAll(d, [](DcmDataset& ds) {
        ds.putAndInsertString(DCM_ImagePositionPatient, "-115.5\\-1.85\\696.21");
    });
    const test::CliResult r = cli({"--dicom", d.string(), "--info"});
    EXPECT_EQ(r.status, 3);
    EXPECT_NE(r.err.find("all 28 slices lie at one position"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("nan"), std::string::npos) << r.err;
}

TEST_F(DicomHostile, SliceWithoutPositionAmongOthersIsRefused) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("no-position");
    modify(d / "I50", [](DcmDataset& ds) { ds.findAndDeleteElement(DCM_ImagePositionPatient); });
    expectRefused({"--dicom", d.string(), "--info"},
                  {(d / "I50").string() + ": it has no Image Position (Patient)"});
}

// Bad anonymisers give two studies one Series Instance UID: kept apart (never merged into one
// volume with a fake gantry tilt), or refused where they cannot be told apart.
TEST_F(DicomHostile, TwoScansUnderOneSeriesUidAreKeptApartOrRefused) {
    REQUIRE_SHARED_DATA();
    auto secondScan = [&](const std::string& name, bool newStudy, bool newInstances, Vec3 shift) {
        fs::path d = copyOfSeries(name);
        const fs::path b = d / "b";
        fs::create_directories(b);
        const std::string study = uid(), frame = uid();
        for (const fs::path& f : slices(d)) {
            if (!newStudy && !newInstances && shift == Vec3{}) {
                fs::copy_file(f, b / f.filename());  // a plain copy
                continue;
            }
            modify(
                f,
                [&](DcmDataset& ds) {
                    if (newStudy) {
                        ds.putAndInsertString(DCM_StudyInstanceUID, study.c_str());
                        ds.putAndInsertString(DCM_FrameOfReferenceUID, frame.c_str());
                    }
                    if (newInstances)
                        ds.putAndInsertString(DCM_SOPInstanceUID, uid().c_str());
                    const Vec3 p = position(ds);
                    ds.putAndInsertString(
                        DCM_ImagePositionPatient,
                        triple(p.x + shift.x, p.y + shift.y, p.z + shift.z).c_str());
                },
                b / f.filename());
        }
        return d;
    };
    // Another study, 60 mm to the side and 40 mm along: two series of 28 slices.
    const fs::path studies = secondScan("studies", true, true, {60, 0, 40});
    const test::CliResult r = cli({"--dicom", studies.string(), "--info"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("is shared by 2 sets of files with different Study Instance UIDs"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.out.find("\"slices\": 28"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("tilt"), std::string::npos) << r.out;
    DcmFileFormat ff;
    ASSERT_TRUE(ff.loadFile((studies / "I100").c_str()).good());
    OFString series;
    ff.getDataset()->findAndGetOFString(DCM_SeriesInstanceUID, series);
    expectRefused({"--dicom", studies.string(), "--series", series.c_str(), "--info"},
                  {"choose one by its number"});
    const test::CliResult second = cli({"--dicom", studies.string(), "--series", "2", "--info"});
    EXPECT_EQ(second.status, 0) << second.err;
    EXPECT_NE(second.out.find("\"slices\": 28"), std::string::npos);

    // One study, one frame of reference, two stacks side by side and interleaved: refused.
    const fs::path beside = secondScan("beside", false, true, {30, 0, 2.5});
    expectRefused({"--dicom", beside.string(), "--info"},
                  {"slices lie off the line through the others' positions"});
    // Two stacks at the same places (other instances): which slice is which cannot be told.
    const fs::path twice = secondScan("twice", false, true, {0, 0, 0});
    expectRefused({"--dicom", twice.string(), "--info"},
                  {"the series holds two stacks at the same places"});
    // The same instances twice (a folder copied into itself): read once, and said so.
    const fs::path copies = secondScan("copies", false, false, {0, 0, 0});
    const test::CliResult c = cli({"--dicom", copies.string(), "--info"});
    ASSERT_EQ(c.status, 0) << c.err;
    EXPECT_NE(c.err.find("28 file(s) are copies of other slices"), std::string::npos) << c.err;
    EXPECT_NE(c.out.find("\"slices\": 28"), std::string::npos) << c.out;
}

// ---- 4. Values beyond 16 bits ------------------------------------------------------------------

std::size_t clippedCount(const Volume& v) {
    static const std::regex count(R"((\d+) voxel\(s\) hold values beyond the 16-bit range)");
    for (const std::string& w : v.warnings) {
        std::smatch m;
        if (std::regex_search(w, m, count))
            return std::stoul(m[1]);
    }
    return 0;
}

TEST_F(DicomHostile, RescaleSlopeOf1000IsClippedAndCountedNotWrapped) {
    REQUIRE_SHARED_DATA();
    const Volume before = io::readDicomSeries(test::sharedData("ct/philips-phantom-5mm"), "");
    const fs::path d = copyOfSeries("slope");
    modifyAll(d, [](DcmDataset& ds) { ds.putAndInsertString(DCM_RescaleSlope, "1000"); });
    const Volume after = io::readDicomSeries(d.string(), "");
    ASSERT_EQ(after.voxels.size(), before.voxels.size());
    // Stored value s = HU + 1024 (intercept -1024); now s * 1000 - 1024.
    std::size_t expected = 0;
    for (std::size_t i = 0; i < before.voxels.size(); ++i) {
        const double value = (before.voxels[i] + 1024.0) * 1000 - 1024;
        if (value > 32767 || value < -32768) {
            ++expected;
            ASSERT_EQ(after.voxels[i], value > 0 ? 32767 : -32768) << "voxel " << i << " wrapped";
        } else {
            ASSERT_EQ(after.voxels[i], int16_t(value)) << i;
        }
    }
    ASSERT_GT(expected, 1000u);
    EXPECT_EQ(clippedCount(after), expected);
}

TEST_F(DicomHostile, UnsignedValuesAbove32767AreClippedAndCounted) {
    REQUIRE_SHARED_DATA();
    const fs::path d = copyOfSeries("uint16");
    modify(d / "I100", [](DcmDataset& ds) {
        std::vector<Uint16> pixels(std::size_t{512} * 512, 100);
        for (std::size_t i = 0; i < 1000; ++i)
            pixels[i * 97] = 40000;
        ds.putAndInsertUint16(DCM_PixelRepresentation, 0);
        ds.putAndInsertUint16(DCM_BitsStored, 16);
        ds.putAndInsertUint16(DCM_HighBit, 15);
        ds.putAndInsertString(DCM_RescaleSlope, "1");
        ds.putAndInsertString(DCM_RescaleIntercept, "0");
        ds.putAndInsertUint16Array(DCM_PixelData, pixels.data(), pixels.size());
    });
    const Volume v = io::readDicomSeries(d.string(), "");
    EXPECT_EQ(clippedCount(v), 1000u);
    EXPECT_EQ(std::count(v.voxels.begin(), v.voxels.end(), int16_t(32767)), 1000);
    EXPECT_EQ(std::count(v.voxels.begin(), v.voxels.end(), int16_t(40000 - 65536)), 0)
        << "no wrapped value";
}

// ---- 5. DICOM Segmentations
// ----------------------------------------------------------------------

DcmItem* frameGroup(DcmDataset& ds, unsigned long frame, const DcmTagKey& sequence) {
    DcmItem* perFrame = nullptr;
    DcmItem* inner = nullptr;
    if (ds.findAndGetSequenceItem(DCM_PerFrameFunctionalGroupsSequence, perFrame, long(frame))
            .good() &&
        perFrame)
        perFrame->findAndGetSequenceItem(sequence, inner, 0);
    return inner;
}

TEST_F(DicomHostile, SegmentationDeclaringAHugeGridIsRefusedBeforeAllocating) {
    REQUIRE_SHARED_DATA();
    const fs::path far = dir / "far.dcm";
    modify(
        test::sharedData("seg/dcmqi/liver.dcm"),
        [](DcmDataset& ds) {
            DcmItem* plane = frameGroup(ds, 0, DCM_PlanePositionSequence);
            ASSERT_NE(plane, nullptr);
            Vec3 p;
            for (int a = 0; a < 3; ++a)
                plane->findAndGetFloat64(DCM_ImagePositionPatient, p[a], unsigned(a));
            plane->putAndInsertString(DCM_ImagePositionPatient,
                                      triple(p.x, p.y, p.z - 20000).c_str());
        },
        far);
    const auto start = std::chrono::steady_clock::now();
    try {
        (void)io::readLabelMap(far.string());
        FAIL() << "a grid 20 m long";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("far.dcm: the frames span"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("more than twice the volume budget"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5);
    const fs::path rows = dir / "rows.dcm";
    modify(
        test::sharedData("seg/dcmqi/liver.dcm"),
        [](DcmDataset& ds) { ds.putAndInsertUint16(DCM_Rows, 30000); }, rows);
    try {
        (void)io::readLabelMap(rows.string());
        FAIL() << "Rows that lie";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("rows.dcm: the pixel data holds"), std::string::npos)
            << e.what();
    }
}

TEST_F(DicomHostile, SegmentationGridBeyondTheMemoryIsSaidSoAndBeyondTheBudgetRefusedFirst) {
    REQUIRE_SHARED_DATA();
    // The liver's first frame moved 6800 slices away: a grid of 512x512x6803 16-bit labels
    // (3.6 GB), within twice the default budget but not within a 3 GB address space.
    const LabelMap liver = io::readLabelMap(test::sharedData("seg/dcmqi/liver.dcm"));
    const double dz = liver.grid.spacing.z;
    const fs::path far = dir / "far.dcm";
    modify(
        test::sharedData("seg/dcmqi/liver.dcm"),
        [&](DcmDataset& ds) {
            DcmItem* plane = frameGroup(ds, 0, DCM_PlanePositionSequence);
            ASSERT_NE(plane, nullptr);
            Vec3 p;
            for (int a = 0; a < 3; ++a)
                plane->findAndGetFloat64(DCM_ImagePositionPatient, p[a], unsigned(a));
            const Vec3 n = liver.grid.direction * Vec3{0, 0, 1};
            const Vec3 q = p - n * (6800 * dz);
            plane->putAndInsertString(DCM_ImagePositionPatient, triple(q.x, q.y, q.z).c_str());
        },
        far);
    const std::string ct = test::sharedData("seg/dcmqi/ct-3slice");
    const test::CliResult r = test::runCli({"--dicom", ct, "--labels", far.string(), "--info"}, {},
                                           {.addressSpaceBytes = 3'072'000'000, .seconds = 120});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find("not enough memory to read " + far.string() + " ("), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(" MB needed)"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("damaged"), std::string::npos) << "not damage: " << r.err;
    // Against a budget of 1 GB it is refused from its header, before anything is allocated.
    expectRefused({"--dicom", ct, "--labels", far.string(), "--info"},
                  {far.string() + ": the frames span 6802.0 mm at 1 mm between slices: the "
                                  "image is 512x512x6803 voxels",
                   "more than twice the volume budget of 1.0 GB"},
                  {"CLEARVIEW_VOLUME_BUDGET_MB=1024"});
    try {
        (void)io::readLabelMap(far.string(), {}, std::size_t(1) << 30);
        FAIL() << "a grid beyond the budget";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("twice the volume budget of 1.0 GB"),
                  std::string::npos)
            << e.what();
    }
}

// liver.dcm (binary) rewritten as a fractional SEG: a pixel of the liver is `maximum`, others 0.
void makeFractional(DcmDataset& ds, Uint16 maximum) {
    Uint16 rows = 0, columns = 0;
    ds.findAndGetUint16(DCM_Rows, rows);
    ds.findAndGetUint16(DCM_Columns, columns);
    long frames = 0;
    ds.findAndGetLongInt(DCM_NumberOfFrames, frames);
    const Uint8* packed = nullptr;
    unsigned long length = 0;
    ASSERT_TRUE(ds.findAndGetUint8Array(DCM_PixelData, packed, &length).good());
    const std::size_t pixels = std::size_t(rows) * columns * std::size_t(frames);
    std::vector<Uint8> bytes(pixels);
    for (std::size_t p = 0; p < pixels; ++p)
        bytes[p] = (packed[p / 8] >> (p % 8)) & 1 ? Uint8(maximum ? maximum : 200) : 0;
    ds.putAndInsertString(DCM_SegmentationType, "FRACTIONAL");
    ds.putAndInsertString(DCM_SegmentationFractionalType, "PROBABILITY");
    ds.putAndInsertUint16(DCM_MaximumFractionalValue, maximum);
    ds.putAndInsertUint16(DCM_BitsAllocated, 8);
    ds.putAndInsertUint16(DCM_BitsStored, 8);
    ds.putAndInsertUint16(DCM_HighBit, 7);
    ds.putAndInsertUint8Array(DCM_PixelData, bytes.data(), bytes.size());
}

TEST_F(DicomHostile, FractionalSegmentationWithMaximumZeroIsRefused) {
    REQUIRE_SHARED_DATA();
    const LabelMap binary = io::readLabelMap(test::sharedData("seg/dcmqi/liver.dcm"));
    const fs::path good = dir / "fractional.dcm", zero = dir / "max-zero.dcm";
    modify(
        test::sharedData("seg/dcmqi/liver.dcm"), [](DcmDataset& ds) { makeFractional(ds, 255); },
        good);
    modify(
        test::sharedData("seg/dcmqi/liver.dcm"), [](DcmDataset& ds) { makeFractional(ds, 0); },
        zero);
    const LabelMap fractional = io::readLabelMap(good.string());
    EXPECT_EQ(fractional.labels, binary.labels) << "the fractional copy (maximum 255) is the liver";
    try {
        (void)io::readLabelMap(zero.string());
        FAIL() << "maximum 0 labelled every pixel";
    } catch (const InputError& e) {
        EXPECT_NE(
            std::string(e.what()).find(
                "max-zero.dcm: a fractional segmentation whose Maximum Fractional Value is 0"),
            std::string::npos)
            << e.what();
    }
}

void renumberSegments(DcmDataset& ds, const std::map<Uint16, Uint16>& to) {
    DcmSequenceOfItems* segments = nullptr;
    ASSERT_TRUE(ds.findAndGetSequence(DCM_SegmentSequence, segments).good());
    for (unsigned long i = 0; i < segments->card(); ++i) {
        Uint16 n = 0;
        segments->getItem(i)->findAndGetUint16(DCM_SegmentNumber, n);
        segments->getItem(i)->putAndInsertUint16(DCM_SegmentNumber, to.at(n));
    }
    long frames = 0;
    ds.findAndGetLongInt(DCM_NumberOfFrames, frames);
    for (long f = 0; f < frames; ++f) {
        DcmItem* which = frameGroup(ds, unsigned(f), DCM_SegmentIdentificationSequence);
        ASSERT_NE(which, nullptr);
        Uint16 n = 0;
        which->findAndGetUint16(DCM_ReferencedSegmentNumber, n);
        which->putAndInsertUint16(DCM_ReferencedSegmentNumber, to.at(n));
    }
}

TEST_F(DicomHostile, SegmentNumbersWithGapsKeepTheirNamesAndDuplicatesAreRefused) {
    REQUIRE_SHARED_DATA();
    const std::string shared = test::sharedData("seg/dcmqi/partial_overlaps.dcm");
    const LabelMap original = io::readLabelMap(shared);
    ASSERT_EQ(original.segments.size(), 5u);
    const std::map<Uint16, Uint16> gaps = {{1, 2}, {2, 5}, {3, 6}, {4, 9}, {5, 40}};
    const fs::path gapped = dir / "gapped.dcm";
    modify(
        shared, [&](DcmDataset& ds) { renumberSegments(ds, gaps); }, gapped);
    const LabelMap m = io::readLabelMap(gapped.string());
    ASSERT_EQ(m.segments.size(), 5u);
    for (const Segment& s : original.segments) {
        const int value = gaps.at(Uint16(s.value));
        const auto it = std::find_if(m.segments.begin(), m.segments.end(),
                                     [&](const Segment& x) { return x.value == value; });
        ASSERT_NE(it, m.segments.end()) << "segment number " << value;
        EXPECT_EQ(it->name, s.name)
            << "segment " << s.value << " renumbered " << value << " keeps its name";
        std::vector<bool> a(65536, false), b(65536, false);
        a[std::size_t(s.value)] = true;
        b[std::size_t(value)] = true;
        std::size_t same = 0, count = 0;
        for (std::size_t n = 0; n < original.labels.size(); ++n) {
            count += original.carries(n, a);
            same += original.carries(n, a) && m.carries(n, b);
        }
        EXPECT_GT(count, 0u);
        EXPECT_EQ(same, count) << s.name << ": its voxels carry its new number";
    }
    const fs::path twice = dir / "twice.dcm";
    modify(
        shared,
        [&](DcmDataset& ds) {
            renumberSegments(ds, {{1, 1}, {2, 1}, {3, 3}, {4, 4}, {5, 5}});
        },
        twice);
    try {
        (void)io::readLabelMap(twice.string());
        FAIL() << "segment number 1 twice";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("twice.dcm: segment number 1 is defined twice"),
                  std::string::npos)
            << e.what();
    }
}

// ---- 5b. Volume files and meshes through the CLI: memory and binary STL headers
// ----------------------------------------------

TEST_F(DicomHostile, VolumeBeyondTheMemoryIsSaidSoNotABareBadAlloc) {
    REQUIRE_SHARED_DATA();
    // The small abdomen CT's NIfTI header declaring 1024x1024x1200 16-bit voxels (2.4 GB) over a
    // sparse file that holds them: within twice the default budget, beyond a 2 GB address space.
    const std::string header = io::decompressedHead(
        test::sharedData("labels/totalseg-small-ct.nii.gz"), io::kNiftiHeaderBytes);
    ASSERT_EQ(header.size(), io::kNiftiHeaderBytes);
    std::string h = header + std::string(4, '\0');
    const int16_t dims[4] = {3, 1024, 1024, 1200};
    std::memcpy(h.data() + 40, dims, sizeof dims);
    const fs::path big = dir / "big.nii";
    std::ofstream(big, std::ios::binary) << h;
    fs::resize_file(big, h.size() + std::uintmax_t(1024) * 1024 * 1200 * 2);
    const test::CliResult r = test::runCli({"--volume", big.string(), "--info"}, {},
                                           {.addressSpaceBytes = 2'048'000'000, .seconds = 120});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find("not enough memory to read " + big.string() + " (2400 MB needed)"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
    EXPECT_LT(r.seconds, 30);
    expectRefused({"--volume", big.string(), "--info"},
                  {big.string(), "1024x1024x1200", "more than twice the volume budget of 1.0 GB"},
                  {"CLEARVIEW_VOLUME_BUDGET_MB=1024"});
}

TEST_F(DicomHostile, CompressedVolumeClaimingMoreThanItHoldsIsRefusedUnderAMemoryLimit) {
    REQUIRE_SHARED_DATA();
    // The 8-bit chest claiming 100 times its slices: 1.7 GB of voxels from 1.5 MB, refused from
    // its data before anything is allocated, under a 1 GB address space.
    const std::string chest = [] {
        std::ifstream in(test::sharedData("volumes/lidc-chest-8bit.mha"), std::ios::binary);
        return std::string{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    }();
    std::string lying = chest;
    const std::size_t at = lying.find("DimSize = 256 256 133");
    ASSERT_NE(at, std::string::npos);
    lying.replace(at, 21, "DimSize = 256 256 13300");
    const fs::path p = dir / "chest-100x.mha";
    std::ofstream(p, std::ios::binary) << lying;
    const test::CliResult r = test::runCli({"--volume", p.string(), "--info"}, {},
                                           {.addressSpaceBytes = 1'024'000'000, .seconds = 120});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find(p.string() + ": the voxel data ends early: the header declares "
                                      "256x256x13300 voxels"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("not enough memory"), std::string::npos) << r.err;
}

// The foot bones (shared PLY, in decimetres) in millimetres inside the head sample, as a binary
// STL whose 80-byte header starts with "solid" (CAD exporters write the part's name there).
std::string footAsSolidBinaryStl() {
    const Mesh foot = io::readMesh(test::sharedData("meshes/footbones.ply"));
    std::string stl = "solid footbones";
    stl.resize(80, ' ');
    const auto count = uint32_t(foot.triangles.size());
    stl.append(reinterpret_cast<const char*>(&count), 4);
    for (const auto& tri : foot.triangles) {
        stl.append(12, '\0');
        for (uint32_t i : tri) {
            const Vec3 v = foot.vertices[i];
            const float xyz[3] = {float(v.x * 10), float(v.y * 10 + 100), float(v.z * 10 + 760)};
            stl.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
        }
        stl.append(2, '\0');
    }
    return stl;
}

TEST_F(DicomHostile, BinaryStlWithASolidHeaderIsAFocusAndACutOneIsNamed) {
    REQUIRE_SHARED_DATA();
    const std::string stl = footAsSolidBinaryStl();
    const fs::path foot = dir / "foot.stl", cut = dir / "foot-cut.stl";
    std::ofstream(foot, std::ios::binary) << stl;
    std::ofstream(cut, std::ios::binary) << stl.substr(0, stl.size() - 30);
    const fs::path png = dir / "foot.png";
    const test::CliResult r =
        cli({"--sample", "head", "--focus", "mesh:" + foot.string(), "--importance", "distance",
             "--size", "160x120", "--out", png.string()});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::exists(png));
    EXPECT_EQ(r.err.find("no voxel carries"), std::string::npos) << r.err;
    const test::CliResult refused = cli({"--sample", "head", "--focus", "mesh:" + cut.string(),
                                         "--size", "160x120", "--out", (dir / "cut.png").string()});
    EXPECT_EQ(refused.status, 3) << refused.err;
    EXPECT_NE(refused.err.find(cut.string() + ": the binary STL file declares 4204 triangles"),
              std::string::npos)
        << refused.err;
    EXPECT_FALSE(fs::exists(dir / "cut.png"));
}

// ---- 6. Messages that say what really happened
// -----------------------------------------------------

// Folders deeper than PATH_MAX are made and removed relative to their parents (openat and friends).
int openDir(int parent, const std::string& name) {
    return ::openat(parent, name.c_str(), O_RDONLY | O_DIRECTORY);
}
void removeTree(int parent, const std::string& name) {
    const int fd = openDir(parent, name);
    if (fd < 0) {
        ::unlinkat(parent, name.c_str(), 0);
        return;
    }
    std::vector<std::string> names;
    if (DIR* d = ::fdopendir(::dup(fd))) {
        while (dirent* e = ::readdir(d))
            if (std::string(e->d_name) != "." && std::string(e->d_name) != "..")
                names.emplace_back(e->d_name);
        ::closedir(d);
    }
    for (const std::string& n : names)
        removeTree(fd, n);
    ::close(fd);
    ::unlinkat(parent, name.c_str(), AT_REMOVEDIR);
}

TEST_F(DicomHostile, ValidSliceAtAPathLongerThanTheSystemOpensIsNotCalledNotDicom) {
    const std::string segment(200, 'd');
    int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    ASSERT_GE(fd, 0);
    std::string folder = dir.string();
    while (folder.size() + segment.size() + 1 < 4090) {
        ASSERT_EQ(::mkdirat(fd, segment.c_str(), 0755), 0);
        const int next = openDir(fd, segment);
        ::close(fd);
        fd = next;
        folder += "/" + segment;
    }
    // The file's own path passes 4096 characters; its folder's does not.
    const std::string name = "I100-" + std::string(4100 - folder.size(), 'x');
    {
        std::ifstream in(test::sharedData("ct/philips-phantom-5mm/I100"), std::ios::binary);
        const std::string bytes{std::istreambuf_iterator<char>(in),
                                std::istreambuf_iterator<char>()};
        const int out = ::openat(fd, name.c_str(), O_WRONLY | O_CREAT, 0644);
        ASSERT_GE(out, 0);
        ASSERT_EQ(::write(out, bytes.data(), bytes.size()), ssize_t(bytes.size()));
        ::close(out);
    }
    ASSERT_EQ(::mkdirat(fd, segment.c_str(), 0755), 0);
    ::close(fd);
    const test::CliResult r = cli({"--dicom", folder, "--info"});
    EXPECT_EQ(r.status, 3);
    EXPECT_NE(r.err.find(name.substr(0, 40)), std::string::npos) << "the file is named: " << r.err;
    EXPECT_NE(r.err.find(": the path is 4106 characters long, more than this system opens"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find(": not DICOM"), std::string::npos) << r.err;
    // The folder itself beyond the limit.
    expectRefused({"--dicom", folder + "/" + segment, "--info"},
                  {"characters long, more than this system opens"});
    removeTree(AT_FDCWD, (dir / segment).string());
}

TEST_F(DicomHostile, SeriesInSubfoldersTooDeepToOpenAreFoundAndSaidWhere) {
    REQUIRE_SHARED_DATA();
    // The head phantom's slices 45 levels down, at a path of about 4600 characters: deeper than
    // the system opens by path (4095), made relative to their parents.
    const std::string segment(100, 'd');
    int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::mkdirat(fd, "study", 0755), 0);
    int next = openDir(fd, "study");
    ::close(fd);
    fd = next;
    std::string folder = (dir / "study").string();
    for (int level = 0; level < 45; ++level) {
        ASSERT_EQ(::mkdirat(fd, segment.c_str(), 0755), 0);
        next = openDir(fd, segment);
        ::close(fd);
        fd = next;
        folder += "/" + segment;
    }
    ASSERT_GT(folder.size(), 4096u);
    int copied = 0;
    for (const fs::path& slice : slices(test::sharedData("ct/philips-phantom-5mm"))) {
        std::ifstream in(slice, std::ios::binary);
        const std::string bytes{std::istreambuf_iterator<char>(in),
                                std::istreambuf_iterator<char>()};
        const int out = ::openat(fd, slice.filename().c_str(), O_WRONLY | O_CREAT, 0644);
        ASSERT_GE(out, 0);
        ASSERT_EQ(::write(out, bytes.data(), bytes.size()), ssize_t(bytes.size()));
        ::close(out);
        ++copied;
    }
    ::close(fd);
    const std::string study = (dir / "study").string();
    const test::CliResult r = cli({"--dicom", study, "--info"});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find(study + ": no DICOM image series found in this folder (" +
                         std::to_string(copied) +
                         " DICOM file(s) lie in subfolders too deep to be read (the search went "),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("levels down, to paths of 4095 characters, the longest this system "
                         "opens); some lie 45 levels down, in " +
                         folder + ". Move that folder to a shorter path"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("not DICOM"), std::string::npos) << r.err;
    // Beside a series the system can open, the deep one is a notice.
    copyOfSeries("study/shallow", "ct/philips-phantom-5mm");
    const test::CliResult shallow = cli({"--dicom", study, "--info"});
    EXPECT_EQ(shallow.status, 0) << shallow.err;
    EXPECT_NE(shallow.err.find("notice: " + study + ": " + std::to_string(copied) +
                               " DICOM file(s) lie in subfolders too deep to be read"),
              std::string::npos)
        << shallow.err;
    removeTree(AT_FDCWD, study);
}

TEST_F(DicomHostile, UnreadableSliceIsNamedAsUnreadable) {
    if (::geteuid() == 0)
        GTEST_SKIP() << "running as root: file permissions do not keep root out";
    const fs::path d = copyOfSeries("locked");
    fs::permissions(d / "I100", fs::perms::none);
    const test::CliResult r = cli({"--dicom", d.string(), "--info"});
    EXPECT_NE(r.err.find("I100: cannot be read: permission denied"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find(": not DICOM"), std::string::npos) << r.err;
    fs::permissions(d / "I100", fs::perms::owner_all);
}

// ---- 7. Probes on the first and last slice planes of a tilt-resampled series
// ----------------------

TEST_F(DicomHostile, ProbesOnTheEndSlicePlanesOfATiltedSeriesAreInside) {
    REQUIRE_SHARED_DATA();
    app::StudyRequest request;
    request.dicomFolder = test::sharedData("ct/philips-phantom-tilt");
    const app::Study s = app::loadStudy(request);
    ASSERT_TRUE(std::any_of(s.notices.begin(), s.notices.end(), [](const std::string& n) {
        return n.find("tilt") != std::string::npos;
    }));
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(0, 511);
    int inside = 0, outside = 0;
    for (const std::string& file : {s.volume.study.files.front(), s.volume.study.files.back()}) {
        // The plane as the file's own tags give it, as any other program would compute it.
        DcmFileFormat ff;
        ASSERT_TRUE(ff.loadFile(file.c_str()).good());
        DcmDataset& ds = *ff.getDataset();
        double o[6], sp[2];
        for (unsigned i = 0; i < 6; ++i)
            ds.findAndGetFloat64(DCM_ImageOrientationPatient, o[i], i);
        for (unsigned i = 0; i < 2; ++i)
            ds.findAndGetFloat64(DCM_PixelSpacing, sp[i], i);
        const Vec3 p0 = position(ds), r{o[0], o[1], o[2]}, c{o[3], o[4], o[5]}, n = cross(r, c);
        for (int k = 0; k < 100; ++k) {
            const double i = k < 4 ? (k & 1) * 511.0 : u(rng),
                         j = k < 4 ? (k >> 1) * 511.0 : u(rng);
            const Vec3 p = p0 + r * (i * sp[1]) + c * (j * sp[0]);
            inside += app::probeLps(s.volume, p).has_value();
            outside +=
                app::probeLps(s.volume, p + n * (file == s.volume.study.files.front() ? -1.0 : 1.0))
                    .has_value();
        }
    }
    EXPECT_EQ(inside, 200) << "every point on the first or last slice plane is inside the volume";
    EXPECT_EQ(outside, 0) << "a millimetre beyond them is not";
}

// ---- 8. Secondary Captures of every shared series are valid DICOM
// ---------------------------------

TEST_F(DicomHostile, SecondaryCaptureOfEverySharedSeriesPassesDciodvfy) {
    REQUIRE_SHARED_DATA();
    if (!test::haveDciodvfy())
        GTEST_SKIP() << "dciodvfy (dicom3tools) is not installed";
    const int captured = test::captureEverySharedSeries(
        dir, {"--size", "64x48"},
        [](const std::string& folder, const fs::path& sc, const test::CliResult& r) {
            if (folder.find("totalseg-abdomen-j2k") != std::string::npos) {
                EXPECT_NE(r.err.find("carries no Study Instance UID, so the Secondary Capture "
                                     "was given a new one"),
                          std::string::npos)
                    << r.err;
            }
            DcmFileFormat ff;
            ASSERT_TRUE(ff.loadFile(sc.c_str()).good());
            OFString study;
            ff.getDataset()->findAndGetOFString(DCM_StudyInstanceUID, study);
            EXPECT_FALSE(study.empty()) << folder;
        });
    EXPECT_GE(captured, 20) << "the CT sets, the bundled head and most single-file syntaxes";
}

}  // namespace
}  // namespace clearview
