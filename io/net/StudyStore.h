// The local study store: studies retrieved from an archive or imported from folders, copied into
// one folder and indexed in an SQLite database of patients, studies, series and files
// (DIR/index.sqlite; the files under DIR/studies/STUDY_UID/SERIES_UID/SOP_UID.dcm).
//
// It survives a crash at any moment: an import writes into a folder of its own under
// DIR/incoming (removed by the next store opened after the crash), every file is checked, fsync'ed
// and renamed into place, and only then does one transaction index them. The index never names a
// file that is not there; a study is held only when every file it names is present.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/net/Archive.h"

namespace cv::io::net {

struct StoreCounts {
    int patients = 0, studies = 0, series = 0, files = 0;
};

struct StoredSeries {
    std::string seriesUid, modality, description;
    std::string folder;         // DIR/studies/STUDY_UID/SERIES_UID
    std::optional<int> number;  // Series Number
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
    int instances = 0;                      // DICOM instances copied
    int skipped = 0;  // files that are not DICOM instances (a DICOMDIR, an instance without the
                      // Study and SOP Instance UIDs the store files it by)
};

class StudyStore {
  public:
    // Opens (creating it when needed) the store at `root`. Throws OutputError when the folder or
    // its index cannot be created or opened, InputError when the index is damaged.
    explicit StudyStore(const std::string& root);
    ~StudyStore();
    StudyStore(const StudyStore&) = delete;
    StudyStore& operator=(const StudyStore&) = delete;

    // $CLEARVIEW_STORE, else $XDG_CACHE_HOME/clearview/studies, else ~/.cache/clearview/studies.
    static std::string defaultRoot();

    const std::string& root() const;

    // The study's folder when the store holds the whole study (seriesUid empty), or that series
    // of it; nullopt when it does not, or when a file its index names has gone.
    std::optional<std::string> find(const std::string& studyUid,
                                    const std::string& seriesUid = "") const;

    // The UID of the series with that Series Number in a study the store indexes, if one has it.
    std::optional<std::string> seriesWithNumber(const std::string& studyUid,
                                                long long number) const;

    // A new empty folder inside the store for an import under way.
    std::string beginImport();
    // Removes an import's folder and what is in it (nothing was indexed).
    void abandonImport(const std::string& staging) noexcept;
    // Checks that every file in `staging` is a DICOM instance of `studyUid` (and of `seriesUid`
    // when it is not empty), moves them into place and indexes them in one transaction; the study
    // counts as held whole when `seriesUid` is empty. Returns the study's folder. Throws
    // InputError (a foreign or unreadable file: nothing is indexed) or OutputError.
    std::string commitImport(const std::string& staging, const std::string& studyUid,
                             const std::string& seriesUid);

    // Everything the index holds whose files are all present, by patient name and study date; a
    // series with a file gone is left out (and with it the study's `whole`).
    std::vector<StoredStudyEntry> studies() const;

    // Copies every DICOM instance under `folder` (recursively; other files skipped and counted)
    // into the store, study by study, crash-safe like a retrieve (a staging folder of its own,
    // each file checked and fsync'ed, one transaction a study); the user's folder is only read.
    // Each study imported counts as held whole. `progress` hears of each instance copied, of
    // all the folder's instances. Throws InputError when the folder cannot be read or holds no
    // DICOM instance, OutputError when the store cannot be written, Cancelled when `progress`
    // said so (the studies committed before stay, the one under way is abandoned).
    ImportResult importFolder(const std::string& folder, const Progress& progress = {});

    StoreCounts counts() const;
    // Every file the index names (absolute paths).
    std::vector<std::string> indexedFiles() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace cv::io::net
