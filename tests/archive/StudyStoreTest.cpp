// The local study store without an archive: imports checked before anything moves, the index
// naming only files that are there, abandoned imports cleared, folders imported (the user's
// folder unchanged, a cancelled or killed import leaving the index clean); and the AET@HOST:PORT
// parser.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include <gtest/gtest.h>

#include "io/data/Error.h"
#include "io/net/DicomArchive.h"
#include "io/net/DicomNode.h"
#include "io/net/StudyStore.h"
#include "support/Files.h"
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

// Every file under a folder with its size and modification time: what "unchanged" is checked by.
std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> listing(const fs::path& dir) {
    std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> out;
    for (const auto& f : fs::recursive_directory_iterator(dir))
        if (f.is_regular_file())
            out[f.path().string()] = {f.file_size(), f.last_write_time()};
    return out;
}

TEST_F(StudyStoreTest, AFolderIsImportedStudyByStudyAndLeftAsItWas) {
    const fs::path ct = sharedData("ct");
    const auto before = listing(ct);
    io::net::StudyStore store(root.string());
    std::vector<std::pair<int, int>> calls;
    const io::net::ImportResult r = store.importFolder(ct.string(), [&](int done, int expected) {
        calls.emplace_back(done, expected);
        return true;
    });
    EXPECT_EQ(listing(ct), before) << "the user's folder was written to";
    // 28 + 54 + 28 images; the two DIRFILE indexes, the licence and the 20 anonymised
    // TotalSegmentator slices without Study or SOP Instance UIDs (nothing to index them by) not.
    EXPECT_EQ(r.instances, 110);
    EXPECT_EQ(r.skipped, 23);
    ASSERT_EQ(calls.size(), 110u);
    for (std::size_t i = 0; i < calls.size(); ++i)
        EXPECT_EQ(calls[i], std::make_pair(int(i) + 1, 110));
    const io::net::StoreCounts c = store.counts();
    EXPECT_EQ(c.files, 110);
    EXPECT_EQ(c.series, 3);
    EXPECT_EQ(int(r.studyFolders.size()), c.studies);
    EXPECT_EQ(filesUnder(root / "incoming"), 0);

    const std::vector<io::net::StoredStudyEntry> studies = store.studies();
    ASSERT_EQ(int(studies.size()), c.studies);
    bool phantom = false;
    for (const io::net::StoredStudyEntry& e : studies) {
        EXPECT_TRUE(e.whole) << e.studyUid;
        EXPECT_TRUE(store.find(e.studyUid)) << e.studyUid;
        EXPECT_EQ(e.folder, (root / "studies" / e.studyUid).string());
        if (e.studyUid != kStudy)
            continue;
        phantom = true;
        EXPECT_EQ(e.patientId, "PLASTIC");
        EXPECT_EQ(e.studyDate, "20150206");
        for (const io::net::StoredSeries& x : e.series) {
            EXPECT_EQ(filesUnder(x.folder), x.files) << x.folder;
            if (x.seriesUid == kSeries) {
                EXPECT_EQ(x.number.value_or(0), 201);
                EXPECT_EQ(x.files, 28);
                EXPECT_EQ(x.modality, "CT");
            }
        }
    }
    EXPECT_TRUE(phantom) << "the Philips phantom's study is not listed";

    // A file gone from the store: its series is no longer listed, and the study not whole.
    fs::remove(fs::path(store.find(kStudy, kSeries).value()) /
               fs::directory_iterator(*store.find(kStudy, kSeries))->path().filename());
    for (const io::net::StoredStudyEntry& e : store.studies())
        if (e.studyUid == kStudy) {
            EXPECT_FALSE(e.whole);
            for (const io::net::StoredSeries& x : e.series)
                EXPECT_NE(x.seriesUid, kSeries);
        }

    EXPECT_THROW(store.importFolder(sharedData("labels")), InputError) << "no DICOM there";
    EXPECT_THROW(store.importFolder((root / "no-such-folder").string()), InputError);
}

TEST_F(StudyStoreTest, ACancelledImportIndexesNothingOfThatStudy) {
    io::net::StudyStore store(root.string());
    EXPECT_THROW(store.importFolder(sharedData("ct/philips-phantom-5mm"),
                                    [](int done, int) { return done < 5; }),
                 Cancelled);
    EXPECT_EQ(store.counts().files, 0);
    EXPECT_EQ(store.counts().studies, 0);
    EXPECT_TRUE(store.studies().empty());
    EXPECT_EQ(filesUnder(root / "incoming"), 0);
    EXPECT_EQ(filesUnder(root / "studies"), 0);
}

// An import killed (SIGKILL) while it copies: the next store opened clears its folder, the index
// names nothing of it, and the folder imports whole afterwards.
TEST_F(StudyStoreTest, AKilledImportLeavesTheIndexClean) {
    const std::string folder = sharedData("ct/philips-phantom-tilt");
    { io::net::StudyStore create(root.string()); }
    const pid_t child = ::fork();
    if (child == 0) {
        try {
            io::net::StudyStore store(root.string());
            store.importFolder(folder, [](int, int) {
                std::this_thread::sleep_for(std::chrono::milliseconds(30));
                return true;
            });
        } catch (...) {
        }
        ::_exit(0);
    }
    ASSERT_GT(child, 0);
    auto staged = [&] {
        int n = 0;
        std::error_code ec;
        for (const auto& d : fs::directory_iterator(root / "incoming", ec))
            n += filesUnder(d.path());
        return n;
    };
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (staged() < 10 && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    const int copied = staged();
    ::kill(child, SIGKILL);
    int raw = 0;
    ::waitpid(child, &raw, 0);
    ASSERT_TRUE(WIFSIGNALED(raw)) << "the import finished before it could be killed";
    EXPECT_GE(copied, 10);
    EXPECT_GT(filesUnder(root / "incoming"), 0) << "the killed import left no folder";
    {
        io::net::StudyStore store(root.string());  // clears the dead import's folder
        EXPECT_EQ(filesUnder(root / "incoming"), 0);
        EXPECT_EQ(store.counts().files, 0);
        EXPECT_TRUE(store.studies().empty());
        EXPECT_EQ(filesUnder(root / "studies"), 0);
        const io::net::ImportResult r = store.importFolder(folder);
        EXPECT_EQ(r.instances, 54);
        EXPECT_EQ(store.counts().files, 54);
        for (const std::string& f : store.indexedFiles())
            EXPECT_TRUE(fs::is_regular_file(f)) << f;
    }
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
