#include "core/AtomicFile.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <sys/mman.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>

#include "core/Error.h"

namespace clearview {

namespace fs = std::filesystem;

namespace {

std::string why(int error) {
    return std::strerror(error);
}

// ---- Staging folders known to the signal handler (fixed slots: no allocation in the handler).

constexpr int kSlots = 64;
struct Slot {
    std::atomic<int> state{0};  // 0 free, 1 being filled, 2 holds a staging folder
    char path[4096] = {};
};
Slot gSlots[kSlots];
std::atomic<int> gCommitting{0};
std::atomic<int> gPendingSignal{0};

int registerFolder(const std::string& path) {
    if (path.size() >= sizeof gSlots[0].path)
        return -1;
    for (int i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (!gSlots[i].state.compare_exchange_strong(expected, 1))
            continue;
        std::memcpy(gSlots[i].path, path.c_str(), path.size() + 1);
        gSlots[i].state.store(2);
        return i;
    }
    return -1;  // only the signal handler misses it; the destructor still removes it
}

void unregisterFolder(int slot) {
    if (slot >= 0)
        gSlots[slot].state.store(0);
}

// Async-signal-safe: a staging folder holds plain files only.
void removeFolderNow(const char* path) {
    const int fd = ::open(path, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return;
    alignas(8) char buffer[4096];
    for (;;) {
        const long n = ::syscall(SYS_getdents64, fd, buffer, sizeof buffer);
        if (n <= 0)
            break;
        for (long off = 0; off < n;) {
            // struct linux_dirent64: ino (8), off (8), reclen (2), type (1), name
            unsigned short reclen;
            std::memcpy(&reclen, buffer + off + 16, sizeof reclen);
            const char* name = buffer + off + 19;
            if (std::strcmp(name, ".") != 0 && std::strcmp(name, "..") != 0)
                ::unlinkat(fd, name, 0);
            off += reclen;
        }
    }
    ::close(fd);
    ::rmdir(path);
}

// A staging folder and the files in it; anything else found there (a folder) stays, and so
// does the staging folder then: what is not ours is never removed.
bool removeStagingFolder(const std::string& path) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(path, ec))
        if (!e.is_directory(ec) || e.is_symlink(ec))
            fs::remove(e.path(), ec);
    return fs::remove(path, ec) && !ec;
}

void removeAllRegistered() {
    for (Slot& s : gSlots)
        if (s.state.load() == 2)
            removeFolderNow(s.path);
}

bool isCrash(int sig) {
    return sig == SIGSEGV || sig == SIGBUS || sig == SIGFPE || sig == SIGILL || sig == SIGABRT;
}

void onSignal(int sig) {
    if (!isCrash(sig) &&
        gCommitting.load() > 0) {  // the commit finishes (all or none), then the signal acts
        gPendingSignal.store(sig);
        return;
    }
    removeAllRegistered();
    ::signal(sig, SIG_DFL);
    ::raise(sig);
}

// While a commit moves files into place, a termination signal waits for it.
class CommitGuard {
  public:
    CommitGuard() { gCommitting.fetch_add(1); }
    ~CommitGuard() {
        if (gCommitting.fetch_sub(1) == 1)
            if (const int sig = gPendingSignal.exchange(0))
                onSignal(sig);
    }
};

// ---- Unnamed temporaries (O_TMPFILE): their /proc/self/fd paths, so that writeFileAtomic knows
// a path stage() returned.

std::mutex gUnnamedMutex;
std::set<std::string> gUnnamed;

std::string procPath(int fd) {
    return "/proc/self/fd/" + std::to_string(fd);
}

bool isUnnamedTemporary(const std::string& path) {
    const std::lock_guard<std::mutex> lock(gUnnamedMutex);
    return gUnnamed.count(path) > 0;
}

// An unnamed file in `folder`, open for writing, or -1 where the file system (or a missing /proc,
// through which writers open it and commit() names it) does not allow one: then the caller uses
// a named temporary, and a failure to create one says why.
int unnamedFile(const std::string& folder) {
    static const bool proc = ::access("/proc/self/fd", X_OK) == 0;
    if (!proc)
        return -1;
    return ::open(folder.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
}

// ---- Targets

mode_t currentUmask() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("Umask:", 0) == 0)
            return mode_t(std::strtoul(line.c_str() + 6, nullptr, 8));
    return 022;
}

bool inside(const fs::path& p, const fs::path& root) {
    auto a = p.begin(), b = root.begin();
    for (; b != root.end(); ++a, ++b) {
        if (b->empty() && std::next(b) == root.end())
            return true;  // a trailing separator
        if (a == p.end() || *a != *b)
            return false;
    }
    return true;
}

struct Target {
    std::string path;    // absolute, the folder's and the file's symbolic links resolved
    std::string folder;  // its folder
    bool exists = false;
    struct stat st {};
};

Target resolve(const std::string& target) {
    if (target.empty())
        throw OutputError("an output file name is empty");
    std::error_code ec;
    const fs::path abs = fs::absolute(target, ec);
    if (ec)
        throw OutputError(target + ": not a usable file name (" + ec.message() + ")");
    const fs::path name = abs.filename();
    if (name.empty() || name == "." || name == "..")
        throw OutputError(target + ": names a folder; give a file name");
    const fs::path folder = abs.parent_path();
    struct stat fst {};
    if (::stat(folder.c_str(), &fst) != 0 || !S_ISDIR(fst.st_mode))
        throw OutputError(target + ": the folder " + folder.string() + " does not exist");
    const fs::path realFolder = fs::canonical(folder, ec);
    if (ec)
        throw OutputError(target + ": the folder " + folder.string() + " cannot be used (" +
                          ec.message() + ")");
    Target t;
    fs::path p = realFolder / name;
    struct stat lst {};
    if (::lstat(p.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode)) {
        // A link is followed: the file it names is the one written (and checked).
        const fs::path real = fs::canonical(p, ec);
        if (ec)
            throw OutputError(target + ": is a symbolic link to a file that does not exist");
        p = real;
    }
    t.path = p.string();
    t.folder = p.parent_path().string();
    t.exists = ::stat(t.path.c_str(), &t.st) == 0;
    return t;
}

// The checks every output passes; `protect` resolved once per OutputFiles.
struct ResolvedProtection {
    struct File {
        std::string path, what;
        bool known = false;
        dev_t dev = 0;
        ino_t ino = 0;
    };
    std::vector<File> files;
    std::vector<std::pair<fs::path, std::string>> folders;
};

ResolvedProtection resolveProtection(const ProtectedPaths& p) {
    ResolvedProtection r;
    std::error_code ec;
    for (const ProtectedPath& f : p.files) {
        if (f.path.empty())
            continue;
        ResolvedProtection::File rf;
        rf.what = f.what;
        rf.path = fs::weakly_canonical(fs::absolute(f.path, ec), ec).string();
        struct stat st {};
        if (::stat(f.path.c_str(), &st) == 0) {
            rf.known = true;
            rf.dev = st.st_dev;
            rf.ino = st.st_ino;
        }
        r.files.push_back(rf);
    }
    for (const ProtectedPath& f : p.folders) {
        if (f.path.empty())
            continue;
        const fs::path c = fs::weakly_canonical(fs::absolute(f.path, ec), ec);
        r.folders.emplace_back(c, f.what);
    }
    return r;
}

void checkProtected(const std::string& target, const std::string& path, const struct stat* st,
                    const ResolvedProtection& p) {
    for (const auto& f : p.files)
        if (f.path == path || (st && f.known && f.dev == st->st_dev && f.ino == st->st_ino))
            throw OutputError(target + ": is " + (f.what.empty() ? "an input" : f.what) +
                              " of this run; refusing to write over it");
    for (const auto& [folder, what] : p.folders)
        if (inside(fs::path(path), folder))
            throw OutputError(target + ": refusing to write into " +
                              (what.empty() ? "the input folder" : what) + " " + folder.string() +
                              ", which this run reads");
}

Target checkTarget(const std::string& target, bool overwrite, const ResolvedProtection& p) {
    Target t = resolve(target);
    if (t.exists && !S_ISREG(t.st.st_mode))
        throw OutputError(target + ": is " + fileKind(t.st.st_mode) +
                          ", not a regular file; refusing to write onto it");
    checkProtected(target, t.path, t.exists ? &t.st : nullptr, p);
    if (t.exists && !overwrite)
        throw OutputError(target + ": the file exists already (use --force to replace it)");
    return t;
}

void writeAll(int fd, std::string_view bytes, const std::string& what) {
    const char* p = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            const int e = n < 0 ? errno : EIO;
            ::close(fd);
            throw OutputError(what + ": writing failed (" + why(e) + ")");
        }
        p += n;
        left -= std::size_t(n);
    }
    if (::close(fd) != 0)
        throw OutputError(what + ": writing failed (" + why(errno) + ")");
}

bool insideOwnStagingFolder(const std::string& path) {
    const std::string folder = fs::path(path).parent_path().filename().string();
    const std::string own = std::string(kTemporaryPrefix) + std::to_string(::getpid()) + "-";
    return folder.rfind(own, 0) == 0;
}

// The bytes straight into a temporary of this process (truncated first). /proc/self/fd/N is a
// link by nature: O_NOFOLLOW only for a named one.
void writeTemporary(const std::string& path, std::string_view bytes) {
    const int flags =
        O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | (isUnnamedTemporary(path) ? 0 : O_NOFOLLOW);
    const int fd = ::open(path.c_str(), flags, 0666);
    if (fd < 0)
        throw OutputError(path + ": cannot create the file (" + why(errno) + ")");
    writeAll(fd, bytes, path);
}

bool unsupported(int e) {
    return e == EINVAL || e == ENOSYS || e == EOPNOTSUPP || e == EPERM;
}

void syncFolder(const std::string& folder) {
    const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
        ::fsync(fd);
        ::close(fd);
    }
}

}  // namespace

// ---- OutputFiles

OutputFiles::OutputFiles(bool overwrite, ProtectedPaths protect)
    : overwrite_(overwrite), protect_(std::move(protect)) {}

OutputFiles::~OutputFiles() {
    discard();
}

std::vector<std::string> OutputFiles::targets() const {
    std::vector<std::string> out;
    for (const Output& o : outputs_)
        out.push_back(o.target);
    return out;
}

std::string OutputFiles::stagingFolder(const std::string& folder, const std::string& target) {
    if (const auto it = staging_.find(folder); it != staging_.end())
        return it->second;
    std::string tmpl =
        folder + "/" + std::string(kTemporaryPrefix) + std::to_string(::getpid()) + "-XXXXXX";
    if (!::mkdtemp(tmpl.data()))
        throw OutputError(target + ": cannot create a file in the folder " + folder + " (" +
                          why(errno) + ")");
    slots_.push_back(registerFolder(tmpl));
    staging_[folder] = tmpl;
    return tmpl;
}

std::string OutputFiles::stage(const std::string& target, const std::string& what) {
    if (committed_)
        throw OutputError(target + ": the outputs of this run are already written");
    const Target t = checkTarget(target, overwrite_, resolveProtection(protect_));
    for (const Output& o : outputs_)
        if (o.resolved == t.path ||
            (t.exists && o.existed && o.dev == t.st.st_dev && o.ino == t.st.st_ino))
            throw OutputError(target + ": is named by two outputs of this run (" +
                              (o.what.empty() ? o.target : o.what) + " and " +
                              (what.empty() ? target : what) + ")");
    Output o;
    o.target = target;
    o.resolved = t.path;
    o.what = what;
    o.existed = t.exists;
    o.dev = t.st.st_dev;
    o.ino = t.st.st_ino;
    o.mode = t.exists ? (t.st.st_mode & 0777) : (0666 & ~currentUmask());
    if (std::find(swept_.begin(), swept_.end(), t.folder) == swept_.end()) {
        removeStaleTemporaries(t.folder);
        swept_.push_back(t.folder);
    }
    o.fd = unnamedFile(t.folder);
    if (o.fd >= 0) {
        o.staged = procPath(o.fd);
        const std::lock_guard<std::mutex> lock(gUnnamedMutex);
        gUnnamed.insert(o.staged);
    } else {
        // A short name whatever the target's length; the extension kept for writers that look
        // at it.
        std::string ext = fs::path(t.path).extension().string();
        if (ext.size() > 16)
            ext.clear();
        o.staged = stagingFolder(t.folder, target) + "/" + std::to_string(outputs_.size()) + ext;
    }
    outputs_.push_back(o);
    return o.staged;
}

void OutputFiles::write(const std::string& target,
                        const std::function<void(const std::string&)>& writer) {
    Output* found = nullptr;
    for (Output& o : outputs_)
        if (o.target == target)
            found = &o;
    if (!found)
        throw OutputError(target + ": not staged");
    const std::string staged = found->staged;
    auto named = [&](std::string message) {
        // The user knows the file by its name, not by its temporary's.
        for (std::size_t at; (at = message.find(staged)) != std::string::npos;)
            message.replace(at, staged.size(), target);
        return message;
    };
    try {
        found->written = false;
        writer(staged);
        found->written = true;
    } catch (const InputError& e) {
        throw InputError(named(e.what()));
    } catch (const OutputError& e) {
        throw OutputError(named(e.what()));
    } catch (const GraphicsError& e) {
        throw GraphicsError(named(e.what()));
    } catch (const UsageError& e) {
        throw UsageError(named(e.what()));
    } catch (const Cancelled&) {
        throw;
    } catch (const std::exception& e) {
        throw OutputError(target + ": " + named(e.what()));
    }
}

void OutputFiles::commit() {
    if (committed_)
        return;
    // Every output complete and on disk before any becomes visible.
    std::vector<struct stat> staged(outputs_.size());
    for (std::size_t i = 0; i < outputs_.size(); ++i) {
        Output& o = outputs_[i];
        if (!o.written)
            throw OutputError(o.target + ": the output was not written");
        const int fd =
            o.fd >= 0 ? o.fd : ::open(o.staged.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
        if (fd < 0)
            throw OutputError(o.target + ": the output was not written");
        const bool ok = ::fstat(fd, &staged[i]) == 0 && S_ISREG(staged[i].st_mode);
        const int synced = ok ? ::fsync(fd) : 0;
        const int syncError = errno;
        ::fchmod(fd, o.mode);
        if (fd != o.fd)
            ::close(fd);
        if (!ok)
            throw OutputError(o.target + ": the output was not written as a file");
        if (synced != 0 && syncError != EINVAL)
            throw OutputError(o.target + ": writing failed (" + why(syncError) + ")");
    }
    const ResolvedProtection protect = resolveProtection(protect_);

    enum class How { Created, Exchanged, BackedUp, Replaced };
    struct Placed {
        std::size_t index;
        How how;
        std::string backup;
    };
    std::vector<Placed> placed;
    auto rollback = [&]() noexcept {
        for (std::size_t k = placed.size(); k-- > 0;) {  // the last placed first
            const Placed& p = placed[k];
            const Output& o = outputs_[p.index];
            switch (p.how) {
                case How::Exchanged:
                    ::renameat2(AT_FDCWD, o.staged.c_str(), AT_FDCWD, o.resolved.c_str(),
                                RENAME_EXCHANGE);
                    break;
                case How::BackedUp:
                    ::rename(p.backup.c_str(), o.resolved.c_str());
                    break;
                case How::Created:
                case How::Replaced: {
                    struct stat now {};
                    if (::lstat(o.resolved.c_str(), &now) == 0 &&
                        now.st_dev == staged[p.index].st_dev &&
                        now.st_ino == staged[p.index].st_ino)
                        ::unlink(o.resolved.c_str());
                    break;
                }
            }
        }
    };
    auto exists = [](const Output& o) {
        return OutputError(
            o.target +
            ": the file exists already (written meanwhile by another program; use --force to "
            "replace it)");
    };
    // Replaces an existing target without renameat2: refused unless it is a regular file; the old
    // file is kept as a hard link until the run has placed everything.
    auto replaceByRename = [&](std::size_t i) {
        const Output& o = outputs_[i];
        struct stat old {};
        if (::lstat(o.resolved.c_str(), &old) == 0) {
            if (!S_ISREG(old.st_mode))
                throw OutputError(o.target + ": is " + fileKind(old.st_mode) +
                                  ", not a regular file; refusing to write onto it");
            checkProtected(o.target, o.resolved, &old, protect);
        }
        const std::string backup = o.staged + ".old";
        const bool backedUp = ::link(o.resolved.c_str(), backup.c_str()) == 0;
        if (::rename(o.staged.c_str(), o.resolved.c_str()) != 0)
            throw OutputError(o.target + ": cannot move the finished file into place (" +
                              why(errno) + ")");
        placed.push_back({i, backedUp ? How::BackedUp : How::Replaced, backup});
    };

    CommitGuard guard;
    try {
        for (std::size_t i = 0; i < outputs_.size(); ++i) {
            Output& o = outputs_[i];
            if (o.fd >= 0 && o.staged == procPath(o.fd)) {
                // An unnamed file gets its name by an exclusive link; to replace a file it is
                // given a name in a staging folder first, and then goes the way of named ones.
                if (::linkat(AT_FDCWD, o.staged.c_str(), AT_FDCWD, o.resolved.c_str(),
                             AT_SYMLINK_FOLLOW) == 0) {
                    placed.push_back({i, How::Created, {}});
                    continue;
                }
                if (errno == EEXIST && !overwrite_)
                    throw exists(o);
                nameUnnamed(o, i);
            }
            if (::renameat2(AT_FDCWD, o.staged.c_str(), AT_FDCWD, o.resolved.c_str(),
                            RENAME_NOREPLACE) == 0) {
                placed.push_back({i, How::Created, {}});
                continue;
            }
            const int e = errno;
            if (e == EEXIST) {
                if (!overwrite_)
                    throw exists(o);
                if (::renameat2(AT_FDCWD, o.staged.c_str(), AT_FDCWD, o.resolved.c_str(),
                                RENAME_EXCHANGE) == 0) {
                    // The replaced entry now lies at the staged path: it must have been a regular
                    // file and no input, else it goes back.
                    placed.push_back({i, How::Exchanged, {}});
                    struct stat old {};
                    if (::lstat(o.staged.c_str(), &old) != 0 || !S_ISREG(old.st_mode))
                        throw OutputError(o.target + ": is " + fileKind(old.st_mode) +
                                          ", not a regular file; refusing to write onto it");
                    checkProtected(o.target, "", &old, protect);
                    continue;
                }
                if (!unsupported(errno))
                    throw OutputError(o.target + ": cannot move the finished file into place (" +
                                      why(errno) + ")");
                replaceByRename(i);
                continue;
            }
            if (!unsupported(e))
                throw OutputError(o.target + ": cannot move the finished file into place (" +
                                  why(e) + ")");
            // No renameat2 here (some network file systems): link() is exclusive too.
            if (::link(o.staged.c_str(), o.resolved.c_str()) == 0) {
                ::unlink(o.staged.c_str());
                placed.push_back({i, How::Created, {}});
            } else if (errno == EEXIST) {
                if (!overwrite_)
                    throw exists(o);
                replaceByRename(i);
            } else {
                struct stat now {};
                if (::lstat(o.resolved.c_str(), &now) == 0) {
                    if (!overwrite_)
                        throw exists(o);
                    replaceByRename(i);
                } else {
                    if (::rename(o.staged.c_str(), o.resolved.c_str()) != 0)
                        throw OutputError(o.target +
                                          ": cannot move the finished file into place (" +
                                          why(errno) + ")");
                    placed.push_back({i, How::Created, {}});
                }
            }
        }
    } catch (...) {
        rollback();
        throw;
    }
    committed_ = true;
    for (const auto& [folder, stagingPath] : staging_)
        syncFolder(folder);
    discard();
}

void OutputFiles::nameUnnamed(Output& o, std::size_t index) {
    const std::string folder = fs::path(o.resolved).parent_path().string();
    const std::string named = stagingFolder(folder, o.target) + "/" + std::to_string(index);
    if (::linkat(AT_FDCWD, o.staged.c_str(), AT_FDCWD, named.c_str(), AT_SYMLINK_FOLLOW) != 0)
        throw OutputError(o.target + ": cannot move the finished file into place (" + why(errno) +
                          ")");
    o.staged = named;
}

void OutputFiles::discard() noexcept {
    for (Output& o : outputs_)
        if (o.fd >= 0) {
            {
                const std::lock_guard<std::mutex> lock(gUnnamedMutex);
                gUnnamed.erase(procPath(o.fd));
            }
            ::close(o.fd);  // an unnamed file not linked into place is gone with it
            o.fd = -1;
        }
    for (int slot : slots_)
        unregisterFolder(slot);
    slots_.clear();
    for (const auto& [folder, stagingPath] : staging_)
        removeStagingFolder(stagingPath);
    staging_.clear();
}

// ---- Free functions

std::string fileKind(mode_t mode) {
    if (S_ISDIR(mode))
        return "a folder";
    if (S_ISCHR(mode) || S_ISBLK(mode))
        return "a device";
    if (S_ISFIFO(mode))
        return "a named pipe (FIFO)";
    if (S_ISSOCK(mode))
        return "a socket";
    if (S_ISLNK(mode))
        return "a symbolic link";
    return "not a regular file";
}

void checkOutputFile(const std::string& target, bool overwrite, const ProtectedPaths& protect) {
    checkTarget(target, overwrite, resolveProtection(protect));
}

void writeFileAtomic(const std::string& path, std::string_view bytes, bool overwrite) {
    if (insideOwnStagingFolder(path) || isUnnamedTemporary(path)) {
        writeTemporary(path, bytes);
        return;
    }
    OutputFiles out(overwrite);
    out.stage(path);
    out.write(path, [&](const std::string& tmp) { writeTemporary(tmp, bytes); });
    out.commit();
}

std::string bytesWrittenBy(const std::string& target,
                           const std::function<void(const std::string& path)>& writer) {
    const int fd = ::memfd_create("clearview-output", MFD_CLOEXEC);
    if (fd < 0)
        throw OutputError(target + ": no memory for the file (" + why(errno) + ")");
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    struct stat st {};
    try {
        writer(procPath(fd));
    } catch (const Cancelled&) {
        throw;
    } catch (const std::exception&) {
        // A file size limit (ulimit -f) holds for a file in memory too, and the library's message
        // does not say so: it is the reason, as the file itself would have failed with it.
        rlimit limit{};
        if (::getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
            ::fstat(fd, &st) == 0 && rlim_t(st.st_size) >= limit.rlim_cur)
            throw OutputError(target + ": writing failed (" + why(EFBIG) + ")");
        throw;
    }
    if (::fstat(fd, &st) != 0)
        throw OutputError(target + ": the file made in memory cannot be read (" + why(errno) + ")");
    std::string bytes(std::size_t(st.st_size), '\0');
    for (std::size_t got = 0; got < bytes.size();) {
        const ssize_t n = ::pread(fd, bytes.data() + got, bytes.size() - got, off_t(got));
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            throw OutputError(target + ": the file made in memory cannot be read (" +
                              why(n < 0 ? errno : EIO) + ")");
        got += std::size_t(n);
    }
    return bytes;
}

int removeStaleTemporaries(const std::string& folder) {
    DIR* d = ::opendir(folder.c_str());
    if (!d)
        return 0;
    std::vector<std::string> stale;
    const uid_t me = ::geteuid();
    while (const dirent* e = ::readdir(d)) {
        const std::string_view name = e->d_name;
        if (name.substr(0, kTemporaryPrefix.size()) != kTemporaryPrefix)
            continue;
        const std::string rest(name.substr(kTemporaryPrefix.size()));
        char* end = nullptr;
        const long pid = std::strtol(rest.c_str(), &end, 10);
        if (pid <= 0 || end == rest.c_str() || *end != '-')
            continue;
        if (pid == ::getpid())
            continue;  // ours (another OutputFiles)
        if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH)
            continue;  // that process still runs
        struct stat st {};
        const std::string path = folder + "/" + std::string(name);
        if (::lstat(path.c_str(), &st) != 0 || st.st_uid != me)
            continue;
        stale.push_back(path);
    }
    ::closedir(d);
    int removed = 0;
    for (const std::string& p : stale)
        removed += removeStagingFolder(p);
    return removed;
}

void removeTemporariesOnSignals() {
    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT})
        ::sigaction(sig, &sa, nullptr);
    // A crash, too, takes its temporaries with it (then the default action: a core, as before).
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT})
        ::sigaction(sig, &sa, nullptr);
    ::signal(SIGXFSZ, SIG_IGN);
}

}  // namespace clearview
