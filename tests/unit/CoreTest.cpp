// The base layer's shared helpers (core/): text formatting, trims, flushing, the parallel loop,
// child processes.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <pthread.h>
#include <unistd.h>

#include <csignal>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <clocale>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <new>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/AtomicFile.h"
#include "core/Error.h"
#include "core/Parallel.h"
#include "core/Process.h"
#include "core/Text.h"

namespace clearview {
namespace {

TEST(CoreText, NumbersAreWrittenAsPrintfGWouldWholeOnesWhole) {
    EXPECT_EQ(formatNumber(0.25), "0.25");
    EXPECT_EQ(formatNumber(1.0 / 3.0), "0.333333");
    EXPECT_EQ(formatNumber(1.0 / 3.0, 4), "0.3333");
    EXPECT_EQ(formatNumber(-5), "-5");
    EXPECT_EQ(formatNumber(1234567), "1234567");  // %g would write 1.23457e+06
    EXPECT_EQ(formatNumber(1e300), "1e+300");
    EXPECT_EQ(formatNumber(-0.0), "0");
    EXPECT_EQ(formatNumber(2.5e-7), "2.5e-07");
    EXPECT_EQ(formatNumber(std::numeric_limits<double>::infinity()), "inf");
    EXPECT_EQ(formatFixed(12.5, 2), "12.50");
    EXPECT_EQ(formatFixed(-0.004, 2), "-0.00");
}

TEST(CoreText, ExactNumbersReadBackAsTheSameDouble) {
    for (const double v :
         {0.1, 1.0 / 3.0, -123.456789012345, 6.02214076e23, 2.2250738585072014e-308}) {
        const std::string text = formatExact(v);
        EXPECT_EQ(std::stod(text), v) << text;
    }
    EXPECT_EQ(formatExact(0.1), "0.1");
}

// A German LC_NUMERIC: the system's, else one made with localedef into a folder of the test's.
bool germanNumbers(const std::filesystem::path& folder) {
    if (std::setlocale(LC_NUMERIC, "de_DE.UTF-8"))
        return true;
    std::filesystem::create_directories(folder);
    const std::string make =
        "localedef -i de_DE -f UTF-8 '" + (folder / "de_DE.UTF-8").string() + "' >/dev/null 2>&1";
    if (std::system(make.c_str()) != 0)
        return false;
    ::setenv("LOCPATH", folder.c_str(), 1);
    return std::setlocale(LC_NUMERIC, "de_DE.UTF-8") != nullptr;
}

TEST(CoreText, NumbersIgnoreTheUsersLocale) {
    // A German desktop writes "0,5" through printf; sessions and headers must still say "0.5".
    const char* was = std::setlocale(LC_NUMERIC, nullptr);
    const std::string saved = was ? was : "C";
    const std::filesystem::path folder =
        std::filesystem::temp_directory_path() / ("clearview-locale-" + std::to_string(::getpid()));
    if (!germanNumbers(folder))
        GTEST_SKIP() << "no de_DE.UTF-8 locale and no localedef to make one";
    char printed[16];
    std::snprintf(printed, sizeof printed, "%g", 0.5);
    const std::string half = formatNumber(0.5), fixed = formatFixed(2.25, 2);
    std::setlocale(LC_NUMERIC, saved.c_str());
    ::unsetenv("LOCPATH");
    std::filesystem::remove_all(folder);
    EXPECT_EQ(std::string(printed), "0,5") << "the locale is German: printf writes a comma";
    EXPECT_EQ(half, "0.5");
    EXPECT_EQ(fixed, "2.25");
}

TEST(CoreText, TrimAndLower) {
    EXPECT_EQ(trim("  a b \t\r\n"), "a b");
    EXPECT_EQ(trim(" \t "), "");
    EXPECT_EQ(trim(std::string_view("1.2.3\0 ", 7), std::string_view(" \0", 2)), "1.2.3");
    EXPECT_EQ(lower("Content-Type: ÄB"), "content-type: Äb");  // ASCII letters only
}

TEST(CoreFiles, SyncToDiskFlushesAFileAndSaysWhereItCannot) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("clearview-core-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::filesystem::path file = dir / "x.bin";
    std::ofstream(file) << "data";
    EXPECT_TRUE(syncToDisk(file.string()));
    EXPECT_TRUE(syncToDisk(dir.string()));  // a folder's entries
    errno = 0;
    EXPECT_FALSE(syncToDisk((dir / "absent").string()));
    EXPECT_EQ(errno, ENOENT);
    std::filesystem::remove_all(dir);
}

TEST(CoreParallel, EveryItemOnceAndAWorkersExceptionReachesTheCaller) {
    setWorkerThreads(4, 1);
    std::vector<std::atomic<int>> seen(1000);
    parallelFor(1000, std::size_t(1) << 30, [&](int b, int e) {
        for (int i = b; i < e; ++i)
            ++seen[std::size_t(i)];
    });
    for (const auto& s : seen)
        ASSERT_EQ(s.load(), 1);
    // A worker running out of memory is an exception in the caller, not std::terminate.
    EXPECT_THROW(parallelFor(1000, std::size_t(1) << 30,
                             [&](int b, int) {
                                 if (b >= 500)
                                     throw std::bad_alloc();
                             }),
                 std::bad_alloc);
    setWorkerThreads(0);
}

// ---- Child processes (core/Process.h): /bin/sh, env, head and sleep as the children.

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::vector<std::string> sh(const std::string& script) {
    return {"/bin/sh", "-c", script};
}

std::string slurp(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// The process has ended: gone, or a zombie its new parent has not reaped yet.
bool ended(pid_t pid) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    if (!std::getline(stat, line))
        return true;
    const std::size_t name = line.rfind(')');
    return name != std::string::npos && name + 2 < line.size() &&
           (line[name + 2] == 'Z' || line[name + 2] == 'X');
}

class CoreProcess : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = std::filesystem::temp_directory_path() /
              ("clearview-process-" + std::to_string(::getpid()) + "-" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::remove_all(dir);
        std::filesystem::create_directories(dir);
    }
    void TearDown() override { std::filesystem::remove_all(dir); }
    std::string path(const std::string& name) const { return (dir / name).string(); }
    std::filesystem::path dir;
};

TEST_F(CoreProcess, ExitCodesAreTheShellsStatus) {
    for (const int code : {0, 3, 42}) {
        const ChildEnd end = runProcess(sh("exit " + std::to_string(code)));
        EXPECT_TRUE(end.exited());
        EXPECT_EQ(end.exitCode, code);
        EXPECT_EQ(end.signal, 0);
        EXPECT_EQ(end.status(), code);
        EXPECT_FALSE(end.timedOut);
        EXPECT_EQ(end.describe(), "exit status " + std::to_string(code));
        EXPECT_GT(end.peakRssKb, 0) << "ru_maxrss of the shell";
    }
}

TEST_F(CoreProcess, ASignalEndIsOneHundredTwentyEightPlusTheSignal) {
    const ChildEnd end = runProcess(sh("kill -TERM $$; sleep 5"));
    EXPECT_FALSE(end.exited());
    EXPECT_EQ(end.signal, SIGTERM);
    EXPECT_EQ(end.exitCode, -1);
    EXPECT_EQ(end.status(), 128 + SIGTERM);
    EXPECT_EQ(end.describe(), "signal 15 (Terminated)");
    EXPECT_EQ(signalName(SIGKILL), "signal 9 (Killed)");
}

TEST_F(CoreProcess, TheChildStartsWithNoSignalBlockedAndOursIsKept) {
    sigset_t usr1, before, after;
    sigemptyset(&usr1);
    sigaddset(&usr1, SIGUSR1);
    ASSERT_EQ(::pthread_sigmask(SIG_BLOCK, &usr1, &before), 0);
    // A blocked SIGUSR1 would stay pending and the shell would exit 0.
    const ChildEnd end = runProcess(sh("kill -USR1 $$; exit 0"));
    ::pthread_sigmask(SIG_SETMASK, nullptr, &after);
    ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
    EXPECT_EQ(end.signal, SIGUSR1) << end.describe();
    EXPECT_EQ(sigismember(&after, SIGUSR1), 1) << "this thread's mask is as it was";
    EXPECT_EQ(sigismember(&after, SIGTERM), sigismember(&before, SIGTERM));
}

TEST_F(CoreProcess, StdoutAndStderrGoToFilesTruncatedOrAppendedTo) {
    std::ofstream(path("out.txt")) << "an older and longer text\n";
    std::ofstream(path("err.txt")) << "first\n";
    const ChildEnd end = runProcess(
        sh("echo to-out; echo to-err >&2"),
        {.out = ChildStream::file(path("out.txt")), .err = ChildStream::appendTo(path("err.txt"))});
    EXPECT_EQ(end.status(), 0);
    EXPECT_EQ(slurp(path("out.txt")), "to-out\n");
    EXPECT_EQ(slurp(path("err.txt")), "first\nto-err\n");
    // A file created where there is none.
    ASSERT_EQ(runProcess(sh("echo new"), {.out = ChildStream::appendTo(path("new.txt"))}).status(),
              0);
    EXPECT_EQ(slurp(path("new.txt")), "new\n");
}

TEST_F(CoreProcess, StdinFromAFileAndEveryStreamOtherwiseDevNull) {
    std::ofstream(path("in.txt")) << "line one\n";
    ASSERT_EQ(runProcess({"/bin/cat"}, {.in = ChildStream::file(path("in.txt")),
                                        .out = ChildStream::file(path("out.txt"))})
                  .status(),
              0);
    EXPECT_EQ(slurp(path("out.txt")), "line one\n");
    // The shell's own descriptors, read in a pipeline (dash puts a command's redirections in place
    // in the shell itself while it runs).
    const ChildEnd end = runProcess(sh("readlink /proc/$$/fd/0 /proc/$$/fd/1 | cat >&2"),
                                    {.err = ChildStream::file(path("err.txt"))});
    EXPECT_EQ(end.status(), 0);
    EXPECT_EQ(slurp(path("err.txt")), "/dev/null\n/dev/null\n");
}

TEST_F(CoreProcess, AStreamToADescriptorOfOursWhichStaysOpenHere) {
    int fds[2];
    ASSERT_EQ(::pipe2(fds, O_CLOEXEC), 0);
    const ChildEnd end = runProcess(
        sh("echo through-the-pipe; echo and-stderr >&2"),
        {.out = ChildStream::descriptor(fds[1]), .err = ChildStream::descriptor(fds[1])});
    EXPECT_EQ(end.status(), 0);
    EXPECT_NE(::fcntl(fds[1], F_GETFD), -1) << "our descriptor is still open";
    ::close(fds[1]);
    std::string got;
    char buf[256];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;)
        got.append(buf, std::size_t(n));
    ::close(fds[0]);
    EXPECT_EQ(got, "through-the-pipe\nand-stderr\n");
}

TEST_F(CoreProcess, EnvironmentEntriesAreAddedOrReplaceOurs) {
    ::setenv("CLEARVIEW_PROCESS_TEST_KEPT", "kept", 1);
    ::setenv("CLEARVIEW_PROCESS_TEST_REPLACED", "old", 1);
    const ChildEnd end =
        runProcess({"/usr/bin/env"}, {.out = ChildStream::file(path("env.txt")),
                                      .environment = {"CLEARVIEW_PROCESS_TEST_REPLACED=new",
                                                      "CLEARVIEW_PROCESS_TEST_ADDED=a=b"}});
    ::unsetenv("CLEARVIEW_PROCESS_TEST_KEPT");
    ::unsetenv("CLEARVIEW_PROCESS_TEST_REPLACED");
    EXPECT_EQ(end.status(), 0);
    std::istringstream lines(slurp(path("env.txt")));
    std::vector<std::string> ours;
    for (std::string line; std::getline(lines, line);)
        if (line.rfind("CLEARVIEW_PROCESS_TEST_", 0) == 0)
            ours.push_back(line);
    std::sort(ours.begin(), ours.end());
    EXPECT_EQ(ours, (std::vector<std::string>{"CLEARVIEW_PROCESS_TEST_ADDED=a=b",
                                              "CLEARVIEW_PROCESS_TEST_KEPT=kept",
                                              "CLEARVIEW_PROCESS_TEST_REPLACED=new"}));
    EXPECT_THROW(startProcess({"/bin/true"}, {.environment = {"NO_VALUE"}}), std::invalid_argument);
}

TEST_F(CoreProcess, AFileSizeLimitStopsWritesAtItsSize) {
    const std::string big = path("big.bin");
    ASSERT_EQ(
        runProcess({"/usr/bin/head", "-c", "100000", "/dev/zero"}, {.out = ChildStream::file(big)})
            .status(),
        0);
    EXPECT_EQ(std::filesystem::file_size(big), 100000u) << "without a limit";
    // SIGXFSZ ignored (it would dump a core): the write beyond the limit fails with EFBIG.
    const ChildEnd end = runProcess(sh("trap '' XFSZ; exec head -c 100000 /dev/zero"),
                                    {.out = ChildStream::file(big),
                                     .err = ChildStream::file(path("err.txt")),
                                     .environment = {"LC_ALL=C"},
                                     .fileSizeBytes = 4096});
    EXPECT_EQ(std::filesystem::file_size(big), 4096u);
    EXPECT_EQ(end.exitCode, 1) << end.describe();
    EXPECT_NE(slurp(path("err.txt")).find(std::strerror(EFBIG)), std::string::npos)
        << slurp(path("err.txt"));
}

TEST_F(CoreProcess, AnAddressSpaceLimitIsTheChildsSoftAndHardLimit) {
    const ChildEnd end = runProcess(
        sh("ulimit -v; ulimit -H -v"),
        {.out = ChildStream::file(path("out.txt")), .addressSpaceBytes = std::uint64_t(512) << 20});
    EXPECT_EQ(end.status(), 0);
    EXPECT_EQ(slurp(path("out.txt")), "524288\n524288\n") << "KiB, as the shell counts";
}

TEST_F(CoreProcess, ATimeLimitStopsTheChildAndSaysSo) {
    const Clock::time_point start = Clock::now();
    const ChildEnd end = runProcess({"/bin/sleep", "30"}, {}, 300ms);
    const double took = std::chrono::duration<double>(Clock::now() - start).count();
    EXPECT_TRUE(end.timedOut);
    EXPECT_EQ(end.signal, SIGTERM) << end.describe();
    EXPECT_GE(took, 0.3);
    EXPECT_LT(took, 10);
    // One that ignores SIGTERM is killed when the grace period is over.
    const ChildEnd killed = runProcess(sh("trap '' TERM; exec sleep 30"), {}, 1s, 300ms);
    EXPECT_TRUE(killed.timedOut);
    EXPECT_EQ(killed.signal, SIGKILL) << killed.describe();
    // Within the limit a child ends as it would.
    const ChildEnd quick = runProcess(sh("exit 4"), {}, 20s);
    EXPECT_FALSE(quick.timedOut);
    EXPECT_EQ(quick.exitCode, 4);
}

TEST_F(CoreProcess, AProgramThatCannotRunExitsWith127SayingWhy) {
    const std::string err = path("err.txt");
    const ChildEnd missing = runProcess({"/no/such/program", "x"}, {.err = ChildStream::file(err)});
    EXPECT_EQ(missing.exitCode, 127);
    EXPECT_EQ(slurp(err),
              "cannot run /no/such/program: " + std::string(std::strerror(ENOENT)) + "\n");
    std::ofstream(path("plain.txt")) << "not a program";
    const ChildEnd plain = runProcess({path("plain.txt")}, {.err = ChildStream::file(err)});
    EXPECT_EQ(plain.exitCode, 127);
    EXPECT_EQ(slurp(err),
              "cannot run " + path("plain.txt") + ": " + std::string(std::strerror(EACCES)) + "\n");
    // A name is looked up in $PATH; one found nowhere is missing.
    EXPECT_EQ(runProcess({"sh", "-c", "exit 5"}).exitCode, 5);
    const ChildEnd unknown =
        runProcess({"clearview-no-such-program"}, {.err = ChildStream::file(err)});
    EXPECT_EQ(unknown.exitCode, 127);
    EXPECT_EQ(slurp(err),
              "cannot run clearview-no-such-program: " + std::string(std::strerror(ENOENT)) + "\n");
    // A stream that cannot be opened is an error here, before anything starts.
    EXPECT_THROW(startProcess({"/bin/true"}, {.err = ChildStream::file(path("no/folder/e.txt"))}),
                 OutputError);
    EXPECT_THROW(startProcess({"/bin/true"}, {.in = ChildStream::file(path("absent.txt"))}),
                 InputError);
}

TEST_F(CoreProcess, PollSaysNothingWhileTheChildRunsThenItsEnd) {
    int fds[2];
    ASSERT_EQ(::pipe2(fds, O_CLOEXEC), 0);
    const pid_t pid =
        startProcess(sh("read line; exit 6"), {.in = ChildStream::descriptor(fds[0])});
    ::close(fds[0]);
    EXPECT_FALSE(pollProcess(pid)) << "it waits for its line";
    EXPECT_FALSE(waitProcessFor(pid, 100ms));
    EXPECT_FALSE(pollProcess(pid));
    ASSERT_EQ(::write(fds[1], "go\n", 3), 3);
    ::close(fds[1]);
    std::optional<ChildEnd> end;
    for (const Clock::time_point until = Clock::now() + 20s;
         !(end = pollProcess(pid)) && Clock::now() < until;)
        std::this_thread::sleep_for(1ms);
    ASSERT_TRUE(end);
    EXPECT_EQ(end->exitCode, 6);
    EXPECT_THROW(pollProcess(pid), Error) << "it has been waited for";
}

TEST_F(CoreProcess, CpuTimeIsTheChilds) {
    const ChildEnd busy = runProcess(sh("i=0; while [ $i -lt 200000 ]; do i=$((i+1)); done"));
    const ChildEnd idle = runProcess({"/bin/sleep", "0.3"});
    EXPECT_EQ(busy.status(), 0);
    EXPECT_GT(busy.cpuSeconds, 0.05);
    EXPECT_LT(idle.cpuSeconds, 0.05);
}

// The child, a sleep, started by a process of ours that then exits: with a parent-death signal
// it ends with its parent, without one it lives on.
TEST_F(CoreProcess, AParentDeathSignalEndsTheChildWithItsParent) {
    for (const int deathSignal : {SIGKILL, 0}) {
        int fds[2];
        ASSERT_EQ(::pipe2(fds, O_CLOEXEC), 0);
        const pid_t parent = ::fork();
        ASSERT_GE(parent, 0);
        if (parent == 0) {
            pid_t child = -1;
            try {
                child = startProcess({"/bin/sleep", "30"}, {.parentDeathSignal = deathSignal});
            } catch (const std::exception&) {
            }
            [[maybe_unused]] const ssize_t n = ::write(fds[1], &child, sizeof child);
            ::_exit(0);
        }
        ::close(fds[1]);
        pid_t child = -1;
        const ssize_t n = ::read(fds[0], &child, sizeof child);
        ::close(fds[0]);
        EXPECT_EQ(waitProcess(parent).exitCode, 0);
        ASSERT_EQ(n, ssize_t(sizeof child));
        ASSERT_GT(child, 0);
        bool gone = false;
        for (const Clock::time_point until = Clock::now() + (deathSignal ? 10s : 500ms);
             !(gone = ended(child)) && Clock::now() < until;)
            std::this_thread::sleep_for(10ms);
        if (!gone)
            ::kill(child, SIGKILL);
        EXPECT_EQ(gone, deathSignal != 0)
            << (deathSignal ? "outlived its parent" : "ended with its parent");
    }
}

}  // namespace
}  // namespace clearview
