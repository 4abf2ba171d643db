// The local study store: studies retrieved from an archive or imported from folders, copied into
// one folder and indexed in an SQLite database of patients, studies, series and files
// (DIR/index.sqlite; the files under DIR/studies/STUDY_UID/SERIES_UID/SOP_UID.dcm). See
// docs/CLI.md, "The study store".
//
// It holds only whole instances: every file is read to its end before it is taken
// (io/DicomVerify.h), and the index keeps each file's size and content digest, so a file that has
// gone, cannot be opened or has changed since is not held and is fetched again. It survives a crash
// at any moment: an import writes into a folder of its own under DIR/incoming (removed by the next
// store opened after the crash), every file is checked, fsync'ed and renamed into place, and only
// then does one transaction index them. Each row names its study, series and instance: a Series or
// SOP Instance UID that another study (or series) already has is refused, naming both. It never
// writes outside DIR: every file and folder below it is opened relative to it without following a
// symbolic link, and a UID becomes a file name only when it is a DICOM UID.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/net/Archive.h"

namespace clearview::io::net {

struct StoreCounts {
    int patients = 0, studies = 0, series = 0, files = 0;
};

// A series the store holds: its summary (io/SeriesSummary.h says why derived), where and how many.
struct StoredSeries : SeriesSummary {
    std::string folder;  // DIR/studies/STUDY_UID/SERIES_UID
    int files = 0;
};

struct StoredStudyEntry {
    std::string studyUid, patientId, patientName, studyDate, description;
    std::string folder;  // DIR/studies/STUDY_UID, to open as --dicom
    bool whole = false;  // the whole study was retrieved (or imported), not only some series
    std::vector<StoredSeries> series;  // by Series Number
};

// What importFolder() copied into the store.
struct ImportResult {
    std::vector<std::string> studyFolders;  // one a study, in the store
    int instances = 0;                      // DICOM instances stored (a file found twice: once)
    int skipped = 0;  // files that are not DICOM instances (a DICOMDIR, an instance without the
                      // Study and SOP Instance UIDs the store files it by)
};

// What commitImport() stored.
struct CommittedImport {
    std::string folder;  // DIR/studies/STUDY_UID
    int instances = 0;   // instances stored: one sent twice, byte for byte, counts once
};

// One thing --store-check found wrong, or one file --store-rebuild left out of the index.
struct StoreProblem {
    std::string path;  // inside the store: "studies/S/SER/SOP.dcm", "index.sqlite"
    std::string studyUid, seriesUid, sopUid;  // as the index (or the folders) name it
    std::string problem;                      // in words
};

struct StoreCheck {
    std::string root;
    std::string index = "ok";  // "ok", or what is wrong with the index itself
    StoreCounts counts;        // what the index holds
    int verified = 0;          // indexed files read whole and found as indexed
    std::vector<StoreProblem> problems;
    bool ok() const { return index == "ok" && problems.empty(); }
};

struct StoreRebuild {
    std::string root;
    StoreCounts counts;              // what the new index holds
    std::vector<StoreProblem> left;  // files under studies/ it does not index, and why
};

class StudyStore {
  public:
    // Opens (creating it when needed) the store at `root`. Throws OutputError when the folder or
    // its index cannot be created or opened, InputError when the index is damaged (the message
    // gives the --store-rebuild command that remakes it).
    explicit StudyStore(const std::string& root);
    ~StudyStore();
    StudyStore(const StudyStore&) = delete;
    StudyStore& operator=(const StudyStore&) = delete;

    // $CLEARVIEW_STORE, else $XDG_CACHE_HOME/clearview/studies, else ~/.cache/clearview/studies.
    static std::string defaultRoot();

    const std::string& root() const;

    // The study's folder when the store holds the whole study (seriesUid empty), or that series
    // of it; nullopt when it does not, or when a file its index names has gone, cannot be opened
    // or is no longer what was stored (its size or content changed): then it is fetched again.
    std::optional<std::string> find(const std::string& studyUid,
                                    const std::string& seriesUid = "") const;

    // The UID of the series with that Series Number in a study the store indexes, if one has it.
    std::optional<std::string> seriesWithNumber(const std::string& studyUid, int number) const;

    // A new empty folder inside the store for an import under way.
    std::string beginImport();
    // Removes an import's folder and what is in it (nothing was indexed).
    void abandonImport(const std::string& staging) noexcept;
    // Checks that every file in `staging` is a whole DICOM instance (io/DicomVerify.h) of
    // `studyUid` (and of `seriesUid` when it is not empty), that no Series or SOP Instance UID
    // of it is already another study's or series', and that no SOP Instance UID comes twice with
    // different content; then moves them into place and indexes them in one transaction. The
    // study counts as held whole when `seriesUid` is empty. `source` names where the files came
    // from in messages ("the archive ORTHANC@127.0.0.1:4242"). Throws InputError (nothing is
    // stored or indexed) or OutputError.
    CommittedImport commitImport(const std::string& staging, const std::string& studyUid,
                                 const std::string& seriesUid, const std::string& source);

    // Everything the index holds whose files are all held (as find() decides), by patient name
    // and study date; a series with a file not held is left out (and with it the study's
    // `whole`).
    std::vector<StoredStudyEntry> studies() const;

    // Copies every DICOM instance under `folder` (recursively; other files skipped and counted)
    // into the store, study by study, crash-safe like a retrieve (a staging folder of its own,
    // each file checked whole and fsync'ed, one transaction a study); the user's folder is only
    // read. Each study imported counts as held whole. `progress` hears of each instance copied,
    // of all the folder's instances. Throws InputError when the folder cannot be read, holds no
    // DICOM instance, or holds a damaged one (naming it: its study is not imported, nor any
    // after it), OutputError when the store cannot be written, Cancelled when `progress` said so
    // (the studies committed before stay, the one under way is abandoned).
    ImportResult importFolder(const std::string& folder, const InstanceProgress& progress = {});

    StoreCounts counts() const;
    // Every file the index names (absolute paths).
    std::vector<std::string> indexedFiles() const;

    // --store-check: the index's own integrity, every file it names read whole against it (size,
    // content digest, and as a DICOM instance of the UIDs it is indexed by), and every file or
    // symbolic link under DIR/studies it does not name. Changes nothing. Throws InputError when
    // `root` holds no study store.
    static StoreCheck check(const std::string& root);
    // --store-rebuild: remakes the index from the files under DIR/studies, each read whole and
    // indexed only where its UIDs say it lies (no symbolic link followed, no UID clash), into a
    // new index file renamed over the old one once complete: a crash leaves the old index as it
    // was. The studies the old index held whole stay whole where it can still be read and every
    // file it named is indexed again. Throws InputError when `root` holds no study store,
    // OutputError when the new index cannot be written.
    static StoreRebuild rebuild(const std::string& root);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace clearview::io::net
