#include "core/Process.h"

#include <fcntl.h>
#include <pthread.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

#include "core/Error.h"

extern char** environ;

namespace clearview {

namespace {

using Clock = std::chrono::steady_clock;

const char* const kStreamNames[3] = {"stdin", "stdout", "stderr"};

// The descriptors the child's streams are copied from: this process's, at 3 or above (putting
// one stream in place can then never overwrite the source of another) and close-on-exec; closed
// here once the child is started or could not be.
class Sources {
  public:
    Sources() = default;
    ~Sources() {
        for (const int fd : fd_)
            if (fd >= 0)
                ::close(fd);
    }
    Sources(const Sources&) = delete;
    Sources& operator=(const Sources&) = delete;
    int operator[](int stream) const { return fd_[stream]; }
    void set(int stream, int fd) { fd_[stream] = fd; }

  private:
    int fd_[3] = {-1, -1, -1};
};

// `fd` moved to 3 or above, close-on-exec (-1 and errno when that fails; `fd` is closed).
int aboveStandardStreams(int fd) {
    if (fd < 0 || fd > 2)
        return fd;
    const int moved = ::fcntl(fd, F_DUPFD_CLOEXEC, 3);
    const int err = errno;
    ::close(fd);
    errno = err;
    return moved;
}

int openSource(const ChildStream& s, int stream, const std::string& program) {
    const bool input = stream == 0;
    int fd = -1;
    switch (s.kind()) {
        case ChildStream::Kind::Null:
            fd = ::open("/dev/null", O_RDWR | O_CLOEXEC);
            break;
        case ChildStream::Kind::File:
            fd = input ? ::open(s.path().c_str(), O_RDONLY | O_CLOEXEC)
                       : ::open(s.path().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
            break;
        case ChildStream::Kind::Append:
            fd = input ? ::open(s.path().c_str(), O_RDONLY | O_CLOEXEC)
                       : ::open(s.path().c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
            break;
        case ChildStream::Kind::Descriptor:
            fd = ::fcntl(s.fd(), F_DUPFD_CLOEXEC, 3);
            break;
    }
    fd = aboveStandardStreams(fd);
    if (fd >= 0)
        return fd;
    const std::string reason = std::strerror(errno);
    const std::string what = std::string(" for the ") + kStreamNames[stream] + " of " + program;
    if (s.kind() == ChildStream::Kind::Descriptor)
        throw Error("cannot use descriptor " + std::to_string(s.fd()) + what + ": " + reason);
    const std::string path = s.kind() == ChildStream::Kind::Null ? "/dev/null" : s.path();
    // A file read is an input, a file written an output (docs/CLI.md, Exit status).
    if (input)
        throw InputError("cannot open " + path + what + ": " + reason);
    throw OutputError("cannot open " + path + what + ": " + reason);
}

// argv[0] as exec is to find it: a name without '/' looked up in $PATH as execvp would (the first
// executable regular file); empty when it is found nowhere.
std::string programPath(const std::string& name) {
    if (name.find('/') != std::string::npos)
        return name;
    const char* path = std::getenv("PATH");
    const std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
    for (std::size_t start = 0; start <= dirs.size();) {
        std::size_t end = dirs.find(':', start);
        if (end == std::string::npos)
            end = dirs.size();
        const std::string dir = end > start ? dirs.substr(start, end - start) : ".";
        std::string candidate = dir + "/" + name;
        struct stat st {};
        if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
            ::access(candidate.c_str(), X_OK) == 0)
            return candidate;
        start = end + 1;
    }
    return {};
}

// The errors setting up a child and exec may give, with their text, taken before fork (strerror
// is not async-signal-safe).
const std::vector<std::pair<int, std::string>>& errorTexts() {
    static const std::vector<std::pair<int, std::string>> texts = [] {
        std::vector<std::pair<int, std::string>> t;
        for (const int e : {E2BIG,  EACCES, EAGAIN,  EBADF,   EBUSY,   EFAULT, EINTR,
                            EINVAL, EIO,    EISDIR,  ELIBBAD, ELOOP,   EMFILE, ENAMETOOLONG,
                            ENFILE, ENOENT, ENOEXEC, ENOMEM,  ENOTDIR, EPERM,  ETXTBSY})
            t.emplace_back(e, std::strerror(e));
        return t;
    }();
    return texts;
}

struct Limit {
    int resource;
    rlimit value;
};

// The limit to set: `bytes`, but never above this process's hard limit (which only root could
// raise), as soft and hard limit (as the shell's ulimit sets them).
Limit limitOf(int resource, std::uint64_t bytes) {
    rlimit now{};
    ::getrlimit(resource, &now);
    rlim_t v = bytes >= std::uint64_t(RLIM_INFINITY) ? RLIM_INFINITY : rlim_t(bytes);
    v = std::min(v, now.rlim_max);
    return {resource, {v, v}};
}

// All the child uses between fork and exec, made before fork.
struct Prepared {
    std::string path;  // empty: not found in $PATH
    std::vector<std::string> args;
    std::vector<char*> argv;
    std::vector<std::string> environment;
    std::vector<char*> envpOwn;
    char** envp = nullptr;
    std::vector<Limit> limits;
    int deathSignal = 0;
    pid_t parent = 0;
    std::string runPrefix, setUpPrefix;  // "cannot run PROGRAM: ", "cannot set up PROGRAM: "
    const std::vector<std::pair<int, std::string>>* texts = nullptr;
    std::vector<char> line;  // where the child writes its message
};

void append(char*& at, const char* end, const char* text, std::size_t n) {
    n = std::min(n, std::size_t(end - at));
    std::memcpy(at, text, n);
    at += n;
}

// Writes "PREFIX REASON\n" to stderr and exits with 127. Async-signal-safe: the texts were made
// before fork, an unknown errno is written as its number.
[[noreturn]] void failInChild(Prepared& p, const std::string& prefix, int err) {
    char* at = p.line.data();
    const char* end = at + p.line.size();
    append(at, end, prefix.data(), prefix.size());
    const std::string* text = nullptr;
    for (const auto& [e, t] : *p.texts)
        if (e == err)
            text = &t;
    if (text) {
        append(at, end, text->data(), text->size());
    } else {
        const char kError[] = "error ";
        append(at, end, kError, sizeof kError - 1);
        char digits[16];
        int n = 0;
        for (unsigned v = unsigned(err < 0 ? 0 : err); n == 0 || v > 0; v /= 10)
            digits[n++] = char('0' + v % 10);
        while (n > 0)
            append(at, end, &digits[--n], 1);
    }
    append(at, end, "\n", 1);
    const char* begin = p.line.data();
    while (begin < at) {
        const ssize_t w = ::write(STDERR_FILENO, begin, std::size_t(at - begin));
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            break;
        begin += w;
    }
    ::_exit(127);
}

// The child, from fork to exec: async-signal-safe calls only.
[[noreturn]] void inChild(Prepared& p, const Sources& sources) {
    for (int stream = 0; stream < 3; ++stream)
        if (::dup2(sources[stream], stream) < 0)
            failInChild(p, p.setUpPrefix, errno);
    if (p.deathSignal != 0) {
        if (::prctl(PR_SET_PDEATHSIG, p.deathSignal) != 0)
            failInChild(p, p.setUpPrefix, errno);
        if (::getppid() != p.parent)
            ::_exit(127);  // the parent went before the signal was asked for
    }
    for (const Limit& l : p.limits)
        if (::setrlimit(l.resource, &l.value) != 0)
            failInChild(p, p.setUpPrefix, errno);
    // Signals are blocked since before fork. A handler of the parent must not run here: back to
    // the default before they are let through, so that one pending (the parent-death signal)
    // acts as it would after exec.
    for (int sig = 1; sig < NSIG; ++sig) {
        struct sigaction sa {};
        if (::sigaction(sig, nullptr, &sa) == 0 && sa.sa_handler != SIG_DFL &&
            sa.sa_handler != SIG_IGN) {
            struct sigaction dfl {};
            dfl.sa_handler = SIG_DFL;
            ::sigaction(sig, &dfl, nullptr);
        }
    }
    sigset_t none;
    ::sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (p.path.empty())
        failInChild(p, p.runPrefix, ENOENT);
    ::execve(p.path.c_str(), p.argv.data(), p.envp);
    failInChild(p, p.runPrefix, errno);
}

double seconds(const timeval& t) {
    return double(t.tv_sec) + double(t.tv_usec) * 1e-6;
}

std::optional<ChildEnd> reap(pid_t pid, int flags) {
    int status = 0;
    rusage ru{};
    pid_t done;
    do
        done = ::wait4(pid, &status, flags, &ru);
    while (done < 0 && errno == EINTR);
    if (done < 0) {
        const int err = errno;
        throw Error("cannot wait for process " + std::to_string(pid) + ": " + std::strerror(err));
    }
    if (done == 0)
        return std::nullopt;
    ChildEnd end;
    if (WIFSIGNALED(status))
        end.signal = WTERMSIG(status);
    else
        end.exitCode = WEXITSTATUS(status);
    end.peakRssKb = ru.ru_maxrss;
    end.cpuSeconds = seconds(ru.ru_utime) + seconds(ru.ru_stime);
    return end;
}

}  // namespace

std::string ChildEnd::describe() const {
    return signal != 0 ? signalName(signal) : "exit status " + std::to_string(exitCode);
}

std::string signalName(int sig) {
    const char* d = ::strsignal(sig);
    return "signal " + std::to_string(sig) + (d ? std::string(" (") + d + ")" : "");
}

pid_t startProcess(const std::vector<std::string>& argv, const ProcessOptions& options) {
    if (argv.empty() || argv[0].empty())
        throw std::invalid_argument("startProcess: no program to run");
    const std::string& program = argv[0];
    Prepared p;
    p.path = programPath(program);
    p.args = argv;
    for (std::string& a : p.args)
        p.argv.push_back(a.data());
    p.argv.push_back(nullptr);

    if (options.environment.empty()) {
        p.envp = environ;
    } else {
        std::set<std::string> names;
        for (const std::string& e : options.environment) {
            const std::size_t eq = e.find('=');
            if (eq == 0 || eq == std::string::npos)
                throw std::invalid_argument("startProcess: the environment entry \"" + e +
                                            "\" is not NAME=value");
            names.insert(e.substr(0, eq));
        }
        for (char** e = environ; e && *e; ++e) {
            const std::string entry = *e;
            if (!names.count(entry.substr(0, entry.find('='))))
                p.environment.push_back(entry);
        }
        p.environment.insert(p.environment.end(), options.environment.begin(),
                             options.environment.end());
        for (std::string& e : p.environment)
            p.envpOwn.push_back(e.data());
        p.envpOwn.push_back(nullptr);
        p.envp = p.envpOwn.data();
    }

    if (options.addressSpaceBytes)
        p.limits.push_back(limitOf(RLIMIT_AS, *options.addressSpaceBytes));
    if (options.fileSizeBytes)
        p.limits.push_back(limitOf(RLIMIT_FSIZE, *options.fileSizeBytes));
    p.deathSignal = options.parentDeathSignal;
    p.parent = ::getpid();
    p.runPrefix = "cannot run " + program + ": ";
    p.setUpPrefix = "cannot set up " + program + ": ";
    p.texts = &errorTexts();
    std::size_t longest = 0;
    for (const auto& [e, t] : *p.texts)
        longest = std::max(longest, t.size());
    p.line.resize(std::max(p.runPrefix.size(), p.setUpPrefix.size()) + longest + 32);

    Sources sources;
    const ChildStream* streams[3] = {&options.in, &options.out, &options.err};
    for (int stream = 0; stream < 3; ++stream)
        sources.set(stream, openSource(*streams[stream], stream, program));

    // Every signal blocked across fork (the child lets them through once its handlers are reset).
    sigset_t all, old;
    ::sigfillset(&all);
    ::pthread_sigmask(SIG_SETMASK, &all, &old);
    const pid_t pid = ::fork();
    if (pid == 0)
        inChild(p, sources);
    const int err = errno;
    ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
    // Error, not one of its kinds: the machine has no process or memory to spare, which is
    // neither the input's fault nor an output's; the caller knows what the child was for.
    if (pid < 0)
        throw Error("cannot start " + program + ": " + std::strerror(err));
    return pid;
}

ChildEnd waitProcess(pid_t pid) {
    return *reap(pid, 0);
}

std::optional<ChildEnd> pollProcess(pid_t pid) {
    return reap(pid, WNOHANG);
}

std::optional<ChildEnd> waitProcessFor(pid_t pid, std::chrono::milliseconds within) {
    const Clock::time_point until = Clock::now() + within;
    std::chrono::microseconds step(500);
    while (true) {
        if (std::optional<ChildEnd> end = pollProcess(pid))
            return end;
        const Clock::time_point now = Clock::now();
        if (now >= until)
            return std::nullopt;
        std::this_thread::sleep_for(std::min<Clock::duration>(step, until - now));
        step = std::min(step * 2, std::chrono::microseconds(10000));
    }
}

ChildEnd stopProcess(pid_t pid, std::chrono::milliseconds grace) {
    ::kill(pid, SIGTERM);
    ::kill(pid, SIGCONT);
    if (std::optional<ChildEnd> end = waitProcessFor(pid, grace))
        return *end;
    ::kill(pid, SIGKILL);  // it did not end on SIGTERM
    return waitProcess(pid);
}

ChildEnd runProcess(const std::vector<std::string>& argv, const ProcessOptions& options,
                    std::optional<std::chrono::milliseconds> timeLimit,
                    std::chrono::milliseconds grace) {
    const pid_t pid = startProcess(argv, options);
    if (!timeLimit)
        return waitProcess(pid);
    if (std::optional<ChildEnd> end = waitProcessFor(pid, *timeLimit))
        return *end;
    ChildEnd end = stopProcess(pid, grace);
    end.timedOut = true;
    return end;
}

}  // namespace clearview
