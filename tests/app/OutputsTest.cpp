// The outputs of a run under stress: killed with kill -9 while it writes each kind of output, no
// partial output is visible and the next run is unaffected (unnamed temporaries leave nothing;
// named ones are recognised and removed); two runs writing the same file at once cannot both win;
// a full disk (a small tmpfs, as root) and a file size limit fail each kind of output with exit 3
// and the system's reason, leaving nothing.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>
#include <csignal>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <thread>

#include "app/common/PngFile.h"
#include "core/Process.h"
#include "support/ImageCompare.h"
#include "support/RunCli.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;
constexpr const char* kPrefix = ".clearview-tmp-";

fs::path freshDir(const std::string& name) {
    fs::path d = fs::path(test::outputDir()) / "outputs" / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// clearview-render started in the background (stdin and stdout /dev/null); stderr goes to `err`.
pid_t spawnCli(const std::vector<std::string>& args, const fs::path& err) {
    std::vector<std::string> all = {CLEARVIEW_RENDER_EXE};
    all.insert(all.end(), args.begin(), args.end());
    return startProcess(all, {.err = ChildStream::file(err.string())});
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

// The unnamed temporaries (O_TMPFILE) process `pid` holds open in `d` that have bytes in them:
// /proc/PID/fd/N reads "D/#INODE (deleted)" for them (one file may be open twice: counted once).
std::size_t unnamedWithBytes(const fs::path& d, pid_t pid) {
    std::error_code ec;
    std::set<ino_t> files;
    const std::string prefix = d.string() + "/#";
    for (const auto& e : fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
        const std::string target = fs::read_symlink(e.path(), ec).string();
        struct stat st {};
        if (!ec && target.rfind(prefix, 0) == 0 && target.find(" (deleted)") != std::string::npos &&
            ::stat(e.path().c_str(), &st) == 0 && st.st_size > 0)
            files.insert(st.st_ino);
    }
    return files.size();
}

// The output of the kind being written by process `pid` in `d`: a staged file of the kind (its
// name contains `ext`) with bytes in it in a staging folder of the process, or, with unnamed
// temporaries, more than `writtenBefore` of them with bytes (the outputs are written in turn).
bool stagedWithBytes(const fs::path& d, pid_t pid, const std::string& ext,
                     std::size_t writtenBefore = 0, bool* unnamed = nullptr) {
    std::error_code ec;
    if (unnamedWithBytes(d, pid) > writtenBefore) {
        if (unnamed)
            *unnamed = true;
        return true;
    }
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

// The order in which clearview-render writes its outputs (app/cli/main.cpp).
std::size_t writeRank(const std::string& option) {
    const char* order[] = {"--export-stl", "--out", "--dicom-sc", "--movie", "--save-session"};
    for (std::size_t i = 0; i < std::size(order); ++i)
        if (option == order[i])
            return i;
    return std::size(order);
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
    // With unnamed temporaries: how many outputs are written before the kind's.
    std::size_t before = 0;
    std::size_t rank = 0;
    for (const auto& [option, name] : c.outputs)
        if (fs::path(name).extension() == std::string(".") + c.kind)
            rank = writeRank(option);
    for (const auto& [option, name] : c.outputs)
        before += writeRank(option) < rank;
    const pid_t pid = spawnCli(args, err);
    const auto start = std::chrono::steady_clock::now();
    bool seen = false, unnamed = false;
    std::optional<ChildEnd> end;  // once it has ended
    while (!(seen = stagedWithBytes(d, pid, std::string(".") + c.kind, before, &unnamed)) &&
           std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
        if ((end = pollProcess(pid)))
            break;  // ended before writing: see below
        std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
    if (seen) {
        ::kill(pid, SIGKILL);
        end = waitProcess(pid);
    } else if (!end) {
        end = stopProcess(pid);
    }
    ASSERT_TRUE(seen) << "the run never wrote its " << c.kind << " (" << end->describe()
                      << "): " << slurp(err);
    // Killed, or finished just before the kill.
    ASSERT_TRUE(end->signal == SIGKILL || end->exitCode == 0)
        << end->describe() << ": " << slurp(err);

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
    } else if (unnamed) {
        // Unnamed temporaries (O_TMPFILE) go with the process: nothing at all is left.
        EXPECT_TRUE(namesIn(d).empty()) << "kill -9 left " << namesIn(d).size() << " file(s)";
    } else {
        // The staging folder is left, recognisably named after the dead process.
        bool left = false;
        for (const std::string& n : namesIn(d))
            left |= n.rfind(kPrefix + std::to_string(pid) + "-", 0) == 0;
        EXPECT_TRUE(left) << "a kill -9 cannot be cleaned up after; the next run does it";
    }
    RecordProperty("temporaries", unnamed ? "unnamed (O_TMPFILE)" : "named staging folder");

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
            const ChildEnd end = waitProcess(pids[i]);
            ASSERT_TRUE(end.exited()) << end.describe();
            if (end.exitCode == 0) {
                EXPECT_EQ(won, -1) << "both runs won (round " << round << ")";
                won = i;
            } else {
                EXPECT_EQ(end.exitCode, 3);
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
    const ChildEnd end = waitProcess(pid);
    ASSERT_FALSE(end.exited()) << end.describe();
    EXPECT_EQ(end.signal, SIGTERM);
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

// ---- A full disk, a file size limit: each kind of output fails with exit 3 and the system's
// reason, and leaves nothing (no partial output, no temporary).

struct FullCase {
    const char* name;
    std::vector<std::string> args;  // "@" stands for the output folder
    std::string output;             // the file name that must be named in the message
    int freeKb;                     // left free on the 512 KB tmpfs
    std::uint64_t sizeLimitBytes;   // RLIMIT_FSIZE of the size-limit run
};

void PrintTo(const FullCase& c, std::ostream* os) {
    *os << c.name;
}

std::vector<std::string> withFolder(const std::vector<std::string>& args, const fs::path& d) {
    std::vector<std::string> out;
    for (const std::string& a : args) {
        const std::size_t at = a.find('@');
        out.push_back(at == std::string::npos ? a
                                              : a.substr(0, at) + d.string() + a.substr(at + 1));
    }
    return out;
}

class FullDisk : public ::testing::TestWithParam<FullCase> {};

// A tmpfs of 512 KB of the test's own, filled up to `freeKb`; unmounted at the end.
class SmallTmpfs {
  public:
    explicit SmallTmpfs(const fs::path& d) : d_(d) {
        mounted_ = ::mount("tmpfs", d.c_str(), "tmpfs", 0, "size=512k,mode=0755") == 0;
        if (!mounted_)
            error_ = std::strerror(errno);
    }
    ~SmallTmpfs() {
        if (mounted_)
            ::umount2(d_.c_str(), MNT_DETACH);
    }
    bool mounted() const { return mounted_; }
    const std::string& error() const { return error_; }
    // Writes "filler" until only `freeKb` are left (or the tmpfs is full).
    void fill(int freeKb) const {
        const int fd = ::open((d_ / "filler").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const std::string block(4096, 'f');
        const long blocks = (512 - freeKb) / 4;
        for (long i = 0; i<blocks&& ::write(fd, block.data(), block.size())> 0; ++i) {
        }
        ::close(fd);
    }

  private:
    fs::path d_;
    bool mounted_ = false;
    std::string error_;
};

TEST_P(FullDisk, FailsWithTheSystemsReasonAndLeavesNothing) {
    const FullCase& c = GetParam();
    if (::geteuid() != 0)
        GTEST_SKIP() << "a full disk needs a small tmpfs, which only root may mount";
    const fs::path d = freshDir(std::string("full-") + c.name);
    const SmallTmpfs tmpfs(d);
    if (!tmpfs.mounted())
        GTEST_SKIP() << "cannot mount a tmpfs here (" << tmpfs.error() << ")";
    tmpfs.fill(c.freeKb);
    const test::CliResult r = test::runCli(withFolder(c.args, d));
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find((d / c.output).string() + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    EXPECT_EQ(namesIn(d), std::set<std::string>{"filler"}) << "no partial output, no temporary";
}

TEST_P(FullDisk, AFileSizeLimitFailsWithTheSystemsReasonAndLeavesNothing) {
    const FullCase& c = GetParam();
    const fs::path d = freshDir(std::string("size-limit-") + c.name);
    const test::CliResult r =
        test::runCli(withFolder(c.args, d), {}, {.fileSizeBytes = c.sizeLimitBytes});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find((d / c.output).string() + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
    EXPECT_TRUE(namesIn(d).empty()) << "no partial output, no temporary";
}

INSTANTIATE_TEST_SUITE_P(
    EveryOutputKind, FullDisk,
    ::testing::Values(
        FullCase{"png", {"--size", "400x300", "--out", "@/f.png"}, "f.png", 0, 2048},
        FullCase{"dicom_sc", {"--size", "400x300", "--dicom-sc", "@/f.dcm"}, "f.dcm", 0, 2048},
        FullCase{
            "stl", {"--sample", "abdomen", "--export-stl", "liver=@/f.stl"}, "f.stl", 0, 32768},
        FullCase{"session", {"--size", "400x300", "--save-session", "@/f.json"}, "f.json", 0, 512},
        FullCase{"segments",
                 {"--sample", "abdomen", "--save-segments", "@/f.seg.nrrd"},
                 "f.seg.nrrd",
                 0,
                 2048},
        FullCase{"dicom_seg",
                 {"--segment-add", "bone:threshold=300..3000", "--export-seg", "@/f.dcm"},
                 "f.dcm",
                 0,
                 32768},
        FullCase{"movie",
                 {"--size", "320x240", "--frames", "12", "--movie", "@/f.mp4"},
                 "f.mp4",
                 0,
                 512},
        // Room for the header and the frames, none for the index: av_write_trailer fails (it
        // once ran a second time from the destructor, and crashed).
        FullCase{"movie_trailer",
                 {"--size", "320x240", "--frames", "12", "--movie", "@/f.mp4"},
                 "f.mp4",
                 16,
                 12288}),
    [](const ::testing::TestParamInfo<FullCase>& param) { return std::string(param.param.name); });

}  // namespace
}  // namespace clearview
