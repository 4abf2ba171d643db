// The local study store without an archive: imports checked before anything moves, the index
// naming only files that are there, abandoned imports cleared; and the AET@HOST:PORT parser.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "io/data/Error.h"
#include "io/net/DicomArchive.h"
#include "io/net/DicomNode.h"
#include "io/net/StudyStore.h"
#include "support/ImageCompare.h"

namespace cv::test {
namespace {

namespace fs = std::filesystem;

// The Philips phantom's study and series (../shared/data/ct/philips-phantom-5mm).
constexpr const char* kStudy = "1.3.46.670589.33.1.27492712521914879309.27169771283235650014";
constexpr const char* kSeries = "1.3.46.670589.33.1.6002432791750815306.26862469513794233732";

class StudyStoreTest : public ::testing::Test {
  protected:
    fs::path root;
    void SetUp() override {
        root = fs::path(outputDir()) /
               ("store-" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::remove_all(root);
    }
    // The first n image files of a shared series, copied into the import's folder.
    static void stage(const std::string& series, const std::string& staging, int n) {
        for (const auto& f : fs::directory_iterator(sharedData(series))) {
            if (n == 0)
                break;
            if (f.path().filename() == "DIRFILE")
                continue;
            fs::copy_file(f.path(), fs::path(staging) / f.path().filename());
            --n;
        }
    }
};

TEST_F(StudyStoreTest, AnImportIsIndexedAndFound) {
    io::net::StudyStore store(root.string());
    EXPECT_FALSE(store.find(kStudy));
    const std::string staging = store.beginImport();
    stage("ct/philips-phantom-5mm", staging, 3);
    const std::string folder = store.commitImport(staging, kStudy, "");
    EXPECT_EQ(folder, (root / "studies" / kStudy).string());
    EXPECT_FALSE(fs::exists(staging));
    const io::net::StoreCounts c = store.counts();
    EXPECT_EQ(c.patients, 1);
    EXPECT_EQ(c.studies, 1);
    EXPECT_EQ(c.series, 1);
    EXPECT_EQ(c.files, 3);
    EXPECT_TRUE(store.find(kStudy));
    EXPECT_TRUE(store.find(kStudy, kSeries));
    EXPECT_EQ(store.seriesWithNumber(kStudy, 201).value_or(""), kSeries);
    EXPECT_FALSE(store.seriesWithNumber(kStudy, 7));
    for (const std::string& f : store.indexedFiles())
        EXPECT_TRUE(fs::is_regular_file(f)) << f;

    // A file gone behind the store's back: the study is no longer held (it will be fetched).
    fs::remove(store.indexedFiles().front());
    EXPECT_FALSE(store.find(kStudy));
}

TEST_F(StudyStoreTest, OneSeriesIsNotTheWholeStudy) {
    io::net::StudyStore store(root.string());
    const std::string staging = store.beginImport();
    stage("ct/philips-phantom-5mm", staging, 2);
    store.commitImport(staging, kStudy, kSeries);
    EXPECT_TRUE(store.find(kStudy, kSeries));
    EXPECT_FALSE(store.find(kStudy)) << "a series import does not make the study whole";
}

TEST_F(StudyStoreTest, AForeignFileIndexesNothingAndMovesNothing) {
    io::net::StudyStore store(root.string());
    const std::string staging = store.beginImport();
    stage("ct/philips-phantom-5mm", staging, 2);
    stage("ct/ge-head-tilt-gaps", staging, 1);  // another study
    EXPECT_THROW(store.commitImport(staging, kStudy, ""), InputError);
    EXPECT_EQ(store.counts().files, 0);
    EXPECT_FALSE(fs::exists(root / "studies" / kStudy));
    store.abandonImport(staging);
    EXPECT_FALSE(fs::exists(staging));

    const std::string notDicom = store.beginImport();
    std::ofstream(fs::path(notDicom) / "x.dcm") << "not DICOM";
    EXPECT_THROW(store.commitImport(notDicom, kStudy, ""), InputError);
    EXPECT_EQ(store.counts().files, 0);
}

TEST_F(StudyStoreTest, AnAbandonedImportIsClearedOnOpening) {
    fs::create_directories(root / "incoming" / "999999999-1-0");  // no such process
    std::ofstream(root / "incoming" / "999999999-1-0" / "i1.dcm") << "half";
    std::string mine;
    {
        io::net::StudyStore store(root.string());
        EXPECT_FALSE(fs::exists(root / "incoming" / "999999999-1-0"));
        mine = store.beginImport();  // this process's: kept while it runs
    }
    io::net::StudyStore again(root.string());
    EXPECT_TRUE(fs::exists(mine));
}

TEST(DicomNode, ParsesAetHostPortAndRefusesTheRest) {
    const io::net::DicomNode n = io::net::parseDicomNode("ORTHANC@127.0.0.1:4242");
    EXPECT_EQ(n.aet, "ORTHANC");
    EXPECT_EQ(n.host, "127.0.0.1");
    EXPECT_EQ(n.port, 4242);
    EXPECT_EQ(n.label(), "ORTHANC@127.0.0.1:4242");
    for (const char* bad :
         {"127.0.0.1:4242", "ORTHANC@127.0.0.1", "ORTHANC@:4242", "@h:1", "ORTHANC@h:0",
          "ORTHANC@h:70000", "ORTHANC@h:12x", "A_TITLE_LONGER_THAN_16@h:1", "BACK\\SLASH@h:1"})
        EXPECT_THROW(io::net::parseDicomNode(bad), UsageError) << bad;
    EXPECT_THROW(io::net::checkFindKey("Colour", "red"), UsageError);
    EXPECT_THROW(io::net::checkFindKey("StudyDate", "2015"), UsageError);
    EXPECT_THROW(io::net::checkFindKey("StudyDate", "20150101-2015"), UsageError);
    EXPECT_NO_THROW(io::net::checkFindKey("StudyDate", "20150101-20151231"));
    EXPECT_NO_THROW(io::net::checkFindKey("PatientName", "DOE*"));
}

}  // namespace
}  // namespace cv::test
