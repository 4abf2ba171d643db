// Child processes: a program started with its standard streams, environment and resource limits
// set, and waited for (its exit status or signal, its peak memory and CPU time). Batch jobs, the
// servers the tests start and the CLI the tests run all go through here.
//
// Everything the child needs (argv, envp, the program's path, the opened files, the messages it
// may have to write) is prepared before fork; between fork and exec the child makes only
// async-signal-safe calls. All signals are blocked across fork, and the child resets caught
// signals to their default and empties its signal mask before exec, so no handler of this process
// runs in the child and a parent-death signal cannot be lost. A child that cannot be set up or
// whose exec fails writes one line to its stderr ("cannot run PROGRAM: No such file or
// directory") and exits with 127, as a shell does.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace clearview {

// Where one standard stream of a child goes.
class ChildStream {
  public:
    enum class Kind { Null, File, Append, Descriptor };

    // /dev/null (the default).
    ChildStream() = default;
    static ChildStream null() { return {}; }
    // A file: for stdout and stderr created (mode 0644) or truncated; for stdin opened to read.
    static ChildStream file(std::string path) { return {Kind::File, std::move(path), -1}; }
    // A file created (mode 0644) or appended to: every write goes to its end.
    static ChildStream appendTo(std::string path) { return {Kind::Append, std::move(path), -1}; }
    // A descriptor of this process (a pipe, a memfd), which stays open here.
    static ChildStream descriptor(int fd) { return {Kind::Descriptor, {}, fd}; }

    Kind kind() const { return kind_; }
    const std::string& path() const { return path_; }  // File, Append
    int fd() const { return fd_; }                     // Descriptor

  private:
    ChildStream(Kind kind, std::string path, int fd)
        : kind_(kind), path_(std::move(path)), fd_(fd) {}
    Kind kind_ = Kind::Null;
    std::string path_;
    int fd_ = -1;
};

// Every member has an initialiser, so that a designated initialiser may leave any out (GCC 12
// warns of those without one: -Wmissing-field-initializers).
struct ProcessOptions {
    ChildStream in = {}, out = {}, err = {};
    // "NAME=value" entries added to this process's environment for the child (one with the name
    // of an entry there replaces it).
    std::vector<std::string> environment = {};
    // Resource limits of the child, soft and hard (never above this process's hard limit):
    std::optional<std::uint64_t> addressSpaceBytes = {};  // RLIMIT_AS: allocations beyond it fail
    std::optional<std::uint64_t> fileSizeBytes = {};  // RLIMIT_FSIZE: SIGXFSZ, or EFBIG if ignored
    // A signal the child gets when its parent goes (PR_SET_PDEATHSIG; 0: none). Linux sends it
    // when the thread that started the child ends, so start such children from a thread that
    // lives as long as they should. A child whose parent has already gone exits with 127.
    int parentDeathSignal = 0;
};

// How a child ended, with what it used.
struct ChildEnd {
    int exitCode = -1;      // its exit status when it exited, else -1
    int signal = 0;         // the signal that ended it, else 0
    bool timedOut = false;  // runProcess(): stopped at its time limit
    long peakRssKb = 0;     // its peak resident memory, KiB (ru_maxrss)
    double cpuSeconds = 0;  // user and system time

    bool exited() const { return signal == 0; }
    // The shell's convention: the exit status, or 128 + the signal.
    int status() const { return signal != 0 ? 128 + signal : exitCode; }
    // "exit status 3", "signal 11 (Segmentation fault)".
    std::string describe() const;
};

// "signal 15 (Terminated)".
std::string signalName(int sig);

// Starts argv[0] (a path, or a name looked up in $PATH) with `argv` as its arguments and returns
// its pid; the caller waits for it (waitProcess, pollProcess, stopProcess). Throws OutputError
// (InputError for stdin) naming a file that cannot be opened for a stream, Error for a descriptor
// that is not open, and Error when the process cannot be made (fork fails: too many processes, no
// memory).
pid_t startProcess(const std::vector<std::string>& argv, const ProcessOptions& options = {});

// Waits for the child to end. Throws Error when `pid` is no child of this process that is still
// to be waited for.
ChildEnd waitProcess(pid_t pid);

// The child's end if it has ended (it is then waited for), nullopt while it runs. Throws as
// waitProcess.
std::optional<ChildEnd> pollProcess(pid_t pid);

// Waits at most `within` (checking every few milliseconds); nullopt if it still runs.
std::optional<ChildEnd> waitProcessFor(pid_t pid, std::chrono::milliseconds within);

// Asks the child to end (SIGTERM, with SIGCONT so that a stopped child can act on it), and kills
// it (SIGKILL) if it has not ended within `grace`; returns its end.
ChildEnd stopProcess(pid_t pid, std::chrono::milliseconds grace = std::chrono::seconds(10));

// startProcess, then waitProcess; with a time limit, a child still running at it is stopped
// (stopProcess with `grace`) and its end says timedOut.
ChildEnd runProcess(const std::vector<std::string>& argv, const ProcessOptions& options = {},
                    std::optional<std::chrono::milliseconds> timeLimit = std::nullopt,
                    std::chrono::milliseconds grace = std::chrono::seconds(10));

}  // namespace clearview
