// clearview-render against a real archive: Debian's Orthanc (tests/support/Orthanc.h), started
// here on free loopback ports with a configuration written at test time (its own storage, index
// and AE title; our AE title listed with the C-MOVE port; the DICOMweb plugin), the shared
// 28-slice Philips series uploaded through its REST API.
// Finding, retrieving over C-GET and C-MOVE (the volume as --dicom on the folder gives it),
// the local study store (nothing fetched twice, nothing half-stored, a killed import), sending
// the Secondary Capture back into the study, and the failures: a stopped node, a node that does
// not answer, a wrong AE title, a retrieve cut off part-way; the library's progress and cancel.
// Orthanc is stopped at the end, and dies with this process if it dies first.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "core/Process.h"
#include "io/net/DicomArchive.h"
#include "io/net/DicomWebArchive.h"
#include "io/net/StudyStore.h"
#include "support/Files.h"
#include "support/HostileServer.h"
#include "support/ImageCompare.h"
#include "support/Orthanc.h"
#include "support/RunCli.h"

namespace clearview::test {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// A child process of clearview-render, stderr to a file, for the tests that interrupt one.
struct Running {
    pid_t pid = -1;
    fs::path err;
    std::optional<ChildEnd> end;  // once it has ended (a child is waited for once)
    // Waits up to `seconds`; returns the exit status (128 + signal), or -1 if still running.
    int wait(double seconds) {
        if (!end)
            end = waitProcessFor(pid, std::chrono::milliseconds(std::int64_t(seconds * 1000)));
        return end ? end->status() : -1;
    }
};

Running spawnCli(const std::vector<std::string>& args, const fs::path& err) {
    std::vector<std::string> all = {CLEARVIEW_RENDER_EXE};
    all.insert(all.end(), args.begin(), args.end());
    Running r;
    r.err = err;
    r.pid = startProcess(all, {.err = ChildStream::file(err.string())});
    return r;
}

// Files written so far by imports under way in a store.
int incomingFiles(const fs::path& store) {
    int n = 0;
    std::error_code ec;
    for (const auto& d : fs::directory_iterator(store / "incoming", ec))
        for (const auto& f : fs::directory_iterator(d.path(), ec))
            n += f.is_regular_file() ? 1 : 0;
    return n;
}

double stderrSeconds(const std::string& err) {  // "... over C-GET in 1.23 s ..."
    std::smatch m;
    return std::regex_search(err, m, std::regex(R"( in ([0-9.]+) s )")) ? std::stod(m[1]) : -1;
}

class ArchiveTest : public ::testing::Test {
  protected:
    static inline fs::path dir;
    static inline std::unique_ptr<Orthanc> archive;
    static inline std::string studyUid, seriesUid, orthancStudy, startProblem;
    static inline json folderInfo;
    static inline double folderSeconds = 0;
    static inline int storeCount = 0;

    static std::string series() { return sharedData("ct/philips-phantom-5mm"); }

    static void SetUpTestSuite() {
        if (!haveSharedData())
            return;  // every test skips (SetUp)
        dir = fs::temp_directory_path() / ("cv-archive-" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
        archive = std::make_unique<Orthanc>((dir / "orthanc").string());
        if (!archive->skipReason().empty() || !archive->problem().empty())
            return;
        for (const auto& f : fs::directory_iterator(series())) {
            const std::string bytes = slurp(f.path());
            if (bytes.size() < 132 || bytes.compare(128, 4, "DICM") != 0 ||
                bytes.substr(0, 512).find("1.2.840.10008.1.3.10") != std::string::npos)
                continue;  // not an image: the folder's DIRFILE index (a DICOMDIR)
            try {
                orthancStudy = archive->upload(f.path());
            } catch (const std::exception& e) {
                startProblem = e.what();
                return;
            }
        }
        const CliResult info = runCli({"--dicom", series(), "--info"});
        folderSeconds = info.seconds;
        if (info.status != 0) {
            startProblem = "--info on the folder failed: " + info.err;
            return;
        }
        folderInfo = json::parse(info.out);
        studyUid = folderInfo["study_uid"];
        seriesUid = folderInfo["series_uid"];
    }

    static void TearDownTestSuite() {
        archive.reset();  // stops Orthanc
        if (!dir.empty())
            fs::remove_all(dir);
    }

    void SetUp() override {
        REQUIRE_SHARED_DATA();
        if (!archive->skipReason().empty())
            GTEST_SKIP() << archive->skipReason();
        ASSERT_TRUE(archive->problem().empty()) << archive->problem();
        ASSERT_TRUE(startProblem.empty()) << startProblem;
        ASSERT_TRUE(archive->running());
    }

    static std::string pacs() { return archive->dicomNode(); }
    static fs::path newStore() { return dir / ("store-" + std::to_string(storeCount++)); }

    // How many instances the archive holds of the study.
    static std::size_t archiveInstances() { return archive->instancesOfStudy(studyUid); }

    // --study from the archive the arguments name, --dicom-sc NAME.dcm --send: the capture's SOP
    // Instance UID, once Orthanc holds it in the source study.
    static std::string sendCapture(const std::vector<std::string>& archiveArgs,
                                   const std::string& name) {
        std::vector<std::string> args = archiveArgs;
        args.insert(args.end(), {"--store", newStore().string(), "--study", studyUid, "--out",
                                 (dir / (name + ".png")).string(), "--dicom-sc",
                                 (dir / (name + ".dcm")).string(), "--send", "--size", "160x120"});
        const CliResult r = runCli(args);
        EXPECT_EQ(r.status, 0) << r.err;
        return sentIntoSourceStudy(r.err);
    }

    // The SOP Instance UID of "sent UID" on a run's stderr, once Orthanc holds it in the source
    // study.
    static std::string sentIntoSourceStudy(const std::string& err) {
        std::smatch m;
        if (!std::regex_search(err, m, std::regex(R"(sent ([0-9.]+))"))) {
            ADD_FAILURE() << "no \"sent UID\": " << err;
            return {};
        }
        std::string sop = m[1];
        const HttpReply found =
            http(archive->httpPort(), "POST", "/tools/find",
                 json{{"Level", "Instance"}, {"Query", {{"SOPInstanceUID", sop}}}}.dump());
        EXPECT_EQ(found.status, 200) << found.body;
        const json ids = json::parse(found.body, nullptr, false);
        if (!ids.is_array() || ids.size() != 1) {
            ADD_FAILURE() << "the archive does not hold " << sop;
            return sop;
        }
        const HttpReply parent =
            http(archive->httpPort(), "GET", "/instances/" + ids[0].get<std::string>() + "/study");
        EXPECT_EQ(json::parse(parent.body)["ID"], orthancStudy) << "not in the source study";
        return sop;
    }

    // --find, and --study into `store`, of an archive that fails (--timeout 3): exit 3 within
    // `seconds`, the message naming `name` and saying `what`.
    static void expectBothFail(const std::vector<std::string>& archiveArgs, const std::string& name,
                               const std::string& what, const fs::path& store, double seconds) {
        for (const std::vector<std::string>& args :
             {std::vector<std::string>{"--find", "PatientID=PLASTIC"},
              std::vector<std::string>{"--study", studyUid, "--store", store.string(), "--info"}}) {
            std::vector<std::string> all = archiveArgs;
            all.insert(all.end(), {"--timeout", "3"});
            all.insert(all.end(), args.begin(), args.end());
            const CliResult r = runCli(all);
            EXPECT_EQ(r.status, 3) << args[0] << ": " << r.err;
            EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
            EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
            EXPECT_LT(r.seconds, seconds);
        }
    }

    static void expectSameGeometry(const json& info) {
        for (const char* key :
             {"dims", "spacing", "origin", "direction", "slices", "series_uid", "study_uid"})
            EXPECT_EQ(info[key], folderInfo[key]) << key;
    }
};

TEST_F(ArchiveTest, FindListsTheStudyWithItsSeries) {
    const CliResult r = runCli({"--pacs", pacs(), "--find", "PatientID=PLASTIC"});
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = json::parse(r.out);
    ASSERT_EQ(j["studies"].size(), 1u) << r.out;
    const json& s = j["studies"][0];
    EXPECT_EQ(s["study_uid"], studyUid);
    EXPECT_EQ(s["patient_id"], "PLASTIC");
    EXPECT_EQ(s["study_date"], "20150206");
    EXPECT_EQ(s["modalities"], json::array({"CT"}));
    for (const char* key : {"patient_name", "accession", "description"})
        EXPECT_TRUE(s[key].is_string()) << key;
    bool found = false;
    for (const json& x : s["series"])
        if (x["series_uid"] == seriesUid) {
            found = true;
            EXPECT_EQ(x["number"], 201);
            EXPECT_EQ(x["modality"], "CT");
            EXPECT_EQ(x["description"], "STD BRAIN 5MM");
            EXPECT_EQ(x["instances"], 28);
        }
    EXPECT_TRUE(found) << r.out;

    // Wildcards, date ranges and keys that match nothing.
    const std::vector<std::string> matching = {"PatientName=HE*", "StudyDate=20150101-20151231",
                                               "StudyInstanceUID=" + studyUid,
                                               "ModalitiesInStudy=CT"};
    for (const std::string& key : matching) {
        const CliResult w = runCli({"--pacs", pacs(), "--find", key});
        ASSERT_EQ(w.status, 0) << key << ": " << w.err;
        EXPECT_EQ(json::parse(w.out)["studies"].size(), 1u) << key;
    }
    for (const char* key : {"PatientID=NOBODY", "StudyDate=19990101"}) {
        const CliResult w = runCli({"--pacs", pacs(), "--find", key});
        ASSERT_EQ(w.status, 0) << key << ": " << w.err;
        EXPECT_EQ(json::parse(w.out)["studies"].size(), 0u) << key;
    }
    const CliResult bad = runCli({"--pacs", pacs(), "--find", "Colour=red"});
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.err.find("PatientID"), std::string::npos) << bad.err;
}

TEST_F(ArchiveTest, RetrievesOverCGetAndCMoveAsTheFolderReads) {
    const fs::path getStore = newStore(), moveStore = newStore();
    const CliResult get =
        runCli({"--pacs", pacs(), "--store", getStore.string(), "--study", studyUid, "--info"});
    ASSERT_EQ(get.status, 0) << get.err;
    EXPECT_NE(get.err.find("over C-GET"), std::string::npos) << get.err;
    expectSameGeometry(json::parse(get.out));

    const CliResult move =
        runCli({"--pacs", pacs(), "--store", moveStore.string(), "--study", studyUid, "--move-port",
                std::to_string(archive->movePort()), "--info"});
    ASSERT_EQ(move.status, 0) << move.err;
    EXPECT_NE(move.err.find("over C-MOVE"), std::string::npos) << move.err;
    expectSameGeometry(json::parse(move.out));

    for (const fs::path& store : {getStore, moveStore}) {
        io::net::StudyStore s(store.string());
        const io::net::StoreCounts c = s.counts();
        EXPECT_EQ(c.patients, 1);
        EXPECT_EQ(c.studies, 1);
        EXPECT_GE(c.series, 1);
        EXPECT_EQ(std::size_t(c.files), archiveInstances());
        for (const std::string& f : s.indexedFiles())
            EXPECT_TRUE(fs::is_regular_file(f)) << f;
        EXPECT_EQ(filesUnder(store / "incoming"), 0);
    }

    // What the store holds is not fetched again: the archive is not even asked (a node that is
    // not there).
    const CliResult again = runCli({"--pacs", "NOBODY@127.0.0.1:" + std::to_string(freePort()),
                                    "--store", getStore.string(), "--study", studyUid, "--info"});
    ASSERT_EQ(again.status, 0) << again.err;
    EXPECT_NE(again.err.find("nothing fetched"), std::string::npos) << again.err;
    expectSameGeometry(json::parse(again.out));

    // The figures printed (docs/TESTING.md, Benchmarks): the retrieve itself, and each run's wall
    // time.
    std::printf(
        "retrieve of 28 slices (15 MB) on loopback: C-GET %.2f s (run %.2f s), C-MOVE "
        "%.2f s (run %.2f s); --info on the folder %.2f s, from the store %.2f s\n",
        stderrSeconds(get.err), get.seconds, stderrSeconds(move.err), move.seconds, folderSeconds,
        again.seconds);
    RecordProperty("cget_s", std::to_string(stderrSeconds(get.err)));
    RecordProperty("cmove_s", std::to_string(stderrSeconds(move.err)));
    RecordProperty("folder_info_s", std::to_string(folderSeconds));
}

TEST_F(ArchiveTest, OneSeriesByNumberThenTheWholeStudy) {
    const fs::path store = newStore();
    const CliResult one = runCli({"--pacs", pacs(), "--store", store.string(), "--study", studyUid,
                                  "--series", "201", "--info"});
    ASSERT_EQ(one.status, 0) << one.err;
    EXPECT_NE(one.err.find("instances of series " + seriesUid), std::string::npos) << one.err;
    expectSameGeometry(json::parse(one.out));
    const CliResult held = runCli({"--pacs", pacs(), "--store", store.string(), "--study", studyUid,
                                   "--series", seriesUid, "--info"});
    ASSERT_EQ(held.status, 0) << held.err;
    EXPECT_NE(held.err.find("nothing fetched"), std::string::npos) << held.err;
    const CliResult missing =
        runCli({"--pacs", pacs(), "--store", store.string(), "--study", studyUid, "--series", "7"});
    EXPECT_EQ(missing.status, 3);
    EXPECT_NE(missing.err.find("has no series 7"), std::string::npos) << missing.err;
}

TEST_F(ArchiveTest, SendPutsTheCaptureIntoTheStudy) {
    sendCapture({"--pacs", pacs()}, "send");
    const HttpReply study = http(archive->httpPort(), "GET", "/studies/" + orthancStudy);
    EXPECT_GE(json::parse(study.body)["Series"].size(), 2u) << "no new series in the study";

    // --send without an archive to send to is bad usage.
    const CliResult noPacs = runCli({"--dicom", series(), "--out", (dir / "x.png").string(),
                                     "--dicom-sc", (dir / "x.dcm").string(), "--send"});
    EXPECT_EQ(noPacs.status, 2) << noPacs.err;
}

// --segment-add and --export-seg with --send (docs/CLI.md, "Making segments"): the DICOM
// Segmentation goes into the source study, over C-STORE and STOW-RS alike.
TEST_F(ArchiveTest, SendPutsTheSegmentationIntoTheStudy) {
    for (const std::vector<std::string>& to :
         {std::vector<std::string>{"--pacs", pacs()},
          std::vector<std::string>{"--dicomweb", archive->dicomWebUrl()}}) {
        std::vector<std::string> args = to;
        const std::string seg = (dir / ("bone-" + std::to_string(storeCount++) + ".dcm")).string();
        args.insert(args.end(),
                    {"--dicom", series(), "--segment-add",
                     "bone:threshold=300..3000:islands=largest", "--export-seg", seg, "--send"});
        const CliResult r = runCli(args);
        ASSERT_EQ(r.status, 0) << r.err;
        EXPECT_FALSE(sentIntoSourceStudy(r.err).empty()) << to[0];
    }
}

TEST_F(ArchiveTest, AStoppedNodeFailsWithinTheTimeout) {
    const std::string node = "CVTESTPACS@127.0.0.1:" + std::to_string(freePort());
    const fs::path store = newStore();
    expectBothFail({"--pacs", node}, node, "not listening", store, 4.0);
    EXPECT_EQ(filesUnder(store), 1) << "only the empty index";  // index.sqlite

    // A node that accepts the connection and never answers: the timeout, then the message.
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ASSERT_EQ(::listen(s, 4), 0);
    socklen_t len = sizeof a;
    ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
    const std::string silent = "SILENT@127.0.0.1:" + std::to_string(ntohs(a.sin_port));
    const CliResult r = runCli({"--pacs", silent, "--timeout", "3", "--find", "PatientID=X"});
    ::close(s);
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find(silent), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("stopped answering"), std::string::npos) << r.err;
    EXPECT_GE(r.seconds, 2.5);
    EXPECT_LT(r.seconds, 5.0);
}

TEST_F(ArchiveTest, AWrongAeTitleIsRefused) {
    const std::string node = "NOTTHEPACS@127.0.0.1:" + std::to_string(archive->dicomPort());
    const CliResult r = runCli({"--pacs", node, "--timeout", "3", "--find", "PatientID=PLASTIC"});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find(node), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("refused the association"), std::string::npos) << r.err;
    const CliResult usage = runCli({"--pacs", "127.0.0.1:104", "--find", "PatientID=X"});
    EXPECT_EQ(usage.status, 2) << usage.err;
}

// The archive stops mid-message (a proxy passes half of one of its PDUs, then nothing): the
// search, the retrieve and the echo end within the timeout and 2 s, "stopped answering", and
// nothing is stored.
TEST_F(ArchiveTest, AnArchiveStallingMidMessageEndsWithinTheTimeout) {
    struct Case {
        const char* name;
        int pdu;  // the archive's P-DATA-TF cut in half
        std::vector<std::string> args;
    };
    const fs::path store = newStore();
    const std::vector<Case> cases = {
        {"C-FIND", 1, {"--find", "PatientID=PLASTIC"}},
        {"C-GET", 8, {"--study", studyUid, "--store", store.string()}}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const StallingDimseProxy proxy(archive->dicomPort(), c.pdu);
        const std::string node = archive->aet() + "@127.0.0.1:" + std::to_string(proxy.port());
        std::vector<std::string> args = {"--pacs", node, "--timeout", "3"};
        args.insert(args.end(), c.args.begin(), c.args.end());
        const CliResult r = runCli(args);
        EXPECT_EQ(r.status, 3) << r.err;
        EXPECT_EQ(proxy.stalls(), 1) << r.err;
        EXPECT_NE(r.err.find(node), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("stopped answering"), std::string::npos) << r.err;
        EXPECT_LT(r.seconds, 3 + 2.0) << r.err;
        std::printf("%s stalled mid-PDU: %.2f s: %s", c.name, r.seconds, r.err.c_str());
    }
    io::net::StudyStore s(store.string());
    EXPECT_EQ(s.counts().files, 0);
    EXPECT_EQ(filesUnder(store / "incoming"), 0);
    EXPECT_EQ(filesUnder(store / "studies"), 0);
}

// A C-MOVE to an AE title the archive does not know: exit 3, saying what to configure there.
TEST_F(ArchiveTest, ACMoveToAnUnknownAeTitleSaysWhatToConfigure) {
    const fs::path store = newStore();
    const CliResult r =
        runCli({"--pacs", pacs(), "--aet", "UNKNOWNAE", "--move-port", std::to_string(freePort()),
                "--store", store.string(), "--study", studyUid, "--timeout", "3"});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find(pacs()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("does the archive know our AE title UNKNOWNAE as a C-MOVE destination"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("sent "), std::string::npos) << r.err;
    std::printf("%s", r.err.c_str());
    io::net::StudyStore s(store.string());
    EXPECT_EQ(s.counts().files, 0);
}

// Progress of a retrieve through the library (as the window's Archive dialog uses it): each
// instance written is told, with the count the archive announces; returning false stops the
// retrieve with Cancelled, the archive still answering afterwards.
TEST_F(ArchiveTest, ProgressIsToldOfEachInstanceAndCancelStops) {
    for (const bool move : {false, true}) {
        SCOPED_TRACE(move ? "C-MOVE" : "C-GET");
        io::net::AssociationSettings settings;
        settings.timeoutSeconds = 10;
        settings.movePort = move ? archive->movePort() : 0;
        const io::net::DicomArchive node(io::net::parseDicomNode(pacs()), settings);
        const int total = int(archiveInstances());
        const fs::path all = dir / (move ? "progress-move" : "progress-get");
        fs::create_directories(all);
        std::vector<std::pair<int, int>> calls;
        const io::net::Retrieved r = node.retrieve(studyUid, "", all.string(), [&](int d, int e) {
            calls.emplace_back(d, e);
            return true;
        });
        EXPECT_EQ(int(r.files.size()), total);
        ASSERT_FALSE(calls.empty());
        EXPECT_EQ(calls.back().first, total);
        EXPECT_EQ(calls.back().second, total);
        for (std::size_t i = 1; i < calls.size(); ++i) {
            EXPECT_GE(calls[i].first, calls[i - 1].first);
            EXPECT_TRUE(calls[i].second == 0 || calls[i].second == total) << calls[i].second;
        }
        if (!move) {  // C-GET: once an instance, on the association that brings it
            EXPECT_EQ(int(calls.size()), total);
        }

        const fs::path some = dir / (move ? "cancel-move" : "cancel-get");
        fs::create_directories(some);
        int told = 0;
        const auto start = Clock::now();
        EXPECT_THROW(node.retrieve(studyUid, "", some.string(),
                                   [&](int done, int) {
                                       ++told;
                                       return done < 3;
                                   }),
                     Cancelled);
        const double cancelled = std::chrono::duration<double>(Clock::now() - start).count();
        EXPECT_LT(cancelled, 5.0);
        std::printf("%s cancelled after 3 of %d instances: %d files, %.2f s\n",
                    move ? "C-MOVE" : "C-GET", total, filesUnder(some), cancelled);
        EXPECT_GE(told, 1);
        EXPECT_LT(filesUnder(some), total) << "the cancel did not stop the retrieve";
        EXPECT_NO_THROW(node.echo()) << "the archive does not answer after the cancel";
    }
}

// A retrieve the archive stops answering part-way (Orthanc stopped once instances arrive): exit 3
// within the timeout, and nothing of it in the store.
TEST_F(ArchiveTest, ARetrieveCutOffPartWayKeepsNothing) {
    for (const bool move : {false, true}) {
        SCOPED_TRACE(move ? "C-MOVE" : "C-GET");
        bool cut = false;
        for (int attempt = 0; attempt < 3 && !cut; ++attempt) {
            const fs::path store = newStore();
            std::vector<std::string> args = {"--pacs",  pacs(),   "--store",   store.string(),
                                             "--study", studyUid, "--timeout", "3"};
            if (move)
                args.insert(args.end(), {"--move-port", std::to_string(archive->movePort())});
            Running r = spawnCli(args, dir / "cut.err");
            const auto until = Clock::now() + std::chrono::seconds(20);
            while (incomingFiles(store) < 2 && r.wait(0) < 0 && Clock::now() < until)
                std::this_thread::sleep_for(std::chrono::microseconds(500));
            const bool stopped = incomingFiles(store) >= 2;
            if (stopped)
                archive->pause();
            const auto stopTime = Clock::now();
            const int status = r.wait(15);
            const double waited = std::chrono::duration<double>(Clock::now() - stopTime).count();
            archive->resume();
            const std::string err = slurp(r.err);
            if (status == 0)
                continue;  // every instance arrived before the stop: try again
            ASSERT_TRUE(stopped) << err;
            cut = true;
            EXPECT_EQ(status, 3) << err;
            EXPECT_NE(err.find(pacs()), std::string::npos) << err;
            EXPECT_NE(err.find("stopped answering"), std::string::npos) << err;
            EXPECT_NE(err.find("none was kept"), std::string::npos) << err;
            // The timeout, and for C-MOVE our storage SCP's own wait for the stopped archive.
            EXPECT_LT(waited, move ? 6.5 : 5.0);
            io::net::StudyStore s(store.string());
            EXPECT_EQ(s.counts().files, 0);
            EXPECT_EQ(s.counts().studies, 0);
            EXPECT_FALSE(s.find(studyUid));
            EXPECT_EQ(filesUnder(store / "incoming"), 0);
            EXPECT_EQ(filesUnder(store / "studies"), 0);
        }
        EXPECT_TRUE(cut) << "every retrieve finished before Orthanc could be stopped";
    }
    // Orthanc answers again afterwards.
    const CliResult find = runCli({"--pacs", pacs(), "--find", "PatientID=PLASTIC"});
    EXPECT_EQ(find.status, 0) << find.err;
}

// An import killed (SIGKILL) while the files arrive: the index names only files that are there,
// the next run clears the abandoned import and retrieves the study whole.
TEST_F(ArchiveTest, AKilledImportLeavesTheStoreConsistent) {
    bool killed = false;
    for (int attempt = 0; attempt < 3 && !killed; ++attempt) {
        const fs::path store = newStore();
        Running r = spawnCli({"--pacs", pacs(), "--store", store.string(), "--study", studyUid},
                             dir / "kill.err");
        const auto until = Clock::now() + std::chrono::seconds(20);
        while (incomingFiles(store) < 5 && r.wait(0) < 0 && Clock::now() < until)
            std::this_thread::sleep_for(std::chrono::microseconds(500));
        ::kill(r.pid, SIGKILL);
        const int status = r.wait(10);
        if (status != 128 + SIGKILL)
            continue;  // it had finished already: try again
        killed = true;
        EXPECT_GT(incomingFiles(store), 0) << "the kill came before any file arrived";
        {
            io::net::StudyStore s(store.string());  // clears the dead import's folder
            EXPECT_EQ(filesUnder(store / "incoming"), 0);
            for (const std::string& f : s.indexedFiles())
                EXPECT_TRUE(fs::is_regular_file(f)) << f;
            EXPECT_FALSE(s.find(studyUid));
        }
        const CliResult again =
            runCli({"--pacs", pacs(), "--store", store.string(), "--study", studyUid, "--info"});
        ASSERT_EQ(again.status, 0) << again.err;
        const std::size_t instances = archiveInstances();  // 29 once the SC was sent
        EXPECT_NE(again.err.find("retrieved " + std::to_string(instances) + " instances"),
                  std::string::npos)
            << again.err;
        expectSameGeometry(json::parse(again.out));
        io::net::StudyStore s(store.string());
        EXPECT_EQ(std::size_t(s.counts().files), instances);
        EXPECT_TRUE(s.find(studyUid));
    }
    EXPECT_TRUE(killed) << "every import finished before it could be killed";
}

// --- DICOMweb: the same archive through its DICOMweb plugin ------------------------------------

// A listening socket on loopback; closed when it goes.
struct Listener {
    int fd = -1, port = 0;
    Listener() {
        fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t len = sizeof a;
        if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && ::listen(fd, 8) == 0 &&
            ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
            port = ntohs(a.sin_port);
    }
    ~Listener() { ::close(fd); }
    Listener(const Listener&) = delete;
    Listener& operator=(const Listener&) = delete;
};

// A tiny loopback HTTP proxy in front of Orthanc that passes each answer's first `limit` bytes,
// then cuts the connection (or, `stall`, sends nothing more and keeps it open): a WADO-RS answer
// that stops part-way. Answers shorter than the limit (QIDO-RS) pass whole.
class CuttingProxy : public LoopbackPeer {
  public:
    CuttingProxy(int target, std::size_t limit, bool stall)
        : target_(target), limit_(limit), stall_(stall) {
        start([this](int client) {
            serve(client);
            return true;
        });
    }
    ~CuttingProxy() { stop(); }
    int cuts() const { return cuts_; }
    std::string url() const { return "http://127.0.0.1:" + std::to_string(port()) + "/dicom-web"; }

  private:
    void serve(int client) {
        std::size_t passed = 0;
        relay(client, target_, [&](const char* bytes, std::size_t n) {
            const std::size_t pass = std::min(n, limit_ - passed);
            if (::send(client, bytes, pass, MSG_NOSIGNAL) != ssize_t(pass))
                return Relay::Close;
            passed += pass;
            if (passed < limit_)
                return Relay::Go;
            ++cuts_;
            return stall_ ? Relay::Stall
                          : Relay::Close;  // Stall: nothing more, the connection open
        });
    }

    int target_;
    std::size_t limit_;
    bool stall_;
    std::atomic<int> cuts_{0};
};

// A loopback HTTP server that answers every request (read whole) with the same reply.
struct CannedServer : HostileServer {
    explicit CannedServer(const std::string& reply)
        : HostileServer([reply](const HttpRequest&, Responder& out) { out.send(reply); }) {}
};

std::string dicomJsonReply(int status, const std::string& reason, const std::string& body) {
    return "HTTP/1.1 " + std::to_string(status) + " " + reason +
           "\r\nContent-Type: application/dicom+json\r\nContent-Length: " +
           std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
}

TEST_F(ArchiveTest, DicomWebFindsWhatCFindFinds) {
    const std::string web = archive->dicomWebUrl();
    const CliResult w = runCli({"--dicomweb", web, "--find", "PatientID=PLASTIC"});
    ASSERT_EQ(w.status, 0) << w.err;
    const CliResult d = runCli({"--pacs", pacs(), "--find", "PatientID=PLASTIC"});
    ASSERT_EQ(d.status, 0) << d.err;
    const json j = json::parse(w.out);
    EXPECT_EQ(j, json::parse(d.out)) << "QIDO-RS:\n" << w.out << "\nC-FIND:\n" << d.out;
    ASSERT_EQ(j["studies"].size(), 1u) << w.out;
    EXPECT_EQ(j["studies"][0]["study_uid"], studyUid);
    EXPECT_EQ(j["studies"][0]["patient_id"], "PLASTIC");
    bool found = false;
    for (const json& x : j["studies"][0]["series"])
        if (x["series_uid"] == seriesUid) {
            found = true;
            EXPECT_EQ(x["number"], 201);
            EXPECT_EQ(x["instances"], 28);
            EXPECT_EQ(x["description"], "STD BRAIN 5MM");
        }
    EXPECT_TRUE(found) << w.out;
    for (const std::string& key :
         {std::string("PatientName=HE*"), std::string("StudyDate=20150101-20151231"),
          "StudyInstanceUID=" + studyUid, std::string("ModalitiesInStudy=CT")}) {
        const CliResult r = runCli({"--dicomweb", web, "--find", key});
        ASSERT_EQ(r.status, 0) << key << ": " << r.err;
        EXPECT_EQ(json::parse(r.out)["studies"].size(), 1u) << key;
    }
    for (const char* key : {"PatientID=NOBODY", "StudyDate=19990101", "PatientName=XY*"}) {
        const CliResult r = runCli({"--dicomweb", web, "--find", key});
        ASSERT_EQ(r.status, 0) << key << ": " << r.err;
        EXPECT_EQ(json::parse(r.out)["studies"].size(), 0u) << key;
    }
    EXPECT_NO_THROW(io::net::DicomWebArchive(web).echo());
}

TEST_F(ArchiveTest, DicomWebRetrievesAsTheFolderReads) {
    const std::string web = archive->dicomWebUrl();
    const fs::path store = newStore();
    const CliResult r =
        runCli({"--dicomweb", web, "--store", store.string(), "--study", studyUid, "--info"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("from " + web + " over WADO-RS"), std::string::npos) << r.err;
    expectSameGeometry(json::parse(r.out));
    {
        io::net::StudyStore s(store.string());
        EXPECT_EQ(std::size_t(s.counts().files), archiveInstances());
        EXPECT_EQ(s.counts().studies, 1);
        for (const std::string& f : s.indexedFiles())
            EXPECT_TRUE(fs::is_regular_file(f)) << f;
        EXPECT_EQ(filesUnder(store / "incoming"), 0);
    }
    // Held: not fetched again, the service not even asked (a URL where nothing listens).
    const CliResult again =
        runCli({"--dicomweb", "http://127.0.0.1:" + std::to_string(freePort()) + "/dicom-web",
                "--store", store.string(), "--study", studyUid, "--info"});
    ASSERT_EQ(again.status, 0) << again.err;
    EXPECT_NE(again.err.find("nothing fetched"), std::string::npos) << again.err;
    expectSameGeometry(json::parse(again.out));

    // One series by its number.
    const fs::path one = newStore();
    const CliResult series = runCli({"--dicomweb", web, "--store", one.string(), "--study",
                                     studyUid, "--series", "201", "--info"});
    ASSERT_EQ(series.status, 0) << series.err;
    EXPECT_NE(series.err.find("28 instances of series " + seriesUid), std::string::npos)
        << series.err;
    expectSameGeometry(json::parse(series.out));
    const CliResult missing =
        runCli({"--dicomweb", web, "--store", one.string(), "--study", studyUid, "--series", "7"});
    EXPECT_EQ(missing.status, 3);
    EXPECT_NE(missing.err.find("has no series 7"), std::string::npos) << missing.err;
    const CliResult noStudy =
        runCli({"--dicomweb", web, "--store", newStore().string(), "--study", "1.2.3.4"});
    EXPECT_EQ(noStudy.status, 3);
    EXPECT_NE(noStudy.err.find("holds no study 1.2.3.4"), std::string::npos) << noStudy.err;
    std::printf("retrieve of 28 slices over WADO-RS on loopback: %.2f s (run %.2f s)\n",
                stderrSeconds(r.err), r.seconds);
    RecordProperty("wado_rs_s", std::to_string(stderrSeconds(r.err)));
}

TEST_F(ArchiveTest, DicomWebSendStoresTheCaptureInTheStudy) {
    const std::string sop = sendCapture({"--dicomweb", archive->dicomWebUrl()}, "web-send");
    ASSERT_FALSE(sop.empty());
    const fs::path sc = dir / "web-send.dcm";
    // Sending the same file again is no failure (the archive keeps one copy).
    EXPECT_EQ(io::net::DicomWebArchive(archive->dicomWebUrl()).store(sc.string()), sop);
}

TEST_F(ArchiveTest, DicomWebFailuresNameTheUrlWithinTheTimeout) {
    const fs::path store = newStore();
    // Nothing listening.
    const std::string stopped = "http://127.0.0.1:" + std::to_string(freePort()) + "/dicom-web";
    expectBothFail({"--dicomweb", stopped}, stopped, "not listening", store, 4.0);
    EXPECT_EQ(filesUnder(store), 1) << "only the empty index";
    // A wrong URL: Orthanc answers 404.
    const std::string wrong = "http://127.0.0.1:" + std::to_string(archive->httpPort()) + "/dicom";
    expectBothFail({"--dicomweb", wrong}, wrong, "404 Not Found", store, 4.0);
    EXPECT_THROW(io::net::DicomWebArchive(wrong).echo(), InputError);
    // A service that takes the connection and never answers.
    {
        const Listener silent;
        const std::string url = "http://127.0.0.1:" + std::to_string(silent.port) + "/dicom-web";
        const CliResult r = runCli({"--dicomweb", url, "--timeout", "3", "--find", "PatientID=X"});
        EXPECT_EQ(r.status, 3) << r.err;
        EXPECT_NE(r.err.find(url), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("stopped answering"), std::string::npos) << r.err;
        EXPECT_GE(r.seconds, 2.5);
        EXPECT_LT(r.seconds, 5.0);
    }
    EXPECT_EQ(filesUnder(store), 1) << "only the empty index";
    // Bad usage.
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"--dicomweb", "ftp://host/dicom-web", "--find", "PatientID=X"},
          std::vector<std::string>{"--dicomweb", "http://:80/x", "--find", "PatientID=X"},
          std::vector<std::string>{"--dicomweb", "http://h:99999/x", "--find", "PatientID=X"},
          std::vector<std::string>{"--dicomweb", archive->dicomWebUrl(), "--pacs", pacs(), "--find",
                                   "PatientID=X"},
          std::vector<std::string>{"--dicomweb", archive->dicomWebUrl(), "--move-port", "4000",
                                   "--study", studyUid}}) {
        const CliResult r = runCli(args);
        EXPECT_EQ(r.status, 2) << args[1] << ": " << r.err;
    }
}

// A WADO-RS answer cut off part-way (the proxy closes the connection after 3 MB of the 15) or
// that stops (the proxy sends nothing more): exit 3 naming the URL, nothing in the store.
TEST_F(ArchiveTest, DicomWebRetrieveCutOffPartWayKeepsNothing) {
    for (const bool stall : {false, true}) {
        SCOPED_TRACE(stall ? "stalled" : "cut");
        const CuttingProxy proxy(archive->httpPort(), std::size_t(3) << 20, stall);
        const std::string url = proxy.url();
        const fs::path store = newStore();
        const CliResult r = runCli(
            {"--dicomweb", url, "--store", store.string(), "--study", studyUid, "--timeout", "3"});
        EXPECT_EQ(r.status, 3) << r.err;
        EXPECT_EQ(proxy.cuts(), 1);
        EXPECT_NE(r.err.find(url), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(stall ? "stopped answering" : "ended part-way"), std::string::npos)
            << r.err;
        EXPECT_NE(r.err.find("none was kept"), std::string::npos) << r.err;
        EXPECT_LT(r.seconds, 6.0);
        std::printf("%s", r.err.c_str());  // the message, for the log
        io::net::StudyStore s(store.string());
        EXPECT_EQ(s.counts().files, 0);
        EXPECT_EQ(s.counts().studies, 0);
        EXPECT_FALSE(s.find(studyUid));
        EXPECT_EQ(filesUnder(store / "incoming"), 0);
        EXPECT_EQ(filesUnder(store / "studies"), 0);
    }
}

// A WADO-RS retrieve killed (SIGKILL) part-way (held there by a proxy that stops passing the
// answer after 3 MB): the next store opened clears its folder, the index names nothing of it, and
// the study is retrieved whole afterwards.
TEST_F(ArchiveTest, DicomWebKilledRetrieveLeavesTheStoreConsistent) {
    const fs::path store = newStore();
    {
        const CuttingProxy proxy(archive->httpPort(), std::size_t(3) << 20, true);
        Running r = spawnCli({"--dicomweb", proxy.url(), "--store", store.string(), "--study",
                              studyUid, "--timeout", "30"},
                             dir / "web-kill.err");
        const auto until = Clock::now() + std::chrono::seconds(20);
        while (proxy.cuts() == 0 && r.wait(0) < 0 && Clock::now() < until)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the last bytes written
        ASSERT_GT(incomingFiles(store), 0) << slurp(r.err);
        ::kill(r.pid, SIGKILL);
        ASSERT_EQ(r.wait(10), 128 + SIGKILL) << slurp(r.err);
    }
    {
        io::net::StudyStore s(store.string());  // clears the dead retrieve's folder
        EXPECT_EQ(filesUnder(store / "incoming"), 0);
        EXPECT_EQ(s.counts().files, 0);
        EXPECT_FALSE(s.find(studyUid));
    }
    const CliResult again = runCli({"--dicomweb", archive->dicomWebUrl(), "--store", store.string(),
                                    "--study", studyUid, "--info"});
    ASSERT_EQ(again.status, 0) << again.err;
    EXPECT_NE(again.err.find("retrieved " + std::to_string(archiveInstances()) + " instances"),
              std::string::npos)
        << again.err;
    expectSameGeometry(json::parse(again.out));
}

TEST_F(ArchiveTest, DicomWebProgressIsToldOfEachInstanceAndCancelStops) {
    const io::net::DicomWebArchive web(archive->dicomWebUrl(), 10);
    EXPECT_EQ(web.label(), archive->dicomWebUrl());
    const int total = int(archiveInstances());
    const fs::path all = dir / "web-progress";
    fs::create_directories(all);
    std::vector<std::pair<int, int>> calls;
    const io::net::Retrieved r = web.retrieve(studyUid, "", all.string(), [&](int d, int e) {
        calls.emplace_back(d, e);
        return true;
    });
    EXPECT_EQ(r.method, "WADO-RS");
    EXPECT_EQ(int(r.files.size()), total);
    ASSERT_EQ(int(calls.size()), total);
    for (int i = 0; i < total; ++i)
        EXPECT_EQ(calls[std::size_t(i)], std::make_pair(i + 1, total));

    const fs::path some = dir / "web-cancel";
    fs::create_directories(some);
    EXPECT_THROW(
        web.retrieve(studyUid, seriesUid, some.string(), [](int done, int) { return done < 3; }),
        Cancelled);
    EXPECT_EQ(filesUnder(some), 3);
    EXPECT_NO_THROW(web.echo());
}

// STOW-RS answers that refuse the file or do not confirm it (a canned service on loopback).
TEST_F(ArchiveTest, DicomWebStoreRefusalIsAnInputError) {
    const std::string file = (fs::path(series()) / "I10").string();
    {
        const CannedServer refuses(dicomJsonReply(
            409, "Conflict",
            R"({"00081198": {"vr": "SQ", "Value": [{"00081150": {"vr": "UI", "Value": ["1.2"]},)"
            R"("00081155": {"vr": "UI", "Value": ["1.2.3"]},)"
            R"("00081197": {"vr": "US", "Value": [42752]}}]}})"));
        try {
            io::net::DicomWebArchive(refuses.url(), 3).store(file);
            ADD_FAILURE() << "no error";
        } catch (const InputError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(refuses.url()), std::string::npos) << m;
            EXPECT_NE(m.find("refused to store"), std::string::npos) << m;
            EXPECT_NE(m.find("0xA700"), std::string::npos) << m;
        }
    }
    {
        const CannedServer silent(dicomJsonReply(200, "OK", R"({"00081199": {"vr": "SQ"}})"));
        try {
            io::net::DicomWebArchive(silent.url(), 3).store(file);
            ADD_FAILURE() << "no error";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("did not confirm"), std::string::npos) << e.what();
        }
    }
    {
        const CannedServer html(
            "HTTP/1.1 200 OK\r\nContent-Type: text/html\r\nContent-Length: "
            "5\r\nConnection: close\r\n\r\nhello");
        EXPECT_THROW(io::net::DicomWebArchive(html.url(), 3).echo(), InputError);
        const fs::path folder = dir / "web-html";
        fs::create_directories(folder);
        EXPECT_THROW(io::net::DicomWebArchive(html.url(), 3).retrieve(studyUid, "", folder),
                     InputError);
    }
}

// Run last: a second study in the archive (one file of the shared GE head). --find lists at
// most --limit studies over C-FIND (cancelled once one more came) and QIDO-RS, and says there
// are more; over C-FIND a series search that stops answering is its study's series_error, the
// studies still listed.
TEST_F(ArchiveTest, ZFindListsAtMostTheLimitAndReportsAFailingSeriesSearch) {
    ASSERT_NO_THROW(archive->upload(sharedData("ct/ge-head-tilt-gaps") + "/01.dcm"));
    for (const std::vector<std::string>& node :
         {std::vector<std::string>{"--pacs", pacs()},
          std::vector<std::string>{"--dicomweb", archive->dicomWebUrl()}}) {
        SCOPED_TRACE(node[0]);
        std::vector<std::string> args = node;
        args.insert(args.end(), {"--find", "PatientID=*", "--limit", "1"});
        const CliResult one = runCli(args);
        ASSERT_EQ(one.status, 0) << one.err;
        const json j = json::parse(one.out);
        EXPECT_EQ(j["studies"].size(), 1u) << one.out;
        EXPECT_EQ(j["more"], true) << one.out;
        EXPECT_GE(j["studies"][0]["series"].size(), 1u) << one.out;
        EXPECT_NE(one.err.find("more studies match than the 1 listed"), std::string::npos)
            << one.err;
        args.back() = "2";
        const CliResult two = runCli(args);
        ASSERT_EQ(two.status, 0) << two.err;
        EXPECT_EQ(json::parse(two.out)["studies"].size(), 2u) << two.out;
        EXPECT_EQ(json::parse(two.out)["more"], false) << two.out;
    }
    // The second association (the series searches) stalls in the archive's first answer.
    const StallingDimseProxy proxy(archive->dicomPort(), 1, 2);
    const std::string node = archive->aet() + "@127.0.0.1:" + std::to_string(proxy.port());
    const CliResult r = runCli({"--pacs", node, "--find", "PatientID=*", "--timeout", "3"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(proxy.stalls(), 1);
    const json j = json::parse(r.out);
    ASSERT_EQ(j["studies"].size(), 2u) << r.out;
    const std::string first = j["studies"][0].value("series_error", "");
    EXPECT_NE(first.find(node + " stopped answering"), std::string::npos) << r.out;
    EXPECT_TRUE(j["studies"][1].contains("series_error")) << r.out;  // the time was spent
    EXPECT_LT(r.seconds, 3 + 3 + 2.0);
    std::printf("a stalled series search over C-FIND: %.2f s\n%s", r.seconds, r.err.c_str());
}

}  // namespace
}  // namespace clearview::test
