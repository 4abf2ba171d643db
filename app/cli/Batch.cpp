#include "app/cli/Batch.h"

#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/common/ExitCodes.h"
#include "app/common/OutputPolicy.h"
#include "core/AtomicFile.h"
#include "core/BoundedFile.h"
#include "core/Error.h"
#include "core/Process.h"

namespace clearview::app {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

// The signal that asked the batch to stop (0: none).
volatile std::sig_atomic_t gStopSignal = 0;

void onStopSignal(int sig) {
    gStopSignal = sig;
}

// A path as the file system names it: absolute, "..", "." and symbolic links of its existing part
// resolved, so that two spellings of one file compare equal.
std::string canonical(const fs::path& p) {
    std::error_code ec;
    const fs::path c = fs::weakly_canonical(p, ec);
    return (ec ? p.lexically_normal() : c).string();
}

// The status of `path` (symbolic links followed): 0, or the errno that stat gave.
int statusOf(const std::string& path, struct stat& st) {
    return ::stat(path.c_str(), &st) == 0 ? 0 : errno;
}

// stat's "there is no such file" (the job says so itself when it runs), as against a path that
// cannot be checked at all.
bool missing(int err) {
    return err == ENOENT || err == ENOTDIR;
}

// A path of a line that cannot be checked: the job's problem.
std::string uncheckable(const std::string& what, const std::string& path, int err) {
    return what + " " + path + " cannot be checked (" + std::strerror(err) + ")";
}

// A regular file at `path` now (the output of a finished job; a folder or device is none).
bool regularFile(const std::string& path, struct stat* st = nullptr) {
    struct stat s {};
    const bool regular = ::stat(path.c_str(), &s) == 0 && S_ISREG(s.st_mode);
    if (st)
        *st = s;
    return regular;
}

std::vector<std::string> splitTabs(const std::string& line) {
    std::vector<std::string> fields;
    std::size_t start = 0;
    while (true) {
        const std::size_t tab = line.find('\t', start);
        fields.push_back(line.substr(start, tab - start));
        if (tab == std::string::npos)
            return fields;
        start = tab + 1;
    }
}

double milliRound(double s) {  // seconds to the millisecond, for the summary
    return std::round(s * 1000) / 1000;
}

// Where the child's messages go: an anonymous file, read once the child has ended.
int anonymousFile() {
    const int fd = memfd_create("clearview-batch-job", MFD_CLOEXEC);
    if (fd < 0)
        throw OutputError(std::string("cannot make a file for a job's messages: ") +
                          std::strerror(errno));
    return fd;
}

std::string readAll(int fd) {
    std::string text;
    char buf[4096];
    lseek(fd, 0, SEEK_SET);
    for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;)
        text.append(buf, std::size_t(n));
    return text;
}

// The message a failed job left: its last "clearview-render: ..." line (main()'s report of the
// error), else its last line.
std::string jobMessage(const std::string& err) {
    std::istringstream in(err);
    std::string line, last, reported;
    const std::string prefix = "clearview-render: ";
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        if (line.empty())
            continue;
        last = line;
        if (line.rfind(prefix, 0) == 0)
            reported = line.substr(prefix.size());
    }
    return reported.empty() ? last : reported;
}

std::string selfExecutable() {
    std::error_code ec;
    const fs::path p = fs::read_symlink("/proc/self/exe", ec);
    if (ec)
        throw InputError("cannot find clearview-render's own executable (/proc/self/exe): " +
                         ec.message());
    return p.string();
}

struct Running {
    BatchJob job;
    bool outputExisted = false;  // and then its identity, to tell a new file from the old one
    struct stat before {};
    pid_t pid = -1;
    int errFd = -1;
    Clock::time_point started;
    bool timedOut = false;
    std::optional<Clock::time_point> terminated;  // when SIGTERM was sent
};

// Starts one job: this executable with the batch's options, the job's input, output and session.
Running startJob(const BatchJob& job, const BatchOptions& o, const std::string& self) {
    std::vector<std::string> args{self};
    args.insert(args.end(), o.jobArgs.begin(), o.jobArgs.end());
    std::error_code ec;
    args.emplace_back(fs::is_directory(job.input, ec) ? "--dicom" : "--volume");
    args.push_back(job.input);
    args.emplace_back("--out");
    args.push_back(job.output);
    if (!job.session.empty()) {
        args.emplace_back("--job-session");
        args.push_back(job.session);
    }

    Running r;
    r.job = job;
    r.outputExisted = ::stat(job.output.c_str(), &r.before) == 0;
    r.errFd = anonymousFile();
    // stdin and stdout /dev/null. The job ends with the batch (SIGTERM: it removes its
    // temporaries), even when the batch is killed outright.
    ProcessOptions options;
    options.err = ChildStream::descriptor(r.errFd);
    options.parentDeathSignal = SIGTERM;
    r.started = Clock::now();
    try {
        r.pid = startProcess(args, options);
    } catch (...) {
        close(r.errFd);
        throw;
    }
    return r;
}

// The job's output was placed while it ran: a regular file that was not there before (or another
// file than the one that was: outputs are replaced whole, by a new file).
bool outputPlaced(const Running& r) {
    struct stat now {};
    if (!regularFile(r.job.output, &now))
        return false;
    return !r.outputExisted || now.st_dev != r.before.st_dev || now.st_ino != r.before.st_ino ||
           now.st_mtim.tv_sec != r.before.st_mtim.tv_sec ||
           now.st_mtim.tv_nsec != r.before.st_mtim.tv_nsec;
}

}  // namespace

std::vector<BatchJob> readBatchList(const std::string& listFile) {
    struct stat st {};
    if (const int err = statusOf(listFile, st); err != 0)
        throw InputError(listFile + (missing(err)
                                         ? std::string(": no such batch list file")
                                         : std::string(": the batch list cannot be read (") +
                                               std::strerror(err) + ")"));
    if (!S_ISREG(st.st_mode))
        throw InputError(listFile + ": the batch list is not a regular file");
    constexpr std::uint64_t kMaxListBytes = std::uint64_t(64) << 20;
    if (std::uint64_t(st.st_size) > kMaxListBytes)
        throw InputError(listFile + ": the batch list is larger than 64 MB");
    // Read through BoundedFile: what is opened is checked again (never a pipe swapped in).
    std::istringstream in(readWholeFile(listFile, "the batch list", kMaxListBytes));
    const fs::path folder = fs::absolute(listFile).parent_path();
    auto resolve = [&folder](const std::string& p) {
        return (fs::path(p).is_absolute() ? fs::path(p) : folder / p).lexically_normal().string();
    };
    std::vector<BatchJob> jobs;
    std::map<std::string, int> outputs;  // canonical output -> line
    std::set<std::string> folders;       // canonical DICOM folders of the list
    // What the batch reads, which no output may be: by canonical path and by identity.
    std::map<std::string, std::pair<int, std::string>> read;  // path -> line, what
    std::map<std::pair<dev_t, ino_t>, std::pair<int, std::string>> readIds;
    auto reads = [&](const std::string& path, int line, const std::string& what) {
        read.emplace(canonical(path), std::pair(line, what));
        struct stat rs {};
        if (::stat(path.c_str(), &rs) == 0 && S_ISREG(rs.st_mode))
            readIds.emplace(std::pair(rs.st_dev, rs.st_ino), std::pair(line, what));
    };
    reads(listFile, 0, "the batch list");
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0)
            line.erase(0, 3);  // a byte-order mark
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        const auto where = [&] { return listFile + " line " + std::to_string(number) + ": "; };
        if (line.find_first_not_of(" \t") == std::string::npos || line[0] == '#')
            continue;
        const std::vector<std::string> f = splitTabs(line);
        if (f.size() < 2 || f.size() > 3)
            throw InputError(where() + "expected INPUT<TAB>OUT.png or INPUT<TAB>OUT.png<TAB>" +
                             "SESSION.json (columns separated by tabs), found " +
                             std::to_string(f.size()) + (f.size() == 1 ? " column" : " columns"));
        for (std::size_t i = 0; i < f.size(); ++i)
            if (f[i].empty())
                throw InputError(where() + "column " + std::to_string(i + 1) + " is empty");
        BatchJob job{number, resolve(f[0]), resolve(f[1]), f.size() > 2 ? resolve(f[2]) : "", ""};
        const auto [it, isNew] = outputs.emplace(canonical(job.output), number);
        if (!isNew)
            throw InputError(where() + "the output " + job.output + " is also the output of line " +
                             std::to_string(it->second));
        // An output that exists must be a file a PNG may replace: a device or a folder is refused
        // now, not "skipped" as done.
        struct stat os {};
        const int outErr = statusOf(job.output, os);
        if (outErr == 0 && !S_ISREG(os.st_mode))
            throw InputError(where() + "the output " + job.output + " is " + fileKind(os.st_mode) +
                             ", not a file an image may be written to");
        struct stat is {};
        const int inErr = statusOf(job.input, is);
        if (inErr == 0 && S_ISDIR(is.st_mode))
            folders.insert(canonical(job.input));
        reads(job.input, number, "the input");
        if (inErr == 0 && S_ISREG(is.st_mode))
            for (const std::string& data : volumeDataFiles(job.input))
                reads(data, number, "a data file of the input");
        if (!job.session.empty())
            reads(job.session, number, "the session");
        // A path that cannot be checked fails its own job, not the list.
        struct stat ss {};
        const int sessionErr = job.session.empty() ? 0 : statusOf(job.session, ss);
        if (!missing(inErr) && inErr != 0)
            job.problem = uncheckable("the input", job.input, inErr);
        else if (!missing(outErr) && outErr != 0)
            job.problem = uncheckable("the output", job.output, outErr);
        else if (!missing(sessionErr) && sessionErr != 0)
            job.problem = uncheckable("the session", job.session, sessionErr);
        jobs.push_back(std::move(job));
    }
    if (jobs.empty())
        throw InputError(listFile + ": the batch list holds no jobs (INPUT<TAB>OUT.png a line)");
    // No output may replace what the batch reads, even with --force.
    for (const BatchJob& j : jobs) {
        const std::string out = canonical(j.output);
        const auto where =
            listFile + " line " + std::to_string(j.line) + ": the output " + j.output;
        const auto refuse = [&](const std::pair<int, std::string>& r) {
            return InputError(where + " is " + r.second +
                              (r.first == 0        ? " itself"
                               : r.first == j.line ? " of this line"
                                                   : " of line " + std::to_string(r.first)));
        };
        if (const auto r = read.find(out); r != read.end())
            throw refuse(r->second);
        struct stat os {};
        if (regularFile(j.output, &os))
            if (const auto r = readIds.find({os.st_dev, os.st_ino}); r != readIds.end())
                throw refuse(r->second);
        for (fs::path p = fs::path(out).parent_path(); !p.empty() && p != p.root_path();
             p = p.parent_path())
            if (folders.count(p.string()))
                throw InputError(where + " lies inside the DICOM folder " + p.string() +
                                 ", which is an input of the list");
    }
    return jobs;
}

std::vector<BatchJob> batchPart(const std::vector<BatchJob>& jobs, int part, int parts) {
    std::vector<BatchJob> mine;
    for (std::size_t i = std::size_t(part - 1); i < jobs.size(); i += std::size_t(parts))
        mine.push_back(jobs[i]);
    return mine;
}

std::pair<int, int> slurmArrayPart() {
    auto number = [](const char* name, bool required) -> long {
        const char* v = std::getenv(name);
        if (!v || !*v) {
            if (required)
                throw UsageError(std::string("--batch-part slurm: ") + name +
                                 " is not set (this is not a task of a Slurm job array)");
            return -1;
        }
        char* end = nullptr;
        const long n = std::strtol(v, &end, 10);
        if (*end != '\0' || n < 0)
            throw UsageError(std::string("--batch-part slurm: ") + name + "=\"" + v +
                             "\" is not a task number");
        return n;
    };
    const long id = number("SLURM_ARRAY_TASK_ID", true);
    const long count = number("SLURM_ARRAY_TASK_COUNT", true);
    const long min = std::max(number("SLURM_ARRAY_TASK_MIN", false), 0L);
    const long step = std::max(number("SLURM_ARRAY_TASK_STEP", false), 1L);
    const long part = (id - min) / step + 1;
    if (count < 1 || part < 1 || part > count)
        throw UsageError("--batch-part slurm: array task " + std::to_string(id) +
                         " is not one of " + std::to_string(count) + " tasks from " +
                         std::to_string(min));
    return {int(part), int(count)};
}

int runBatch(const BatchOptions& o) {
    const Clock::time_point start = Clock::now();
    const std::vector<BatchJob> all = readBatchList(o.listFile);
    const std::vector<BatchJob> jobs = batchPart(all, o.part, o.parts);
    const std::string self = selfExecutable();
    const std::string partName = std::to_string(o.part) + "/" + std::to_string(o.parts);

    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    for (int sig : {SIGINT, SIGTERM, SIGHUP})
        sigaction(sig, &sa, nullptr);

    json failed = json::array(), rendered = json::array();
    int ok = 0, skipped = 0;
    double cpu = 0;
    auto fail = [&](const BatchJob& j, const std::string& error) {
        failed.push_back({{"line", j.line}, {"input", j.input}, {"error", error}});
        std::cerr << "[" << partName << "] line " << j.line << ": FAILED: " << error << "\n";
    };

    std::vector<Running> running;
    std::size_t next = 0;
    bool forwarded = false;
    const auto limit = std::chrono::duration<double>(o.jobTimeoutSeconds);
    while (true) {
        while (!gStopSignal && next < jobs.size() && int(running.size()) < o.parallel) {
            const BatchJob& j = jobs[next++];
            if (!j.problem.empty()) {
                fail(j, j.problem);
                continue;
            }
            if (!o.force && regularFile(j.output)) {
                ++ok;
                ++skipped;
                std::cerr << "[" << partName << "] line " << j.line << ": " << j.output
                          << " exists, skipped\n";
                continue;
            }
            running.push_back(startJob(j, o, self));
        }
        if (running.empty())
            break;
        if (gStopSignal && !forwarded) {
            for (Running& r : running) {
                kill(r.pid, SIGTERM);
                r.terminated = Clock::now();
            }
            forwarded = true;
        }
        const Clock::time_point now = Clock::now();
        for (auto it = running.begin(); it != running.end();) {
            std::optional<ChildEnd> end;
            std::string lost;  // why the job's end cannot be known
            try {
                end = pollProcess(it->pid);
            } catch (const Error& e) {
                lost = e.what();
            }
            if (!end && lost.empty()) {
                if (!it->terminated && now - it->started > limit) {
                    it->timedOut = true;
                    it->terminated = now;
                    kill(it->pid, SIGTERM);
                } else if (it->terminated && now - *it->terminated > std::chrono::seconds(10)) {
                    kill(it->pid, SIGKILL);  // it did not end on SIGTERM
                }
                ++it;
                continue;
            }
            const double wall = std::chrono::duration<double>(now - it->started).count();
            const double jobCpu = end ? end->cpuSeconds : 0;
            cpu += jobCpu;
            const std::string err = readAll(it->errFd);
            close(it->errFd);
            const std::string message = jobMessage(err);
            const BatchJob& j = it->job;
            // Stopped by a signal (the batch's end, its time limit) after its image was placed:
            // the job is done, as a run started again would find it.
            const bool placed = end && (!end->exited() || it->timedOut) && outputPlaced(*it);
            if (!end) {
                fail(j, "lost track of the job: " + lost);
            } else if (it->timedOut && !placed) {
                std::ostringstream s;
                s << "stopped after " << o.jobTimeoutSeconds << " s (--job-timeout)";
                fail(j, s.str());
            } else if (!end->exited() && !placed) {
                fail(j, (gStopSignal ? "interrupted: " : "the renderer stopped on ") +
                            signalName(end->signal) +
                            (message.empty() ? "" : " after: " + message));
            } else if (!placed && end->exitCode != 0) {
                fail(j, message.empty() ? end->describe() : message);
            } else if (!regularFile(j.output)) {
                fail(j, "the renderer ended without writing " + j.output);
            } else {
                ++ok;
                rendered.push_back({{"line", j.line},
                                    {"input", j.input},
                                    {"output", j.output},
                                    {"seconds", milliRound(wall)},
                                    {"cpu_seconds", milliRound(jobCpu)}});
                std::ostringstream s;
                s.precision(3);
                s << "[" << partName << "] line " << j.line << ": wrote " << j.output << " ("
                  << wall << " s" << (placed ? "; stopped after it was placed" : "") << ")\n";
                std::cerr << s.str();
            }
            it = running.erase(it);
        }
        if (!running.empty())
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }

    std::sort(failed.begin(), failed.end(),
              [](const json& a, const json& b) { return a["line"] < b["line"]; });
    std::sort(rendered.begin(), rendered.end(),
              [](const json& a, const json& b) { return a["line"] < b["line"]; });
    json summary;
    summary["list"] = fs::absolute(o.listFile).lexically_normal().string();
    summary["part"] = partName;
    summary["jobs"] = jobs.size();
    summary["ok"] = ok;
    summary["skipped"] = skipped;
    summary["failed"] = failed;
    summary["rendered"] = rendered;
    summary["seconds"] = milliRound(std::chrono::duration<double>(Clock::now() - start).count());
    summary["cpu_seconds"] = milliRound(cpu);
    if (gStopSignal) {
        summary["interrupted"] = true;
        summary["not_run"] = jobs.size() - std::size_t(ok) - failed.size();
    }
    std::cout << summary.dump(2) << std::endl;
    if (gStopSignal) {
        const int sig = gStopSignal;
        signal(sig, SIG_DFL);
        raise(sig);
    }
    return failed.empty() ? kExitSuccess : kExitInput;
}

}  // namespace clearview::app
