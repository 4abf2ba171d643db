#include "io/net/StudyStore.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>
#include <utility>

// clang-format off
#include <dcmtk/config/osconfig.h>  // first of DCMTK's headers
// clang-format on
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>

#include "io/LibraryLogs.h"
#include "io/data/Error.h"

namespace cv::io::net {

namespace fs = std::filesystem;

namespace {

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
    path TEXT NOT NULL);
)";

std::string tag(DcmItem* item, const DcmTagKey& key) {
    OFString v;
    if (item && item->findAndGetOFStringArray(key, v).good()) {
        std::string s(v.c_str());
        while (!s.empty() && s.back() == ' ')
            s.pop_back();
        return s;
    }
    return {};
}

// A UID as a file name: digits and dots, 1-64 characters (DICOM's own rule for UIDs).
bool fileSafeUid(const std::string& uid) {
    if (uid.empty() || uid.size() > 64 || uid.front() == '.')
        return false;
    for (char c : uid)
        if (!((c >= '0' && c <= '9') || c == '.'))
            return false;
    return true;
}

void fsyncPath(const fs::path& p) {
    const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || ::fsync(fd) != 0) {
        if (fd >= 0)
            ::close(fd);
        throw OutputError(p.string() + ": cannot be flushed to disk (" + std::strerror(errno) +
                          ")");
    }
    ::close(fd);
}

// One prepared statement, finalised when it goes.
class Statement {
  public:
    Statement(sqlite3* db, const char* sql, std::string where) : db_(db), where_(std::move(where)) {
        if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
            throw InputError(where_ + ": the store's index cannot be read (" + sqlite3_errmsg(db) +
                             ")");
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
            throw OutputError(where_ + ": the store's index cannot be written (" +
                              sqlite3_errmsg(db_) + ")");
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
    bool isNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
    void reset() {
        sqlite3_reset(stmt_);
        sqlite3_clear_bindings(stmt_);
    }

  private:
    sqlite3* db_;
    sqlite3_stmt* stmt_ = nullptr;
    std::string where_;
};

struct Instance {
    fs::path staged;
    std::string patientId, patientName;
    std::string studyDate, accession, studyDescription;
    std::string seriesUid, modality, seriesDescription;
    std::optional<long long> seriesNumber;
    std::string sopUid;
};

std::atomic<int> importCounter{0};

}  // namespace

struct StudyStore::Impl {
    std::string root;
    sqlite3* db = nullptr;

    void exec(const char* sql) const {
        char* message = nullptr;
        if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
            const std::string m = message ? message : "unknown error";
            sqlite3_free(message);
            throw OutputError(root + ": the store's index cannot be written (" + m + ")");
        }
    }
    fs::path indexPath() const { return fs::path(root) / "index.sqlite"; }
};

StudyStore::StudyStore(const std::string& root) : impl_(std::make_unique<Impl>()) {
    impl_->root = fs::absolute(root).lexically_normal().string();
    std::error_code ec;
    fs::create_directories(fs::path(impl_->root) / "incoming", ec);
    fs::create_directories(fs::path(impl_->root) / "studies", ec);
    if (ec)
        throw OutputError(impl_->root + ": the study store cannot be created (" + ec.message() +
                          ")");
    // Imports whose process has gone (a crash, a kill) left their folder: nothing in it was
    // indexed, so it goes.
    for (const auto& e : fs::directory_iterator(fs::path(impl_->root) / "incoming", ec)) {
        const std::string name = e.path().filename().string();
        const long pid = std::strtol(name.c_str(), nullptr, 10);
        if (pid > 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH)
            fs::remove_all(e.path(), ec);
    }
    const std::string index = impl_->indexPath().string();
    if (sqlite3_open_v2(index.c_str(), &impl_->db,
                        SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                        nullptr) != SQLITE_OK) {
        const std::string m = impl_->db ? sqlite3_errmsg(impl_->db) : "out of memory";
        sqlite3_close(impl_->db);
        throw OutputError(index + ": the store's index cannot be opened (" + m + ")");
    }
    sqlite3_busy_timeout(impl_->db, 30000);  // another ClearView importing into the same store
    try {
        impl_->exec("PRAGMA synchronous = FULL; PRAGMA foreign_keys = ON;");
        impl_->exec(kSchema);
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
    const std::string where = impl_->indexPath().string();
    if (seriesUid.empty()) {
        Statement s(impl_->db, "SELECT complete FROM studies WHERE study_uid = ?", where);
        s.bind(1, studyUid);
        if (!s.step() || s.integer(0) == 0)
            return std::nullopt;
    } else {
        Statement s(impl_->db, "SELECT 1 FROM series WHERE series_uid = ? AND study_uid = ?",
                    where);
        s.bind(1, seriesUid).bind(2, studyUid);
        if (!s.step())
            return std::nullopt;
    }
    Statement files(impl_->db,
                    "SELECT path FROM files JOIN series USING (series_uid) WHERE study_uid = ? "
                    "AND (? = '' OR series_uid = ?)",
                    where);
    files.bind(1, studyUid).bind(2, seriesUid).bind(3, seriesUid);
    int n = 0;
    while (files.step()) {
        ++n;
        if (!fs::exists(fs::path(impl_->root) / files.text(0)))
            return std::nullopt;  // gone behind our back: fetched again
    }
    if (n == 0)
        return std::nullopt;
    fs::path folder = fs::path(impl_->root) / "studies" / studyUid;
    if (!seriesUid.empty())
        folder /= seriesUid;
    return folder.string();
}

std::optional<std::string> StudyStore::seriesWithNumber(const std::string& studyUid,
                                                        long long number) const {
    Statement s(impl_->db, "SELECT series_uid FROM series WHERE study_uid = ? AND number = ?",
                impl_->indexPath().string());
    s.bind(1, studyUid).bind(2, std::optional<long long>(number));
    if (!s.step())
        return std::nullopt;
    return s.text(0);
}

std::string StudyStore::beginImport() {
    const fs::path dir = fs::path(impl_->root) / "incoming" /
                         (std::to_string(::getpid()) + "-" + std::to_string(std::time(nullptr)) +
                          "-" + std::to_string(importCounter++));
    std::error_code ec;
    fs::remove_all(dir, ec);
    if (!fs::create_directories(dir, ec))
        throw OutputError(dir.string() + ": cannot be created in the study store (" + ec.message() +
                          ")");
    return dir.string();
}

void StudyStore::abandonImport(const std::string& staging) noexcept {
    std::error_code ec;
    fs::remove_all(staging, ec);
}

std::string StudyStore::commitImport(const std::string& staging, const std::string& studyUid,
                                     const std::string& seriesUid) {
    quietDcmtk();
    if (!fileSafeUid(studyUid) || (!seriesUid.empty() && !fileSafeUid(seriesUid)))
        throw InputError("\"" + studyUid + "\" is not a DICOM UID (digits and dots)");
    std::vector<Instance> instances;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(staging, ec)) {
        if (!e.is_regular_file())
            continue;
        DcmFileFormat ff;
        if (ff.loadFileUntilTag(e.path().c_str(), EXS_Unknown, EGL_noChange, DCM_MaxReadLength,
                                ERM_autoDetect, DCM_PixelData)
                .bad())
            throw InputError(e.path().string() + ": a retrieved file that is not DICOM");
        DcmDataset* ds = ff.getDataset();
        Instance in;
        in.staged = e.path();
        in.patientId = tag(ds, DCM_PatientID);
        in.patientName = tag(ds, DCM_PatientName);
        in.studyDate = tag(ds, DCM_StudyDate);
        in.accession = tag(ds, DCM_AccessionNumber);
        in.studyDescription = tag(ds, DCM_StudyDescription);
        in.seriesUid = tag(ds, DCM_SeriesInstanceUID);
        in.modality = tag(ds, DCM_Modality);
        in.seriesDescription = tag(ds, DCM_SeriesDescription);
        in.sopUid = tag(ds, DCM_SOPInstanceUID);
        const std::string number = tag(ds, DCM_SeriesNumber);
        char* end = nullptr;
        const long long n = std::strtoll(number.c_str(), &end, 10);
        if (!number.empty() && *end == '\0')
            in.seriesNumber = n;
        if (tag(ds, DCM_StudyInstanceUID) != studyUid ||
            (!seriesUid.empty() && in.seriesUid != seriesUid))
            throw InputError(e.path().string() + ": belongs to another study or series than " +
                             studyUid);
        if (!fileSafeUid(in.seriesUid) || !fileSafeUid(in.sopUid))
            throw InputError(e.path().string() + ": its series or SOP instance UID is not valid");
        instances.push_back(std::move(in));
    }
    if (ec)
        throw OutputError(staging + ": cannot be read (" + ec.message() + ")");
    if (instances.empty())
        throw InputError("no instance of study " + studyUid + " to store");

    // The files first, each in place and on disk, then the index naming them.
    const fs::path studiesDir = fs::path(impl_->root) / "studies";
    const fs::path studyDir = studiesDir / studyUid;
    std::set<fs::path> dirs;
    for (const Instance& in : instances) {
        const fs::path dir = studyDir / in.seriesUid;
        if (dirs.insert(dir).second) {
            fs::create_directories(dir, ec);
            if (ec)
                throw OutputError(dir.string() + ": cannot be created (" + ec.message() + ")");
        }
        fs::rename(in.staged, dir / (in.sopUid + ".dcm"), ec);
        if (ec)
            throw OutputError((dir / (in.sopUid + ".dcm")).string() + ": cannot be stored (" +
                              ec.message() + ")");
    }
    for (const fs::path& d : dirs)
        fsyncPath(d);
    fsyncPath(studyDir);
    fsyncPath(studiesDir);

    const std::string where = impl_->indexPath().string();
    impl_->exec("BEGIN IMMEDIATE");
    try {
        const Instance& first = instances.front();
        Statement patient(impl_->db,
                          "INSERT INTO patients (patient_id, patient_name) VALUES (?, ?) "
                          "ON CONFLICT (patient_id, patient_name) DO NOTHING",
                          where);
        patient.bind(1, first.patientId).bind(2, first.patientName).run();
        Statement key(impl_->db,
                      "SELECT patient_key FROM patients WHERE patient_id = ? AND patient_name = ?",
                      where);
        key.bind(1, first.patientId).bind(2, first.patientName);
        if (!key.step())
            throw OutputError(where + ": the patient could not be indexed");
        const long long patientKey = key.integer(0);
        Statement study(impl_->db,
                        "INSERT INTO studies (study_uid, patient_key, study_date, accession, "
                        "description, complete) VALUES (?, ?, ?, ?, ?, ?) "
                        "ON CONFLICT (study_uid) DO UPDATE SET patient_key = excluded.patient_key, "
                        "study_date = excluded.study_date, accession = excluded.accession, "
                        "description = excluded.description, "
                        "complete = max(complete, excluded.complete)",
                        where);
        study.bind(1, studyUid)
            .bind(2, patientKey)
            .bind(3, first.studyDate)
            .bind(4, first.accession)
            .bind(5, first.studyDescription)
            .bind(6, seriesUid.empty() ? 1LL : 0LL)
            .run();
        Statement series(impl_->db,
                         "INSERT INTO series (series_uid, study_uid, number, modality, "
                         "description) VALUES (?, ?, ?, ?, ?) ON CONFLICT (series_uid) DO UPDATE "
                         "SET number = excluded.number, modality = excluded.modality, "
                         "description = excluded.description",
                         where);
        Statement file(impl_->db,
                       "INSERT INTO files (sop_uid, series_uid, path) VALUES (?, ?, ?) "
                       "ON CONFLICT (sop_uid) DO UPDATE SET series_uid = excluded.series_uid, "
                       "path = excluded.path",
                       where);
        std::set<std::string> seriesDone;
        for (const Instance& in : instances) {
            if (seriesDone.insert(in.seriesUid).second)
                series.bind(1, in.seriesUid)
                    .bind(2, studyUid)
                    .bind(3, in.seriesNumber)
                    .bind(4, in.modality)
                    .bind(5, in.seriesDescription)
                    .run();
            const fs::path rel =
                fs::path("studies") / studyUid / in.seriesUid / (in.sopUid + ".dcm");
            file.bind(1, in.sopUid).bind(2, in.seriesUid).bind(3, rel.string()).run();
        }
        impl_->exec("COMMIT");
    } catch (...) {
        sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
        throw;
    }
    abandonImport(staging);
    return studyDir.string();
}

std::vector<StoredStudyEntry> StudyStore::studies() const {
    const std::string where = impl_->indexPath().string();
    const fs::path root(impl_->root);
    Statement studies(impl_->db,
                      "SELECT study_uid, patient_id, patient_name, study_date, description, "
                      "complete FROM studies JOIN patients USING (patient_key) "
                      "ORDER BY patient_name, patient_id, study_date, study_uid",
                      where);
    Statement series(impl_->db,
                     "SELECT series_uid, number, modality, description FROM series "
                     "WHERE study_uid = ? ORDER BY number IS NULL, number, series_uid",
                     where);
    Statement files(impl_->db, "SELECT path FROM files WHERE series_uid = ?", where);
    std::vector<StoredStudyEntry> out;
    while (studies.step()) {
        StoredStudyEntry e;
        e.studyUid = studies.text(0);
        e.patientId = studies.text(1);
        e.patientName = studies.text(2);
        e.studyDate = studies.text(3);
        e.description = studies.text(4);
        e.folder = (root / "studies" / e.studyUid).string();
        e.whole = studies.integer(5) != 0;
        series.bind(1, e.studyUid);
        while (series.step()) {
            StoredSeries x;
            x.seriesUid = series.text(0);
            if (!series.isNull(1))
                x.number = int(series.integer(1));
            x.modality = series.text(2);
            x.description = series.text(3);
            x.folder = (fs::path(e.folder) / x.seriesUid).string();
            files.bind(1, x.seriesUid);
            bool present = true;
            while (files.step()) {
                ++x.files;
                present = present && fs::exists(root / files.text(0));
            }
            files.reset();
            if (present && x.files > 0)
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

ImportResult StudyStore::importFolder(const std::string& folder, const Progress& progress) {
    quietDcmtk();
    const fs::path source = fs::absolute(folder).lexically_normal();
    std::error_code ec;
    if (!fs::is_directory(source, ec))
        throw InputError(folder + ": not a folder to import from");
    // The instances, study by study (headers only: the pixels are copied, not decoded).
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
        DcmFileFormat ff;
        std::string study, sop, sopClass;
        if (ff.loadFileUntilTag(p.c_str(), EXS_Unknown, EGL_noChange, DCM_MaxReadLength,
                                ERM_autoDetect, DCM_PixelData)
                .good()) {
            study = tag(ff.getDataset(), DCM_StudyInstanceUID);
            sop = tag(ff.getDataset(), DCM_SOPInstanceUID);
            sopClass = tag(ff.getMetaInfo(), DCM_MediaStorageSOPClassUID);
        }
        // A DICOMDIR (Media Storage Directory) or anything else without an instance's UIDs.
        if (!fileSafeUid(study) || !fileSafeUid(sop) || sopClass == "1.2.840.10008.1.3.10") {
            ++result.skipped;
            continue;
        }
        byStudy[study].push_back(p);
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
            int n = 0;
            for (const fs::path& p : paths) {
                const fs::path copy = fs::path(staging) / ("i" + std::to_string(++n) + ".dcm");
                if (!fs::copy_file(p, copy, ec))
                    throw OutputError(copy.string() + ": " + p.string() +
                                      " cannot be copied into the study store (" + ec.message() +
                                      ")");
                fsyncPath(copy);
                ++done;
                if (progress && !progress(done, total))
                    throw Cancelled();
            }
            result.studyFolders.push_back(commitImport(staging, study, ""));
            result.instances += int(paths.size());
        } catch (...) {
            abandonImport(staging);
            throw;
        }
    }
    return result;
}

StoreCounts StudyStore::counts() const {
    const std::string where = impl_->indexPath().string();
    StoreCounts c;
    Statement s(impl_->db,
                "SELECT (SELECT count(*) FROM patients), (SELECT count(*) FROM studies), "
                "(SELECT count(*) FROM series), (SELECT count(*) FROM files)",
                where);
    if (s.step()) {
        c.patients = int(s.integer(0));
        c.studies = int(s.integer(1));
        c.series = int(s.integer(2));
        c.files = int(s.integer(3));
    }
    return c;
}

std::vector<std::string> StudyStore::indexedFiles() const {
    Statement s(impl_->db, "SELECT path FROM files ORDER BY path", impl_->indexPath().string());
    std::vector<std::string> out;
    while (s.step())
        out.push_back((fs::path(impl_->root) / s.text(0)).string());
    return out;
}

}  // namespace cv::io::net
