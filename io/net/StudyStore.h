// The local study store: studies retrieved from an archive, copied into one folder and indexed in
// an SQLite database of patients, studies, series and files (DIR/index.sqlite; the files under
// DIR/studies/STUDY_UID/SERIES_UID/SOP_UID.dcm).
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

namespace cv::io::net {

struct StoreCounts {
    int patients = 0, studies = 0, series = 0, files = 0;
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

    StoreCounts counts() const;
    // Every file the index names (absolute paths).
    std::vector<std::string> indexedFiles() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace cv::io::net
