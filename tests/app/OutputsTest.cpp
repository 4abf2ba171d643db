// The outputs of a run under stress (issue 17): killed with kill -9 while it writes each kind of
// output, no partial output is visible and the next run is unaffected (its left-over temporaries
// are recognised and removed); two runs writing the same file at once cannot both win.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <csignal>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <thread>

#include "app/RunCli.h"
#include "app/common/PngFile.h"
#include "support/ImageCompare.h"

namespace cv {
namespace {

namespace fs = std::filesystem;
constexpr const char* kPrefix = ".clearview-tmp-";

fs::path freshDir(const std::string& name) {
    fs::path d = fs::path(test::outputDir()) / "outputs" / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// clearview-render started in the background; stderr goes to `err`.
pid_t spawnCli(const std::vector<std::string>& args, const fs::path& err) {
    std::vector<std::string> all = {CLEARVIEW_RENDER_EXE};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    argv.reserve(all.size() + 1);
    for (std::string& a : all)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string errPath = err.string();
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int null = ::open("/dev/null", O_RDWR);
        const int e = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(null, 0);
        ::dup2(null, 1);
        ::dup2(e, 2);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    return pid;
}

int waitFor(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return status;
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::set<std::string> namesIn(const fs::path& d) {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(d))
        out.insert(e.path().filename().string());
    return out;
}

// A staged file of the kind (its name contains `ext`) with bytes in it, in a staging folder of
// process `pid` in `d`.
bool stagedWithBytes(const fs::path& d, pid_t pid, const std::string& ext) {
    std::error_code ec;
    const std::string own = std::string(kPrefix) + std::to_string(pid) + "-";
    for (const auto& e : fs::directory_iterator(d, ec)) {
        if (e.path().filename().string().rfind(own, 0) != 0)
            continue;
        for (const auto& f : fs::directory_iterator(e.path(), ec))
            if (f.path().filename().string().find(ext) != std::string::npos &&
                f.is_regular_file(ec) && f.file_size(ec) > 0)
                return true;
    }
    return false;
}

// Every output is complete: it reads back as what it is.
void expectComplete(const fs::path& p) {
    const std::string ext = p.extension().string();
    if (ext == ".png") {
        EXPECT_NO_THROW(app::readPng(p.string())) << p;
    } else if (ext == ".dcm") {
        DcmFileFormat ff;
        EXPECT_TRUE(ff.loadFile(p.c_str()).good()) << p;
        EXPECT_TRUE(ff.loadAllDataIntoMemory().good()) << p;
    } else if (ext == ".json") {
        EXPECT_TRUE(nlohmann::json::accept(slurp(p))) << p;
    } else if (ext == ".stl") {
        const std::string b = slurp(p);
        ASSERT_GE(b.size(), 84u) << p;
        uint32_t n = 0;
        std::memcpy(&n, b.data() + 80, 4);
        EXPECT_EQ(b.size(), 84u + 50u * n) << p << ": a binary STL of " << n << " triangles";
    }
}

struct KillCase {
    const char* kind;                // the output being written when the kill comes
    std::vector<std::string> input;  // input and view options
    std::vector<std::pair<std::string, std::string>> outputs;  // option, file name
    bool mayFinishFirst;  // the last output written: the commit may come before the kill
};

void PrintTo(const KillCase& c, std::ostream* os) {
    *os << c.kind;
}

class KillDuringWrite : public ::testing::TestWithParam<KillCase> {};

TEST_P(KillDuringWrite, LeavesNoPartialOutputAndTheNextRunIsUnaffected) {
    const KillCase& c = GetParam();
    const fs::path d = freshDir(std::string("kill-") + c.kind);
    std::vector<std::string> args = c.input;
    std::vector<fs::path> targets;
    for (const auto& [option, name] : c.outputs) {
        targets.push_back(d / name);
        args.push_back(option);
        args.push_back(option == "--export-stl" ? "liver=" + (d / name).string()
                                                : (d / name).string());
    }
    const fs::path err =
        fs::path(test::outputDir()) / "outputs" / (std::string("kill-") + c.kind + ".err");
    const pid_t pid = spawnCli(args, err);
    const auto start = std::chrono::steady_clock::now();
    bool seen = false;
    while (!(seen = stagedWithBytes(d, pid, std::string(".") + c.kind)) &&
           std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
        if (::waitpid(pid, nullptr, WNOHANG) == pid)
            break;  // ended before writing: see below
        std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
    if (seen)
        ::kill(pid, SIGKILL);
    const int status = seen ? waitFor(pid) : 0;
    ASSERT_TRUE(seen) << "the run never wrote its " << c.kind << ": " << slurp(err);
    ASSERT_TRUE(WIFSIGNALED(status) || WIFEXITED(status));

    std::size_t visible = 0;
    for (const fs::path& t : targets)
        visible += fs::exists(t);
    const bool killedBeforeCommit = visible == 0;
    RecordProperty("killed_before_commit", killedBeforeCommit ? "yes" : "no");
    std::cout << "kill -9 while writing the " << c.kind << ": "
              << (killedBeforeCommit ? "before" : "after") << " the commit\n";
    if (!c.mayFinishFirst) {
        EXPECT_TRUE(killedBeforeCommit) << "killed while writing its " << c.kind;
    }
    if (!killedBeforeCommit) {
        // Only when the kill came after the commit: then every output is there, whole.
        EXPECT_EQ(visible, targets.size()) << "all or none";
        for (const fs::path& t : targets)
            expectComplete(t);
    } else {
        // The staging folder is left, recognisably named after the dead process.
        bool left = false;
        for (const std::string& n : namesIn(d))
            left |= n.rfind(kPrefix + std::to_string(pid) + "-", 0) == 0;
        EXPECT_TRUE(left) << "a kill -9 cannot be cleaned up after; the next run does it";
    }

    // The next run, the same command (with --force only where the outputs exist now).
    std::vector<std::string> again = args;
    if (!killedBeforeCommit)
        again.emplace_back("--force");
    const test::CliResult r = test::runCli(again);
    ASSERT_EQ(r.status, 0) << r.err;
    std::set<std::string> expected;
    for (const fs::path& t : targets) {
        expected.insert(t.filename().string());
        expectComplete(t);
    }
    EXPECT_EQ(namesIn(d), expected)
        << "the killed run's temporaries are gone, nothing else is there";
}

INSTANTIATE_TEST_SUITE_P(
    EveryOutputKind, KillDuringWrite,
    ::testing::Values(
        // Written first, then the image is rendered: the kill always comes before the commit.
        KillCase{"stl",
                 {"--sample", "abdomen", "--size", "400x300"},
                 {{"--export-stl", "k.stl"}, {"--out", "k.png"}},
                 false},
        KillCase{
            "png", {"--size", "1200x900"}, {{"--out", "k.png"}, {"--dicom-sc", "k.dcm"}}, false},
        KillCase{"dcm",
                 {"--size", "1200x900"},
                 {{"--dicom-sc", "k.dcm"}, {"--save-session", "k.json"}},
                 true},
        KillCase{"json",
                 {"--size", "1200x900"},
                 {{"--out", "k.png"}, {"--dicom-sc", "k.dcm"}, {"--save-session", "k.json"}},
                 true}),
    [](const ::testing::TestParamInfo<KillCase>& param) { return std::string(param.param.kind); });

// Two runs writing the same new file at the same moment: one wins, the other says the file
// exists and leaves nothing, not even its other output (taken back when already placed).
TEST(Outputs, TwoRunsWritingOneFileCannotBothWin) {
    for (int round = 0; round < 3; ++round) {
        const fs::path d = freshDir("race-" + std::to_string(round));
        const fs::path shared = d / "shared.json";
        pid_t pids[2];
        for (int i = 0; i < 2; ++i)
            pids[i] = spawnCli(
                {"--size", "120x90", "--out", (d / ("own-" + std::to_string(i) + ".png")).string(),
                 "--save-session", shared.string()},
                d.string() + "-err-" + std::to_string(i));
        int won = -1, lost = 0;
        for (int i = 0; i < 2; ++i) {
            const int status = waitFor(pids[i]);
            ASSERT_TRUE(WIFEXITED(status)) << status;
            if (WEXITSTATUS(status) == 0) {
                EXPECT_EQ(won, -1) << "both runs won (round " << round << ")";
                won = i;
            } else {
                EXPECT_EQ(WEXITSTATUS(status), 3);
                const std::string err = slurp(d.string() + "-err-" + std::to_string(i));
                EXPECT_NE(err.find("shared.json: the file exists already"), std::string::npos)
                    << err;
                ++lost;
            }
        }
        ASSERT_NE(won, -1);
        EXPECT_EQ(lost, 1);
        EXPECT_EQ(namesIn(d),
                  (std::set<std::string>{"own-" + std::to_string(won) + ".png", "shared.json"}))
            << "the loser left nothing";
        expectComplete(shared);
    }
}

// An interrupted run (Ctrl+C, a terminating signal) removes its own temporaries.
TEST(Outputs, AnInterruptedRunRemovesItsTemporaries) {
    const fs::path d = freshDir("interrupt");
    const fs::path err = d.string() + ".err";
    const pid_t pid = spawnCli({"--size", "1200x900", "--out", (d / "i.png").string(), "--dicom-sc",
                                (d / "i.dcm").string()},
                               err);
    const auto start = std::chrono::steady_clock::now();
    bool seen = false;
    while (!(seen = stagedWithBytes(d, pid, ".png")) &&
           std::chrono::steady_clock::now() - start < std::chrono::seconds(120))
        std::this_thread::sleep_for(std::chrono::microseconds(300));
    ASSERT_TRUE(seen) << slurp(err);
    ::kill(pid, SIGTERM);
    const int status = waitFor(pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << status;
    EXPECT_EQ(WTERMSIG(status), SIGTERM);
    const std::set<std::string> left = namesIn(d);
    if (!left.empty()) {
        // The signal came during the commit, which finished first: both outputs are whole.
        EXPECT_EQ(left, (std::set<std::string>{"i.png", "i.dcm"}));
        expectComplete(d / "i.png");
        expectComplete(d / "i.dcm");
    }
    for (const std::string& n : left)
        EXPECT_NE(n.rfind(kPrefix, 0), 0u) << "no temporary left: " << n;
}

}  // namespace
}  // namespace cv
