// Damaged study stores through clearview-render, against a real archive: Debian's Orthanc
// (tests/support/Orthanc.h) on loopback holding the shared 28-slice Philips series. A store filled
// by --study is damaged at test time (garbage in place of a file, a file deleted or cut short, a
// symbolic link to a copy outside, the index replaced by garbage, a link planted where the study's
// folder goes); each case asserts the exit status and the message, that --store-check reports it
// (JSON, exit 3), that nothing was written outside the store, that SQLite's integrity check
// passes, and that the study is fetched again rather than "nothing fetched".
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/Files.h"
#include "support/ImageCompare.h"
#include "support/Orthanc.h"
#include "support/RunCli.h"
#include "support/StoreIndex.h"

namespace clearview::test {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// The Philips phantom's study (../shared/data/ct/philips-phantom-5mm).
constexpr const char* kStudy = "1.3.46.670589.33.1.27492712521914879309.27169771283235650014";

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

// The regular files under a store's studies folder, sorted.
std::vector<fs::path> storedFiles(const fs::path& store) {
    std::vector<fs::path> out;
    for (const auto& f : fs::recursive_directory_iterator(store / "studies"))
        if (fs::is_regular_file(fs::symlink_status(f.path())))
            out.push_back(f.path());
    std::sort(out.begin(), out.end());
    return out;
}

class StoreDamageTest : public ::testing::Test {
  protected:
    static inline fs::path dir;
    static inline std::unique_ptr<Orthanc> archive;
    static inline std::string startProblem;
    static inline int stores = 0;
    fs::path store, outside;

    static void SetUpTestSuite() {
        if (!haveSharedData())
            return;  // every test skips (SetUp)
        dir = fs::temp_directory_path() / ("cv-store-damage-" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
        archive = std::make_unique<Orthanc>((dir / "orthanc").string());
        if (!archive->skipReason().empty() || !archive->problem().empty())
            return;
        for (const auto& f : fs::directory_iterator(sharedData("ct/philips-phantom-5mm"))) {
            if (f.path().filename() == "DIRFILE")
                continue;  // the folder's DICOMDIR
            try {
                archive->upload(f.path());
            } catch (const std::exception& e) {
                startProblem = e.what();
                return;
            }
        }
    }
    static void TearDownTestSuite() {
        archive.reset();
        if (!dir.empty())
            fs::remove_all(dir);
    }
    void SetUp() override {
        REQUIRE_SHARED_DATA();
        if (!archive->skipReason().empty())
            GTEST_SKIP() << archive->skipReason();
        ASSERT_TRUE(archive->problem().empty()) << archive->problem();
        ASSERT_TRUE(startProblem.empty()) << startProblem;
        store = dir / ("store-" + std::to_string(stores));
        outside = dir / ("outside-" + std::to_string(stores++));
        fs::create_directories(outside);
    }

    CliResult retrieve() const {
        return runCli({"--pacs", archive->dicomNode(), "--store", store.string(), "--study", kStudy,
                       "--timeout", "20"});
    }
    // --study fetches all 28 instances into the store.
    void expectFetched() const {
        const CliResult r = retrieve();
        EXPECT_EQ(r.status, 0) << r.err;
        EXPECT_TRUE(contains(r.err, "retrieved 28 instances")) << r.err;
        EXPECT_FALSE(contains(r.err, "nothing fetched")) << r.err;
    }
    // --store-check: its JSON, after the exit status was asserted.
    json check(int status) const {
        const CliResult r = runCli({"--store-check", "--store", store.string()});
        EXPECT_EQ(r.status, status) << r.err;
        if (status != 0) {
            EXPECT_TRUE(contains(r.err, "the study store " + store.string())) << r.err;
        }
        json j = json::parse(r.out, nullptr, false);
        EXPECT_FALSE(j.is_discarded()) << r.out;
        return j;
    }
    void expectSound() const {
        EXPECT_EQ(indexIntegrity(store), "ok");
        EXPECT_EQ(filesUnder(store / "incoming"), 0);
    }
};

TEST_F(StoreDamageTest, ADamagedFileIsReportedAndTheStudyFetchedAgain) {
    expectFetched();
    json j = check(0);
    EXPECT_EQ(j["verified"], 28);
    EXPECT_EQ(j["index"], "ok");
    const CliResult held = retrieve();
    EXPECT_TRUE(contains(held.err, "nothing fetched")) << held.err;

    const std::vector<std::pair<std::string, std::function<void(const fs::path&)>>> damages = {
        {"garbage in place", garbleFile},
        {"deleted", [](const fs::path& f) { fs::remove(f); }},
        {"cut short", [](const fs::path& f) { fs::resize_file(f, fs::file_size(f) - 4096); }},
        {"a link to a copy outside",
         [&](const fs::path& f) { replaceByLink(f, outside / "copy.dcm"); }},
    };
    for (const auto& [name, damage] : damages) {
        SCOPED_TRACE(name);
        const fs::path victim = storedFiles(store)[7];
        damage(victim);
        const std::uintmax_t outsideBytes =
            fs::exists(outside / "copy.dcm") ? fs::file_size(outside / "copy.dcm") : 0;
        j = check(3);
        ASSERT_EQ(j["problems"].size(), 1u) << j.dump(1);
        EXPECT_EQ(j["problems"][0]["path"], victim.lexically_relative(store).string());
        EXPECT_EQ(j["problems"][0]["study_uid"], kStudy);
        EXPECT_EQ(j["verified"], 27);
        expectFetched();  // not "nothing fetched"
        j = check(0);
        EXPECT_EQ(j["verified"], 28);
        EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(victim)));
        expectSound();
        // Nothing written outside: the copy a link pointed to is as it was.
        EXPECT_EQ(filesUnder(outside), outsideBytes ? 1 : 0);
        if (outsideBytes) {
            EXPECT_EQ(fs::file_size(outside / "copy.dcm"), outsideBytes);
        }
        fs::remove_all(outside);
        fs::create_directories(outside);
    }
}

TEST_F(StoreDamageTest, ADamagedIndexNamesTheRebuildAndTheStudyComesBack) {
    expectFetched();
    // Remade while it still reads: the study stays held whole.
    CliResult r = runCli({"--store-rebuild", "--store", store.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(json::parse(r.out)["files"], 28);
    EXPECT_TRUE(contains(retrieve().err, "nothing fetched"));

    writeBytes(store / "index.sqlite", std::string(20000, 'g'));
    r = retrieve();
    EXPECT_EQ(r.status, 3) << r.err;
    for (const std::string& w :
         {(store / "index.sqlite").string(), std::string("file is not a database"),
          "clearview-render --store-rebuild --store " + store.string()})
        EXPECT_TRUE(contains(r.err, w)) << "\"" << w << "\" not in: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one message: " << r.err;
    json j = check(3);
    EXPECT_EQ(j["index"], "damaged (file is not a database)");

    r = runCli({"--store-rebuild", "--store", store.string()});
    ASSERT_EQ(r.status, 0) << r.err;
    j = json::parse(r.out);
    EXPECT_EQ(j["files"], 28);
    EXPECT_EQ(j["studies"], 1);
    EXPECT_TRUE(j["removed"].empty());
    EXPECT_TRUE(contains(r.err, "28 files")) << r.err;
    expectSound();
    j = check(0);
    EXPECT_EQ(j["verified"], 28);
    // The old index could not say the study was whole: it is fetched again, then held.
    expectFetched();
    EXPECT_TRUE(contains(retrieve().err, "nothing fetched"));
    expectSound();
}

TEST_F(StoreDamageTest, APlantedLinkSendsNoRetrievedFileOutside) {
    fs::create_directories(store / "studies");
    fs::create_symlink(outside, store / "studies" / kStudy);
    const CliResult r = retrieve();
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_TRUE(contains(r.err, "studies/" + std::string(kStudy))) << r.err;
    EXPECT_TRUE(contains(r.err, "symbolic link")) << r.err;
    EXPECT_FALSE(contains(r.err, "incoming")) << "a temporary path in: " << r.err;
    EXPECT_EQ(filesUnder(outside), 0) << "the retrieve wrote outside the store";
    json j = check(3);
    ASSERT_EQ(j["problems"].size(), 1u) << j.dump(1);
    EXPECT_TRUE(contains(j["problems"][0]["problem"].get<std::string>(), "symbolic link"));

    const CliResult rebuilt = runCli({"--store-rebuild", "--store", store.string()});
    ASSERT_EQ(rebuilt.status, 0) << rebuilt.err;
    j = json::parse(rebuilt.out);
    ASSERT_EQ(j["removed"].size(), 1u) << rebuilt.out;
    EXPECT_EQ(j["removed"][0]["path"], "studies/" + std::string(kStudy));
    EXPECT_TRUE(fs::is_directory(outside)) << "what the link pointed to was removed";
    expectFetched();
    EXPECT_EQ(filesUnder(outside), 0);
    check(0);
    expectSound();
}

TEST_F(StoreDamageTest, TheStoreOptionsAreUsedAlone) {
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"--store-check", "--study", kStudy},
          std::vector<std::string>{"--store-check", "--store-rebuild"},
          std::vector<std::string>{"--store-rebuild", "--dicom", "x", "--info"},
          std::vector<std::string>{"--batch", "list.tsv", "--store-check"}}) {
        std::vector<std::string> all = args;
        all.insert(all.end(), {"--store", store.string()});
        const CliResult r = runCli(all);
        EXPECT_EQ(r.status, 2) << args[0] << " " << args[1] << ": " << r.err;
    }
    const CliResult none = runCli({"--store-check", "--store", (dir / "no-store-here").string()});
    EXPECT_EQ(none.status, 3) << none.err;
    EXPECT_TRUE(contains(none.err, "no study store here")) << none.err;
}

}  // namespace
}  // namespace clearview::test
