#include "io/net/StudyStore.h"

#include <dirent.h>
#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <utility>

#include "core/Error.h"
#include "io/DicomVerify.h"

namespace clearview::io::net {

namespace fs = std::filesystem;

namespace {

constexpr int kSchemaVersion = 2;

// Each file row names its series, each series its study: a Series or SOP Instance UID is one
// study's (and one series') alone, which commitImport() checks before anything moves. Size and
// digest (CRC-32 of every byte) are what was verified; inode and times only spare reading an
// unchanged file again.
constexpr const char* kSchema = R"(
CREATE TABLE IF NOT EXISTS patients (
    patient_key INTEGER PRIMARY KEY,
    patient_id TEXT NOT NULL,
    patient_name TEXT NOT NULL,
    UNIQUE (patient_id, patient_name));
CREATE TABLE IF NOT EXISTS studies (
    study_uid TEXT PRIMARY KEY,
    patient_key INTEGER NOT NULL REFERENCES patients (patient_key),
    study_date TEXT NOT NULL,
    accession TEXT NOT NULL,
    description TEXT NOT NULL,
    complete INTEGER NOT NULL DEFAULT 0);
CREATE TABLE IF NOT EXISTS series (
    series_uid TEXT PRIMARY KEY,
    study_uid TEXT NOT NULL REFERENCES studies (study_uid),
    number INTEGER,
    modality TEXT NOT NULL,
    description TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS files (
    sop_uid TEXT PRIMARY KEY,
    series_uid TEXT NOT NULL REFERENCES series (series_uid),
    path TEXT NOT NULL,
    size INTEGER,
    crc INTEGER,
    inode INTEGER,
    mtime_ns INTEGER,
    ctime_ns INTEGER);
)";

constexpr const char* kIndex = "index.sqlite";
constexpr int kBusyMs = 30000;  // how long to wait for another ClearView importing into the store
constexpr const char* kNewIndex = "index.rebuild.sqlite";  // --store-rebuild's, until renamed

// A file descriptor, closed when it goes.
class Fd {
  public:
    Fd() = default;
    explicit Fd(int fd) : fd_(fd) {}
    ~Fd() {
        if (fd_ >= 0)
            ::close(fd_);
    }
    Fd(Fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
    Fd& operator=(Fd&& o) noexcept {
        if (this != &o) {
            if (fd_ >= 0)
                ::close(fd_);
            fd_ = std::exchange(o.fd_, -1);
        }
        return *this;
    }
    int get() const { return fd_; }
    explicit operator bool() const { return fd_ >= 0; }

  private:
    int fd_ = -1;
};

constexpr int kDirFlags = O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC;

// Opens `name` in `parent` as a folder, never through a symbolic link; -1 (errno set) otherwise.
Fd openDirAt(int parent, const std::string& name) {
    return Fd(::openat(parent, name.c_str(), kDirFlags));
}

// Opens `rel`, a path inside the store ("studies/S/SER/SOP.dcm"), below `root` one component at
// a time without following a symbolic link anywhere on it (ELOOP or ENOTDIR when one is there;
// EINVAL for an empty, "." or ".." component).
Fd openInside(int root, const std::string& rel, bool directory = false) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (;;) {
        const std::size_t slash = rel.find('/', start);
        parts.push_back(rel.substr(start, slash == std::string::npos ? slash : slash - start));
        if (slash == std::string::npos)
            break;
        start = slash + 1;
    }
    Fd dir;
    int at = root;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        const std::string& p = parts[i];
        if (p.empty() || p == "." || p == "..") {
            errno = EINVAL;
            return Fd();
        }
        const bool last = i + 1 == parts.size();
        Fd next(::openat(at, p.c_str(),
                         last && !directory ? O_RDONLY | O_NOFOLLOW | O_CLOEXEC : kDirFlags));
        if (!next)
            return Fd();
        dir = std::move(next);
        at = dir.get();
    }
    return dir;
}

// Removes `name` in `parent` and, for a folder, what it holds, never following a symbolic link
// (a link is removed, not what it points to).
void removeTreeAt(int parent, const std::string& name) noexcept {
    if (::unlinkat(parent, name.c_str(), 0) == 0 || (errno != EISDIR && errno != EPERM))
        return;
    Fd dir = openDirAt(parent, name);
    if (!dir)
        return;
    if (DIR* d = ::fdopendir(::dup(dir.get()))) {
        std::vector<std::string> names;
        while (const dirent* e = ::readdir(d))
            if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0)
                names.emplace_back(e->d_name);
        ::closedir(d);
        for (const std::string& n : names)
            removeTreeAt(dir.get(), n);
    }
    ::unlinkat(parent, name.c_str(), AT_REMOVEDIR);
}

// The names in a folder, sorted, with what lstat says of each.
std::vector<std::pair<std::string, struct stat>> entriesOf(int dirFd) {
    std::vector<std::pair<std::string, struct stat>> out;
    DIR* d = ::fdopendir(::dup(dirFd));
    if (!d)
        return out;
    while (const dirent* e = ::readdir(d)) {
        if (std::strcmp(e->d_name, ".") == 0 || std::strcmp(e->d_name, "..") == 0)
            continue;
        struct stat st {};
        if (::fstatat(dirFd, e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0)
            out.emplace_back(e->d_name, st);
    }
    ::closedir(d);
    std::sort(out.begin(), out.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    return out;
}

std::string why(int error) {
    return std::strerror(error);
}

void fsyncFd(int fd, const std::string& what) {
    if (::fsync(fd) != 0)
        throw OutputError(what + " cannot be flushed to disk (" + why(errno) + ")");
}

long long nanoseconds(const timespec& t) {
    return (long long)t.tv_sec * 1000000000LL + t.tv_nsec;
}

// What the index keeps of a file: its size and digest, and the inode and times it had.
struct Content {
    long long size = 0, crc = 0, inode = 0, mtimeNs = 0, ctimeNs = 0;
};

bool statOf(int fd, Content& c) {
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
        return false;
    c.size = st.st_size;
    c.inode = (long long)st.st_ino;
    c.mtimeNs = nanoseconds(st.st_mtim);
    c.ctimeNs = nanoseconds(st.st_ctim);
    return true;
}

// The CRC-32 of every byte from the start; false on a read error.
bool digestOf(int fd, long long& crc) {
    std::vector<unsigned char> buffer(1 << 20);
    uLong sum = ::crc32_z(0L, Z_NULL, 0);
    off_t at = 0;
    for (;;) {
        const ssize_t n = ::pread(fd, buffer.data(), buffer.size(), at);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            return false;
        if (n == 0)
            break;
        sum = ::crc32_z(sum, buffer.data(), std::size_t(n));
        at += n;
    }
    crc = (long long)sum;
    return true;
}

bool contentOf(int fd, Content& c) {
    return statOf(fd, c) && digestOf(fd, c.crc);
}

// A damaged index (not a database, a corrupt page) is the user's to remake from the files.
bool damagedIndex(sqlite3* db) {
    const int rc = sqlite3_errcode(db) & 0xff;
    return rc == SQLITE_NOTADB || rc == SQLITE_CORRUPT;
}

std::string rebuildHint(const std::string& root) {
    return "the stored files are kept: remake the index from them with "
           "clearview-render --store-rebuild --store " +
           root;
}

[[noreturn]] void indexFailure(sqlite3* db, const std::string& root, const char* doing) {
    const std::string index = (fs::path(root) / kIndex).string();
    const std::string m = db ? sqlite3_errmsg(db) : "out of memory";
    if (db && damagedIndex(db))
        throw InputError(index + ": the study store's index is damaged (" + m + "); " +
                         rebuildHint(root));
    throw OutputError(index + ": the study store's index cannot be " + doing + " (" + m + ")");
}

// One prepared statement, finalised when it goes.
class Statement {
  public:
    Statement(sqlite3* db, const char* sql, std::string root) : db_(db), root_(std::move(root)) {
        if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
            indexFailure(db, root_, "read");
    }
    ~Statement() { sqlite3_finalize(stmt_); }
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;

    Statement& bind(int i, const std::string& s) {
        sqlite3_bind_text(stmt_, i, s.c_str(), int(s.size()), SQLITE_TRANSIENT);
        return *this;
    }
    Statement& bind(int i, std::optional<long long> v) {
        if (v)
            sqlite3_bind_int64(stmt_, i, *v);
        else
            sqlite3_bind_null(stmt_, i);
        return *this;
    }
    // True while there is a row.
    bool step() {
        const int rc = sqlite3_step(stmt_);
        if (rc == SQLITE_ROW)
            return true;
        if (rc != SQLITE_DONE)
            indexFailure(db_, root_, "written");
        return false;
    }
    void run() {
        step();
        reset();
    }
    std::string text(int col) const {
        const auto* t = sqlite3_column_text(stmt_, col);
        return t ? reinterpret_cast<const char*>(t) : "";
    }
    long long integer(int col) const { return sqlite3_column_int64(stmt_, col); }
    std::optional<long long> optional(int col) const {
        if (isNull(col))
            return std::nullopt;
        return integer(col);
    }
    bool isNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
    void reset() {
        sqlite3_reset(stmt_);
        sqlite3_clear_bindings(stmt_);
    }

  private:
    sqlite3* db_;
    sqlite3_stmt* stmt_ = nullptr;
    std::string root_;
};

void exec(sqlite3* db, const std::string& root, const char* sql) {
    char* message = nullptr;
    const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &message);
    sqlite3_free(message);
    if (rc != SQLITE_OK)
        indexFailure(db, root, "written");
}

// The index of the store at `root`: created when `create`, never through a symbolic link.
sqlite3* openIndex(const std::string& root, const char* name, int flags) {
    sqlite3* db = nullptr;
    const std::string path = (fs::path(root) / name).string();
    if (sqlite3_open_v2(path.c_str(), &db, flags | SQLITE_OPEN_NOFOLLOW | SQLITE_OPEN_FULLMUTEX,
                        nullptr) != SQLITE_OK) {
        const std::string m = db ? sqlite3_errmsg(db) : "out of memory";
        sqlite3_close(db);
        throw OutputError(path + ": the study store's index cannot be opened (" + m + ")");
    }
    sqlite3_busy_timeout(db, kBusyMs);
    return db;
}

// The schema on a new or older index: an index written before files had sizes and digests gets
// the columns, its files counting as not held (fetched again) until --store-rebuild reads them.
void prepareSchema(sqlite3* db, const std::string& root) {
    exec(db, root, "PRAGMA synchronous = FULL; PRAGMA foreign_keys = ON;");
    exec(db, root, kSchema);
    Statement columns(db, "SELECT 1 FROM pragma_table_info('files') WHERE name = 'crc'", root);
    if (!columns.step())
        exec(db, root,
             "ALTER TABLE files ADD COLUMN size INTEGER; ALTER TABLE files ADD COLUMN crc "
             "INTEGER; ALTER TABLE files ADD COLUMN inode INTEGER; ALTER TABLE files ADD COLUMN "
             "mtime_ns INTEGER; ALTER TABLE files ADD COLUMN ctime_ns INTEGER;");
    exec(db, root, ("PRAGMA user_version = " + std::to_string(kSchemaVersion)).c_str());
}

std::string fileRelative(const std::string& study, const std::string& series,
                         const std::string& sop) {
    return "studies/" + study + "/" + series + "/" + sop + ".dcm";
}

// One row of the files table with its series and study.
struct FileRow {
    std::string sop, series, study, path;
    std::optional<long long> size, crc, inode, mtimeNs, ctimeNs;
};

constexpr const char* kFileColumns =
    "SELECT sop_uid, series_uid, study_uid, path, size, crc, inode, mtime_ns, ctime_ns "
    "FROM files JOIN series USING (series_uid) ";

FileRow fileRow(const Statement& s) {
    FileRow r;
    r.sop = s.text(0);
    r.series = s.text(1);
    r.study = s.text(2);
    r.path = s.text(3);
    r.size = s.optional(4);
    r.crc = s.optional(5);
    r.inode = s.optional(6);
    r.mtimeNs = s.optional(7);
    r.ctimeNs = s.optional(8);
    return r;
}

// Empty when the file is there, opens, and is what was stored: the same size, and the same inode
// and times or else the same digest (always the digest when `readAll`). `now` receives what it
// found.
std::string fileProblem(int root, const FileRow& r, Content& now, bool readAll = false) {
    if (r.path != fileRelative(r.study, r.series, r.sop))
        return "indexed at " + r.path + ", not where its UIDs say";
    if (!r.size || !r.crc)
        return "indexed by an earlier version without a content digest: not verified";
    const Fd fd = openInside(root, r.path);
    if (!fd) {
        const int e = errno;
        if (e == ENOENT)
            return "missing";
        if (e == ELOOP || e == ENOTDIR)
            return "a symbolic link on its path (the store never makes one)";
        return "cannot be opened (" + why(e) + ")";
    }
    if (!statOf(fd.get(), now))
        return "not a regular file";
    if (now.size != *r.size)
        return std::to_string(now.size) + " bytes where " + std::to_string(*r.size) +
               " were stored: changed since";
    if (!readAll && r.inode == now.inode && r.mtimeNs == now.mtimeNs && r.ctimeNs == now.ctimeNs)
        return {};
    if (!digestOf(fd.get(), now.crc))
        return "cannot be read (" + why(errno) + ")";
    if (now.crc != *r.crc)
        return "its content changed since it was stored";
    return {};
}

StoreCounts countsOf(sqlite3* db, const std::string& root) {
    StoreCounts c;
    Statement s(db,
                "SELECT (SELECT count(*) FROM patients), (SELECT count(*) FROM studies), "
                "(SELECT count(*) FROM series), (SELECT count(*) FROM files)",
                root);
    if (s.step())
        c = {int(s.integer(0)), int(s.integer(1)), int(s.integer(2)), int(s.integer(3))};
    return c;
}

std::atomic<int> importCounter{0};

// One verified file of an import, before it moves into place.
struct Instance {
    std::string staged;  // its name in the staging folder
    InstanceHeader header;
    Content content;
};

// The rows of stored instances, as commitImport() and rebuild() write them: a patient, study and
// series row made or brought up to date by each instance, its file row made or replaced.
class IndexRows {
  public:
    IndexRows(sqlite3* db, const std::string& root)
        : db_(db),
          root_(root),
          patient_(db,
                   "INSERT INTO patients (patient_id, patient_name) VALUES (?, ?) "
                   "ON CONFLICT (patient_id, patient_name) DO NOTHING",
                   root),
          key_(db, "SELECT patient_key FROM patients WHERE patient_id = ? AND patient_name = ?",
               root),
          study_(db,
                 "INSERT INTO studies (study_uid, patient_key, study_date, accession, "
                 "description, complete) VALUES (?, ?, ?, ?, ?, ?) "
                 "ON CONFLICT (study_uid) DO UPDATE SET patient_key = excluded.patient_key, "
                 "study_date = excluded.study_date, accession = excluded.accession, "
                 "description = excluded.description, "
                 "complete = max(complete, excluded.complete)",
                 root),
          series_(db,
                  "INSERT INTO series (series_uid, study_uid, number, modality, description) "
                  "VALUES (?, ?, ?, ?, ?) ON CONFLICT (series_uid) DO UPDATE SET "
                  "number = excluded.number, modality = excluded.modality, "
                  "description = excluded.description",
                  root),
          file_(db,
                "INSERT INTO files (sop_uid, series_uid, path, size, crc, inode, mtime_ns, "
                "ctime_ns) VALUES (?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (sop_uid) DO UPDATE "
                "SET path = excluded.path, size = excluded.size, crc = excluded.crc, "
                "inode = excluded.inode, mtime_ns = excluded.mtime_ns, "
                "ctime_ns = excluded.ctime_ns",
                root) {}

    // The study as `h` describes it (held whole when `whole`, or already so).
    void study(const InstanceHeader& h, bool whole) {
        patient_.bind(1, h.patientId).bind(2, h.patientName).run();
        key_.bind(1, h.patientId).bind(2, h.patientName);
        if (!key_.step())
            indexFailure(db_, root_, "written");
        const long long patientKey = key_.integer(0);
        key_.reset();
        study_.bind(1, h.studyUid)
            .bind(2, patientKey)
            .bind(3, h.studyDate)
            .bind(4, h.accession)
            .bind(5, h.studyDescription)
            .bind(6, whole ? 1LL : 0LL)
            .run();
    }
    void series(const InstanceHeader& h) {
        series_.bind(1, h.series.seriesUid)
            .bind(2, h.studyUid)
            .bind(3, std::optional<long long>(h.series.number))
            .bind(4, h.series.modality)
            .bind(5, h.series.description)
            .run();
    }
    void file(const InstanceHeader& h, const Content& c) {
        file_.bind(1, h.sopUid)
            .bind(2, h.series.seriesUid)
            .bind(3, fileRelative(h.studyUid, h.series.seriesUid, h.sopUid))
            .bind(4, c.size)
            .bind(5, c.crc)
            .bind(6, c.inode)
            .bind(7, c.mtimeNs)
            .bind(8, c.ctimeNs)
            .run();
    }

  private:
    sqlite3* db_;
    std::string root_;
    Statement patient_, key_, study_, series_, file_;
};

}  // namespace

struct StudyStore::Impl {
    std::string root;
    Fd rootFd, studiesFd, incomingFd;
    sqlite3* db = nullptr;

    // Whether every file of the rows is held; an unchanged file whose inode or times moved (a
    // copy of the store, a touch) gets them updated so it is not read again next time.
    bool held(Statement& files) const {
        int n = 0;
        std::vector<std::pair<std::string, Content>> moved;
        while (files.step()) {
            ++n;
            const FileRow r = fileRow(files);
            Content now;
            if (!fileProblem(rootFd.get(), r, now).empty())
                return false;  // gone or changed behind our back: fetched again
            if (r.inode != now.inode || r.mtimeNs != now.mtimeNs || r.ctimeNs != now.ctimeNs)
                moved.emplace_back(r.sop, now);
        }
        // Without waiting for another ClearView's import: this is only a shortcut for next time.
        sqlite3_busy_timeout(db, 0);
        for (const auto& [sop, c] : moved) {
            Statement u(db,
                        "UPDATE files SET inode = ?, mtime_ns = ?, ctime_ns = ? WHERE sop_uid = ?",
                        root);
            u.bind(1, c.inode).bind(2, c.mtimeNs).bind(3, c.ctimeNs).bind(4, sop);
            try {
                u.run();
            } catch (const Error&) {
                break;  // the index busy: the files are read whole again next time
            }
        }
        sqlite3_busy_timeout(db, kBusyMs);
        return n > 0;
    }

    // The folder `name` in `parent`, made when missing, never a symbolic link: `shown` names it
    // in the message.
    Fd folderAt(int parent, const std::string& name, const std::string& shown,
                const std::string& consequence) const {
        Fd dir = openDirAt(parent, name);
        if (!dir && errno == ENOENT) {
            if (::mkdirat(parent, name.c_str(), 0755) != 0 && errno != EEXIST)
                throw OutputError("the study store " + root + ": " + shown +
                                  " cannot be created (" + why(errno) + ")" + consequence);
            dir = openDirAt(parent, name);
        }
        if (!dir) {
            const int e = errno;
            if (e == ELOOP || e == ENOTDIR)
                throw OutputError("the study store " + root + ": " + shown +
                                  " is a symbolic link or a file, not a folder the store made" +
                                  consequence +
                                  " (the store writes only inside its own folder: remove it)");
            throw OutputError("the study store " + root + ": " + shown + " cannot be opened (" +
                              why(e) + ")" + consequence);
        }
        return dir;
    }

    CommittedImport commit(const std::string& staging, const std::string& studyUid,
                           const std::string& seriesUid, const std::string& source,
                           const std::map<std::string, std::string>& userFiles);
};

StudyStore::StudyStore(const std::string& root) : impl_(std::make_unique<Impl>()) {
    impl_->root = fs::absolute(root).lexically_normal().string();
    std::error_code ec;
    fs::create_directories(impl_->root, ec);
    impl_->rootFd = Fd(::open(impl_->root.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (!impl_->rootFd)
        throw OutputError(impl_->root + ": the study store cannot be created (" +
                          (ec ? ec.message() : why(errno)) + ")");
    impl_->studiesFd = impl_->folderAt(impl_->rootFd.get(), "studies", "studies", "");
    impl_->incomingFd = impl_->folderAt(impl_->rootFd.get(), "incoming", "incoming", "");
    // Imports whose process has gone (a crash, a kill) left their folder: nothing in it was
    // indexed, so it goes.
    for (const auto& [name, st] : entriesOf(impl_->incomingFd.get())) {
        const long pid = std::strtol(name.c_str(), nullptr, 10);
        if (pid > 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH)
            removeTreeAt(impl_->incomingFd.get(), name);
    }
    impl_->db = openIndex(impl_->root, kIndex, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    try {
        prepareSchema(impl_->db, impl_->root);
    } catch (...) {
        sqlite3_close(impl_->db);
        throw;
    }
}

StudyStore::~StudyStore() {
    sqlite3_close(impl_->db);
}

std::string StudyStore::defaultRoot() {
    if (const char* s = std::getenv("CLEARVIEW_STORE"); s && *s)
        return s;
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
        return (fs::path(x) / "clearview" / "studies").string();
    const char* home = std::getenv("HOME");
    return (fs::path(home && *home ? home : "/tmp") / ".cache" / "clearview" / "studies").string();
}

const std::string& StudyStore::root() const {
    return impl_->root;
}

std::optional<std::string> StudyStore::find(const std::string& studyUid,
                                            const std::string& seriesUid) const {
    if (!isDicomUid(studyUid) || (!seriesUid.empty() && !isDicomUid(seriesUid)))
        return std::nullopt;
    const std::string& root = impl_->root;
    if (seriesUid.empty()) {
        Statement s(impl_->db, "SELECT complete FROM studies WHERE study_uid = ?", root);
        s.bind(1, studyUid);
        if (!s.step() || s.integer(0) == 0)
            return std::nullopt;
    } else {
        Statement s(impl_->db, "SELECT 1 FROM series WHERE series_uid = ? AND study_uid = ?", root);
        s.bind(1, seriesUid).bind(2, studyUid);
        if (!s.step())
            return std::nullopt;
    }
    Statement files(
        impl_->db,
        (std::string(kFileColumns) + "WHERE study_uid = ? AND (? = '' OR series_uid = ?)").c_str(),
        root);
    files.bind(1, studyUid).bind(2, seriesUid).bind(3, seriesUid);
    if (!impl_->held(files))
        return std::nullopt;
    fs::path folder = fs::path(root) / "studies" / studyUid;
    if (!seriesUid.empty())
        folder /= seriesUid;
    return folder.string();
}

std::optional<std::string> StudyStore::seriesWithNumber(const std::string& studyUid,
                                                        int number) const {
    Statement s(impl_->db, "SELECT series_uid FROM series WHERE study_uid = ? AND number = ?",
                impl_->root);
    s.bind(1, studyUid).bind(2, std::optional<long long>(number));
    if (!s.step())
        return std::nullopt;
    return s.text(0);
}

std::string StudyStore::beginImport() {
    const std::string name = std::to_string(::getpid()) + "-" + std::to_string(std::time(nullptr)) +
                             "-" + std::to_string(importCounter++);
    removeTreeAt(impl_->incomingFd.get(), name);
    if (::mkdirat(impl_->incomingFd.get(), name.c_str(), 0700) != 0)
        throw OutputError("the study store " + impl_->root +
                          ": no folder for an import can be made in it (" + why(errno) + ")");
    return (fs::path(impl_->root) / "incoming" / name).string();
}

void StudyStore::abandonImport(const std::string& staging) noexcept {
    const fs::path p(staging);
    if (p.parent_path() == fs::path(impl_->root) / "incoming")
        removeTreeAt(impl_->incomingFd.get(), p.filename().string());
}

CommittedImport StudyStore::commitImport(const std::string& staging, const std::string& studyUid,
                                         const std::string& seriesUid, const std::string& source) {
    return impl_->commit(staging, studyUid, seriesUid, source, {});
}

// `userFiles`: for an import from a folder, each staged file's name -> the user's file it is a
// copy of, which messages name instead.
CommittedImport StudyStore::Impl::commit(const std::string& staging, const std::string& studyUid,
                                         const std::string& seriesUid, const std::string& source,
                                         const std::map<std::string, std::string>& userFiles) {
    const std::string nothing = "; nothing of study " + studyUid + " was stored";
    if (!isDicomUid(studyUid))
        throw InputError(source + ": \"" + studyUid + "\" is not a Study Instance UID (digits " +
                         "and dots, at most 64)");
    if (!seriesUid.empty() && !isDicomUid(seriesUid))
        throw InputError(source + ": \"" + seriesUid + "\" is not a Series Instance UID (digits " +
                         "and dots, at most 64)");
    const fs::path stagingPath(staging);
    if (stagingPath.parent_path() != fs::path(root) / "incoming")
        throw OutputError("the study store " + root + ": an import must lie in its own folder");
    const Fd stagingFd = openDirAt(incomingFd.get(), stagingPath.filename().string());
    if (!stagingFd)
        throw OutputError("the study store " + root + ": the files of study " + studyUid +
                          " cannot be read back (" + why(errno) + ")" + nothing);

    // Every file whole and of this study, before anything moves.
    auto describe = [&](const std::string& staged, const InstanceHeader& h) {
        const auto user = userFiles.find(staged);
        const std::string sop = h.sopUid.empty() ? "" : "instance " + h.sopUid;
        if (user != userFiles.end())
            return user->second + (sop.empty() ? "" : " (" + sop + ")");
        return source + ": " + (sop.empty() ? "a file" : sop) + " sent for study " + studyUid;
    };
    std::vector<Instance> instances;
    std::map<std::string, std::size_t> bySop;
    for (const auto& entry : entriesOf(stagingFd.get())) {
        const std::string& name = entry.first;  // named, not bound: the lambda below takes it
        if (!S_ISREG(entry.second.st_mode))
            continue;
        const std::string path = (stagingPath / name).string();
        Instance in;
        in.staged = name;
        try {
            in.header = verifyDicomInstance(
                path, [&](const InstanceHeader& h) { return describe(name, h); });
        } catch (const InputError& e) {
            throw InputError(e.what() + nothing);
        }
        const InstanceHeader& h = in.header;
        const std::string shown = describe(name, h);
        if (h.directory)
            throw InputError(shown + ": a DICOMDIR (an index of files), not an instance" + nothing);
        if (h.studyUid != studyUid)
            throw InputError(shown + ": belongs to study " + h.studyUid + ", not to " + studyUid +
                             nothing);
        if (!seriesUid.empty() && h.series.seriesUid != seriesUid)
            throw InputError(shown + ": belongs to series " + h.series.seriesUid + ", not to " +
                             seriesUid + nothing);
        if (!isDicomUid(h.series.seriesUid))
            throw InputError(shown + ": its Series Instance UID \"" + h.series.seriesUid +
                             "\" is not a DICOM UID (digits and dots, at most 64)" + nothing);
        if (!isDicomUid(h.sopUid))
            throw InputError(shown + ": its SOP Instance UID \"" + h.sopUid +
                             "\" is not a DICOM UID (digits and dots, at most 64)" + nothing);
        const Fd fd(::openat(stagingFd.get(), name.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC));
        if (!fd || !contentOf(fd.get(), in.content))
            throw OutputError(shown + ": cannot be read back from the study store " + root + " (" +
                              why(errno) + ")" + nothing);
        const auto [seen, fresh] = bySop.emplace(h.sopUid, instances.size());
        if (!fresh) {
            const Instance& first = instances[seen->second];
            if (first.content.size != in.content.size || first.content.crc != in.content.crc ||
                first.header.series.seriesUid != h.series.seriesUid)
                throw InputError(shown + " came twice with different content (also as " +
                                 describe(first.staged, first.header) +
                                 "): one SOP Instance UID for two instances" + nothing);
            continue;  // the same instance twice: stored once
        }
        instances.push_back(std::move(in));
    }
    if (instances.empty())
        throw InputError(source + ": no instance of study " + studyUid + " to store");

    exec(db, root, "BEGIN IMMEDIATE");
    try {
        // A Series or SOP Instance UID another study (or series) has already: refused, naming
        // both, before anything moves.
        Statement seriesOwner(db, "SELECT study_uid FROM series WHERE series_uid = ?", root);
        Statement sopOwner(db,
                           "SELECT series_uid, study_uid FROM files JOIN series USING (series_uid) "
                           "WHERE sop_uid = ?",
                           root);
        std::set<std::string> seriesSeen;
        for (const Instance& in : instances) {
            const InstanceHeader& h = in.header;
            const std::string shown = describe(in.staged, h);
            if (seriesSeen.insert(h.series.seriesUid).second) {
                seriesOwner.bind(1, h.series.seriesUid);
                if (seriesOwner.step() && seriesOwner.text(0) != studyUid)
                    throw InputError(shown + ": its series " + h.series.seriesUid +
                                     " is already in the store as a series of study " +
                                     seriesOwner.text(0) +
                                     ": one Series Instance UID for two studies" + nothing);
                seriesOwner.reset();
            }
            sopOwner.bind(1, h.sopUid);
            if (sopOwner.step() &&
                (sopOwner.text(0) != h.series.seriesUid || sopOwner.text(1) != studyUid))
                throw InputError(shown + " (series " + h.series.seriesUid +
                                 "): its SOP Instance UID is already in the store as an " +
                                 "instance of series " + sopOwner.text(0) + " of study " +
                                 sopOwner.text(1) + ": one SOP Instance UID for two instances" +
                                 nothing);
            sopOwner.reset();
        }

        // Rows of this study (or series) that did not come again and whose files are not held:
        // left, they would keep it from being held ever again.
        std::vector<FileRow> stale;
        {
            Statement rows(
                db,
                (std::string(kFileColumns) + "WHERE study_uid = ? AND (? = '' OR series_uid = ?)")
                    .c_str(),
                root);
            rows.bind(1, studyUid).bind(2, seriesUid).bind(3, seriesUid);
            while (rows.step()) {
                FileRow r = fileRow(rows);
                Content now;
                if (!bySop.count(r.sop) && !fileProblem(rootFd.get(), r, now).empty())
                    stale.push_back(std::move(r));
            }
        }

        // The files, each in place and on disk, then the rows naming them.
        const std::string moving = " (nothing of study " + studyUid + " was indexed)";
        const Fd studyFd = folderAt(studiesFd.get(), studyUid, "studies/" + studyUid, nothing);
        std::map<std::string, Fd> seriesFds;
        for (Instance& in : instances) {
            const std::string& series = in.header.series.seriesUid;
            auto it = seriesFds.find(series);
            if (it == seriesFds.end())
                it = seriesFds
                         .emplace(series, folderAt(studyFd.get(), series,
                                                   "studies/" + studyUid + "/" + series, nothing))
                         .first;
            const std::string target = in.header.sopUid + ".dcm";
            if (::renameat(stagingFd.get(), in.staged.c_str(), it->second.get(), target.c_str()) !=
                0)
                throw OutputError("the study store " + root + ": " +
                                  fileRelative(studyUid, series, in.header.sopUid) +
                                  " cannot be put in place (" + why(errno) + ")" + moving);
            // The inode and times it has now, in place (a rename changes its ctime).
            const Fd placed(
                ::openat(it->second.get(), target.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC));
            Content now;
            if (!placed || !statOf(placed.get(), now) || now.size != in.content.size)
                throw OutputError("the study store " + root + ": " +
                                  fileRelative(studyUid, series, in.header.sopUid) +
                                  " cannot be read back once in place" + moving);
            in.content.inode = now.inode;
            in.content.mtimeNs = now.mtimeNs;
            in.content.ctimeNs = now.ctimeNs;
        }
        const std::string flushing = "the study store " + root + ": the files of study " + studyUid;
        for (const auto& [series, fd] : seriesFds)
            fsyncFd(fd.get(), flushing);
        fsyncFd(studyFd.get(), flushing);
        fsyncFd(studiesFd.get(), flushing);

        IndexRows rows(db, root);
        rows.study(instances.front().header, seriesUid.empty());
        std::set<std::string> seriesDone;
        for (const Instance& in : instances) {
            if (seriesDone.insert(in.header.series.seriesUid).second)
                rows.series(in.header);
            rows.file(in.header, in.content);
        }
        Statement drop(db, "DELETE FROM files WHERE sop_uid = ?", root);
        for (const FileRow& r : stale)
            drop.bind(1, r.sop).run();
        exec(db, root, "COMMIT");
        for (const FileRow& r : stale)  // a link goes, never what it points to
            if (r.path == fileRelative(r.study, r.series, r.sop))
                if (const Fd parent =
                        openInside(rootFd.get(), fs::path(r.path).parent_path(), true))
                    ::unlinkat(parent.get(), (r.sop + ".dcm").c_str(), 0);
    } catch (...) {
        sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
        throw;
    }
    removeTreeAt(incomingFd.get(), stagingPath.filename().string());
    return {(fs::path(root) / "studies" / studyUid).string(), int(instances.size())};
}

std::vector<StoredStudyEntry> StudyStore::studies() const {
    const std::string& root = impl_->root;
    Statement studies(impl_->db,
                      "SELECT study_uid, patient_id, patient_name, study_date, description, "
                      "complete FROM studies JOIN patients USING (patient_key) "
                      "ORDER BY patient_name, patient_id, study_date, study_uid",
                      root);
    Statement series(impl_->db,
                     "SELECT series_uid, number, modality, description, "
                     "(SELECT count(*) FROM files WHERE files.series_uid = series.series_uid) "
                     "FROM series WHERE study_uid = ? ORDER BY number IS NULL, number, series_uid",
                     root);
    std::vector<StoredStudyEntry> out;
    while (studies.step()) {
        StoredStudyEntry e;
        e.studyUid = studies.text(0);
        e.patientId = studies.text(1);
        e.patientName = studies.text(2);
        e.studyDate = studies.text(3);
        e.description = studies.text(4);
        e.folder = (fs::path(root) / "studies" / e.studyUid).string();
        e.whole = studies.integer(5) != 0;
        series.bind(1, e.studyUid);
        while (series.step()) {
            StoredSeries x;
            x.seriesUid = series.text(0);
            // An SQLite INTEGER holds 64 bits: a value beyond a Series Number's 32 (in an index an
            // older ClearView wrote) is none.
            if (const std::optional<long long> n = series.optional(1);
                n && *n >= INT_MIN && *n <= INT_MAX)
                x.number = int(*n);
            x.modality = series.text(2);
            x.description = series.text(3);
            x.files = int(series.integer(4));
            x.folder = (fs::path(e.folder) / x.seriesUid).string();
            Statement files(impl_->db, (std::string(kFileColumns) + "WHERE series_uid = ?").c_str(),
                            root);
            files.bind(1, x.seriesUid);
            if (isDicomUid(e.studyUid) && impl_->held(files))
                e.series.push_back(std::move(x));
            else
                e.whole = false;
        }
        series.reset();
        if (!e.series.empty())
            out.push_back(std::move(e));
    }
    return out;
}

ImportResult StudyStore::importFolder(const std::string& folder, const InstanceProgress& progress) {
    const fs::path source = fs::absolute(folder).lexically_normal();
    std::error_code ec;
    if (!fs::is_directory(source, ec))
        throw InputError(folder + ": not a folder to import from");
    // The instances, study by study (headers only here: each copy is read whole at its commit).
    ImportResult result;
    std::map<std::string, std::vector<fs::path>> byStudy;
    const fs::path store(impl_->root);
    fs::recursive_directory_iterator it(source, fs::directory_options::skip_permission_denied, ec);
    if (ec)
        throw InputError(folder + ": cannot be read (" + ec.message() + ")");
    for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (ec)
            throw InputError(folder + ": cannot be read (" + ec.message() + ")");
        const fs::path p = it->path();
        if (it->is_directory(ec) && p == store) {  // the store inside the folder: not itself
            it.disable_recursion_pending();
            continue;
        }
        if (!it->is_regular_file(ec))
            continue;
        DicomProbe probe;
        const InstanceHeader h = readInstanceHeader(p.string(), &probe);
        if (probe.kind == DicomProbe::Kind::Damaged)
            throw InputError(p.string() + ": damaged DICOM file (" + probe.reason +
                             "); nothing was imported");
        // A DICOMDIR (Media Storage Directory) or anything else without an instance's UIDs.
        if (h.directory || !isDicomUid(h.studyUid) || !isDicomUid(h.sopUid)) {
            ++result.skipped;
            continue;
        }
        byStudy[h.studyUid].push_back(p);
    }
    int total = 0;
    for (const auto& [study, paths] : byStudy)
        total += int(paths.size());
    if (total == 0)
        throw InputError(folder + ": holds no DICOM instance to import (" +
                         std::to_string(result.skipped) + " other files)");
    int done = 0;
    for (const auto& [study, paths] : byStudy) {
        const std::string staging = beginImport();
        try {
            const Fd stagingFd =
                openDirAt(impl_->incomingFd.get(), fs::path(staging).filename().string());
            if (!stagingFd)
                throw OutputError("the study store " + impl_->root +
                                  ": its import folder cannot be opened (" + why(errno) + ")");
            std::map<std::string, std::string> userFiles;
            for (const fs::path& p : paths) {
                const std::string name = "i" + std::to_string(userFiles.size() + 1) + ".dcm";
                userFiles[name] = p.string();
                const std::string failed =
                    p.string() + ": cannot be copied into the study store " + impl_->root + " (";
                const Fd in(::open(p.c_str(), O_RDONLY | O_CLOEXEC));
                if (!in)
                    throw InputError(p.string() + ": " + openFailure(p.string(), errno));
                const Fd out(::openat(stagingFd.get(), name.c_str(),
                                      O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644));
                if (!out)
                    throw OutputError(failed + why(errno) + ")");
                std::vector<char> buffer(1 << 20);
                for (;;) {
                    const ssize_t n = ::read(in.get(), buffer.data(), buffer.size());
                    if (n < 0 && errno == EINTR)
                        continue;
                    if (n < 0)
                        throw InputError(p.string() + ": cannot be read (" + why(errno) + ")");
                    if (n == 0)
                        break;
                    for (ssize_t w = 0; w < n;) {
                        const ssize_t k = ::write(out.get(), buffer.data() + w, std::size_t(n - w));
                        if (k < 0 && errno == EINTR)
                            continue;
                        if (k <= 0)
                            throw OutputError(failed + why(errno) + ")");
                        w += k;
                    }
                }
                fsyncFd(out.get(), failed.substr(0, failed.size() - 2));
                ++done;
                if (progress && !progress(done, total))
                    throw Cancelled();
            }
            const CommittedImport c =
                impl_->commit(staging, study, "", "the folder " + source.string(), userFiles);
            result.studyFolders.push_back(c.folder);
            result.instances += c.instances;
        } catch (...) {
            abandonImport(staging);
            throw;
        }
    }
    return result;
}

StoreCounts StudyStore::counts() const {
    return countsOf(impl_->db, impl_->root);
}

std::vector<std::string> StudyStore::indexedFiles() const {
    Statement s(impl_->db, "SELECT path FROM files ORDER BY path", impl_->root);
    std::vector<std::string> out;
    while (s.step())
        out.push_back((fs::path(impl_->root) / s.text(0)).string());
    return out;
}

namespace {

// The root of a store that --store-check or --store-rebuild is to read: it must exist.
Fd openExistingStore(const std::string& root) {
    Fd fd(::open(root.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (!fd)
        throw InputError(root + ": no study store here (" + openFailure(root, errno) + ")");
    struct stat st {};
    if (::fstatat(fd.get(), kIndex, &st, AT_SYMLINK_NOFOLLOW) != 0 &&
        ::fstatat(fd.get(), "studies", &st, AT_SYMLINK_NOFOLLOW) != 0)
        throw InputError(root + ": no study store here (neither " + kIndex +
                         " nor a studies folder)");
    return fd;
}

// A verification message without the name it began with.
std::string problemOf(const InputError& e, const std::string& name) {
    const std::string m = e.what();
    return m.rfind(name + ": ", 0) == 0 ? m.substr(name.size() + 2) : m;
}

// What is wrong with a whole file found where `study`, `series` and `sop` say it lies: empty when
// it is a whole instance of those UIDs.
std::string instanceProblem(const std::string& root, const std::string& rel,
                            const std::string& study, const std::string& series,
                            const std::string& sop, InstanceHeader* out = nullptr) {
    try {
        const InstanceHeader h = verifyDicomInstance((fs::path(root) / rel).string(),
                                                     [&](const InstanceHeader&) { return rel; });
        if (h.studyUid != study || h.series.seriesUid != series || h.sopUid != sop)
            return "its UIDs (study " + h.studyUid + ", series " + h.series.seriesUid +
                   ", instance " + h.sopUid + ") are not those it is filed by";
        if (out)
            *out = h;
        return {};
    } catch (const InputError& e) {
        return problemOf(e, rel);
    }
}

// The three levels under DIR/studies, never through a symbolic link: `visit` hears of each
// regular file at the third level; `odd` of anything else (a link, a file or folder where none
// belongs, a folder that is not a UID).
void walkStudies(
    int studiesFd,
    const std::function<void(const std::string& rel, const std::string& study,
                             const std::string& series, const std::string& file, int seriesFd)>&
        visit,
    const std::function<void(const std::string& rel, const std::string& problem)>& odd) {
    auto kind = [](const struct stat& st) -> const char* {
        if (S_ISLNK(st.st_mode))
            return "a symbolic link (the store never makes one): not followed";
        if (S_ISDIR(st.st_mode))
            return "a folder where the store keeps only instance files";
        if (!S_ISREG(st.st_mode))
            return "not a regular file";
        return nullptr;
    };
    for (const auto& [study, st] : entriesOf(studiesFd)) {
        const std::string studyRel = "studies/" + study;
        if (!S_ISDIR(st.st_mode) || !isDicomUid(study)) {
            odd(studyRel, S_ISDIR(st.st_mode) ? "a folder not named by a Study Instance UID"
                          : S_ISLNK(st.st_mode)
                              ? "a symbolic link (the store never makes one): not followed"
                              : "a file where the store keeps only study folders");
            continue;
        }
        const Fd studyFd = openDirAt(studiesFd, study);
        if (!studyFd) {
            odd(studyRel, "cannot be opened (" + why(errno) + ")");
            continue;
        }
        for (const auto& [series, st2] : entriesOf(studyFd.get())) {
            const std::string seriesRel = studyRel + "/" + series;
            if (!S_ISDIR(st2.st_mode) || !isDicomUid(series)) {
                odd(seriesRel, S_ISDIR(st2.st_mode) ? "a folder not named by a Series Instance UID"
                               : S_ISLNK(st2.st_mode)
                                   ? "a symbolic link (the store never makes one): not followed"
                                   : "a file where the store keeps only series folders");
                continue;
            }
            const Fd seriesFd = openDirAt(studyFd.get(), series);
            if (!seriesFd) {
                odd(seriesRel, "cannot be opened (" + why(errno) + ")");
                continue;
            }
            for (const auto& [file, st3] : entriesOf(seriesFd.get())) {
                const std::string rel = seriesRel + "/" + file;
                if (const char* k = kind(st3))
                    odd(rel, k);
                else
                    visit(rel, study, series, file, seriesFd.get());
            }
        }
    }
}

}  // namespace

StoreCheck StudyStore::check(const std::string& rootIn) {
    StoreCheck out;
    out.root = fs::absolute(rootIn).lexically_normal().string();
    const std::string& root = out.root;
    const Fd rootFd = openExistingStore(root);
    std::set<std::string> indexed;
    struct stat st {};
    if (::fstatat(rootFd.get(), kIndex, &st, AT_SYMLINK_NOFOLLOW) != 0) {
        out.index = "missing";
    } else if (!S_ISREG(st.st_mode)) {
        out.index = "not a regular file";
    } else {
        sqlite3* db = openIndex(root, kIndex, SQLITE_OPEN_READONLY);
        try {
            Statement integrity(db, "PRAGMA integrity_check", root);
            std::string verdict;
            while (integrity.step())
                verdict += (verdict.empty() ? "" : "; ") + integrity.text(0);
            if (verdict != "ok") {
                out.index = "damaged (" + verdict + ")";
            } else {
                out.counts = countsOf(db, root);
                Statement files(db, (std::string(kFileColumns) + "ORDER BY path").c_str(), root);
                while (files.step()) {
                    const FileRow r = fileRow(files);
                    indexed.insert(r.path);
                    Content now;
                    std::string problem = fileProblem(rootFd.get(), r, now, true);
                    if (problem.empty())
                        problem = instanceProblem(root, r.path, r.study, r.series, r.sop);
                    if (problem.empty())
                        ++out.verified;
                    else
                        out.problems.push_back({r.path, r.study, r.series, r.sop, problem});
                }
            }
        } catch (const InputError&) {
            out.index = std::string("damaged (") + sqlite3_errmsg(db) + ")";
        } catch (...) {
            sqlite3_close(db);
            throw;
        }
        sqlite3_close(db);
    }
    if (out.index != "ok")
        out.problems.insert(
            out.problems.begin(),
            {kIndex, "", "", "", "the index is " + out.index + "; " + rebuildHint(root)});
    const Fd studiesFd = openDirAt(rootFd.get(), "studies");
    if (!studiesFd) {
        if (errno != ENOENT)
            out.problems.push_back({"studies", "", "", "",
                                    errno == ELOOP || errno == ENOTDIR
                                        ? "a symbolic link or a file, not the store's folder"
                                        : "cannot be opened (" + why(errno) + ")"});
        return out;
    }
    walkStudies(
        studiesFd.get(),
        [&](const std::string& rel, const std::string& study, const std::string& series,
            const std::string&, int) {
            if (out.index == "ok" && !indexed.count(rel))
                out.problems.push_back(
                    {rel, study, series, "",
                     "not in the index (--store-rebuild indexes it if it is whole)"});
        },
        [&](const std::string& rel, const std::string& problem) {
            if (!indexed.count(rel))  // an indexed file: its row said what is wrong
                out.problems.push_back({rel, "", "", "", problem});
        });
    return out;
}

StoreRebuild StudyStore::rebuild(const std::string& rootIn) {
    StoreRebuild out;
    out.root = fs::absolute(rootIn).lexically_normal().string();
    const std::string& root = out.root;
    const Fd rootFd = openExistingStore(root);
    const Fd studiesFd = openDirAt(rootFd.get(), "studies");
    if (!studiesFd && errno != ENOENT)
        throw InputError(root + ": its studies folder " +
                         (errno == ELOOP || errno == ENOTDIR
                              ? std::string("is a symbolic link or a file, not the store's folder "
                                            "(remove it)")
                              : "cannot be opened (" + why(errno) + ")"));

    // The old index, while it still reads: which studies it held whole, and a lock that another
    // ClearView committing into the store waits on until the new index is in place.
    sqlite3* old = nullptr;
    struct OldIndex {
        sqlite3*& db;
        ~OldIndex() {
            if (db) {
                sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
                sqlite3_close(db);
            }
        }
    } oldIndex{old};
    std::map<std::string, std::set<std::string>> wasWhole;  // study -> its SOP Instance UIDs
    try {
        struct stat st {};
        if (::fstatat(rootFd.get(), kIndex, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(st.st_mode)) {
            old = openIndex(root, kIndex, SQLITE_OPEN_READWRITE);
            exec(old, root, "BEGIN EXCLUSIVE");
            Statement whole(old,
                            "SELECT study_uid, sop_uid FROM files JOIN series USING (series_uid) "
                            "JOIN studies USING (study_uid) WHERE complete = 1",
                            root);
            while (whole.step())
                wasWhole[whole.text(0)].insert(whole.text(1));
        }
    } catch (const InputError&) {
        wasWhole.clear();  // damaged: every study counts as some series only
    } catch (const OutputError& e) {
        throw OutputError(std::string(e.what()) +
                          ": it is not remade while another ClearView uses it; try again");
    }

    const std::string fresh = kNewIndex;
    for (const std::string& leftover : {fresh, fresh + "-journal", fresh + "-wal", fresh + "-shm"})
        ::unlinkat(rootFd.get(), leftover.c_str(), 0);
    sqlite3* db = openIndex(root, kNewIndex, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    struct NewIndex {
        sqlite3*& db;
        ~NewIndex() { sqlite3_close(db); }
    } newIndex{db};
    prepareSchema(db, root);
    std::vector<std::string> remove;  // inside the store: what could not be indexed
    {                                 // the statements finalised before the index closes
        exec(db, root, "BEGIN");
        IndexRows rows(db, root);
        std::map<std::string, std::string> seriesStudy, sopPath;
        std::map<std::string, std::set<std::string>> nowHeld;  // study -> its SOP Instance UIDs
        auto leave = [&](const std::string& rel, const std::string& study,
                         const std::string& series, const std::string& sop,
                         const std::string& problem) {
            out.left.push_back({rel, study, series, sop, problem + "; removed"});
            remove.push_back(rel);
        };
        if (studiesFd)
            walkStudies(
                studiesFd.get(),
                [&](const std::string& rel, const std::string& studyUid,
                    const std::string& seriesUid, const std::string& name, int seriesFd) {
                    const std::string sop =
                        name.size() > 4 && name.compare(name.size() - 4, 4, ".dcm") == 0
                            ? name.substr(0, name.size() - 4)
                            : "";
                    if (!isDicomUid(sop))
                        return leave(rel, studyUid, seriesUid, "",
                                     "not named SOP_INSTANCE_UID.dcm as the store names its files");
                    if (const auto s = seriesStudy.find(seriesUid);
                        s != seriesStudy.end() && s->second != studyUid)
                        return leave(rel, studyUid, seriesUid, sop,
                                     "its series is also a series of study " + s->second +
                                         ": one Series Instance UID for two studies");
                    if (const auto p = sopPath.find(sop); p != sopPath.end())
                        return leave(rel, studyUid, seriesUid, sop,
                                     "its SOP Instance UID is also that of " + p->second);
                    InstanceHeader h;
                    if (const std::string problem =
                            instanceProblem(root, rel, studyUid, seriesUid, sop, &h);
                        !problem.empty())
                        return leave(rel, studyUid, seriesUid, sop, problem);
                    const Fd fd(
                        ::openat(seriesFd, name.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC));
                    Content c;
                    if (!fd || !contentOf(fd.get(), c))
                        return leave(rel, studyUid, seriesUid, sop,
                                     "cannot be read (" + why(errno) + ")");
                    rows.study(h, false);
                    rows.series(h);
                    rows.file(h, c);
                    seriesStudy[seriesUid] = studyUid;
                    sopPath[sop] = rel;
                    nowHeld[studyUid].insert(sop);
                },
                [&](const std::string& rel, const std::string& problem) {
                    out.left.push_back({rel, "", "", "", problem + "; removed"});
                    remove.push_back(rel);
                });
        // Whole as before only with every instance the old index named for it.
        Statement complete(db, "UPDATE studies SET complete = 1 WHERE study_uid = ?", root);
        for (const auto& [studyUid, sops] : wasWhole) {
            const auto now = nowHeld.find(studyUid);
            if (now != nowHeld.end() &&
                std::includes(now->second.begin(), now->second.end(), sops.begin(), sops.end()))
                complete.bind(1, studyUid).run();
        }
        out.counts = countsOf(db, root);
        exec(db, root, "COMMIT");
    }
    if (sqlite3_close(db) != SQLITE_OK)
        indexFailure(db, root, "written");
    db = nullptr;

    // On disk, then in place of the old index: its journal goes first, as SQLite would otherwise
    // play a stale one back into the new file.
    const std::string index = (fs::path(root) / kIndex).string();
    {
        const Fd fd(::openat(rootFd.get(), kNewIndex, O_RDONLY | O_NOFOLLOW | O_CLOEXEC));
        if (!fd)
            throw OutputError(index + ": the new index cannot be read back (" + why(errno) + ")");
        fsyncFd(fd.get(), index + ": the new index");
    }
    for (const char* stale : {"-journal", "-wal", "-shm"})
        ::unlinkat(rootFd.get(), (std::string(kIndex) + stale).c_str(), 0);
    if (::renameat(rootFd.get(), kNewIndex, rootFd.get(), kIndex) != 0)
        throw OutputError(index + ": the new index cannot be put in place (" + why(errno) + ")");
    fsyncFd(rootFd.get(), index + ": the new index");

    // What could not be indexed goes: the store holds copies only, fetched or imported again.
    for (const std::string& rel : remove) {
        const fs::path p(rel);
        const Fd parent = openInside(rootFd.get(), p.parent_path().string(), true);
        if (parent)
            removeTreeAt(parent.get(), p.filename().string());
    }
    return out;
}

}  // namespace clearview::io::net
