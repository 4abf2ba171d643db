// An archive the window and the CLI search, retrieve from and store to: a DICOM node over DIMSE
// (io/net/DicomArchive.h) or a DICOMweb service (io/net/DicomWebArchive.h). The same study model
// and the same errors for both: every failure throws InputError naming the archive (its label())
// and what happened, within the timeout it was opened with; a retrieve that stops part-way
// throws, and what it had written is the caller's to abandon (StudyStore).
//
// What an archive sends is data, never markup or terminal control (docs/CLI.md, Archives): its
// UIDs are checked against the DICOM UID syntax before they become paths or URLs, its text values
// lose their control characters, and its messages are cleaned and cut short (remoteText) before
// they join ours.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "io/DicomVerify.h"
#include "io/SeriesSummary.h"

namespace clearview::io::net {

// A series as an archive's search lists it: its summary (io/SeriesSummary.h says why derived; the
// number when the archive gives one) and how many instances it has.
struct SeriesInfo : SeriesSummary {
    int instances = 0;  // Number of Series Related Instances
};

// The series in the order of their Series Numbers, those without one last (a stable sort: the
// archive's order among equals), as a folder scan orders them within a study.
using io::sortBySeriesNumber;

struct StudyInfo {
    std::string studyUid, patientId, patientName, studyDate, accession, description;
    std::vector<std::string> modalities;  // Modalities in Study
    std::vector<SeriesInfo> series;
    // Why `series` is empty although the study may have some: its series search failed, or the
    // find ran out of time before it (empty: the series are those the archive listed).
    std::string seriesProblem;
};

// A study search: at most the limit asked for, each study with its series.
struct FindResult {
    std::vector<StudyInfo> studies;
    bool more = false;  // the archive holds more matching studies than the limit
};

// The most studies a find lists unless told otherwise (--limit).
constexpr int kDefaultFindLimit = 100;

// Matching keys of a study search, DICOM attribute keywords and values: PatientID, PatientName
// (with * wildcards), StudyDate (YYYYMMDD or YYYYMMDD-YYYYMMDD), AccessionNumber,
// ModalitiesInStudy, StudyInstanceUID.
using FindKeys = std::vector<std::pair<std::string, std::string>>;
// The keywords above, in that order.
const std::vector<std::string>& findKeyNames();
// Throws UsageError unless `key` is one of the keys above and `value` fits it.
void checkFindKey(const std::string& key, const std::string& value);

// Whether a UID an archive sent has the DICOM UID syntax: io/DicomVerify.h, the one rule for the
// files we read and the archives we ask alike.
using io::isDicomUid;

// Text an archive sent (an error message, a header, a value), fit to join one of our messages:
// valid UTF-8 (other bytes become U+FFFD), no control characters (C0, DEL, C1; tab and line
// breaks become spaces) and no bidirectional overrides, at most `maxBytes` (then "..." and the
// length it had).
std::string remoteText(const std::string& text, std::size_t maxBytes = 300);
// The same without the length cap: a value of the study model (a name, a description).
std::string remoteValue(const std::string& text);

// What a retrieve put into the folder it was given.
struct Retrieved {
    std::vector<std::string> files;  // one DICOM file an instance, each written and fsync'ed
    double seconds = 0;              // from the request's start to the last instance
    std::string method;              // "C-GET", "C-MOVE" or "WADO-RS"
};

// The progress of a retrieve or an import: called after each instance is safely on disk, with the
// number received so far and the number expected (0 when the archive has not said), on the
// thread that called retrieve() or importFolder(). Returning false cancels: the operation stops
// as soon as it can and throws clearview::Cancelled; nothing is indexed and the staging folder is
// the caller's to abandon.
using InstanceProgress = std::function<bool(int done, int expected)>;

class Archive {  // DicomArchive (DIMSE) and DicomWebArchive (QIDO-RS/WADO-RS/STOW-RS)
  public:
    virtual ~Archive() = default;
    // How messages name it: "ORTHANC@127.0.0.1:4242", or the service's URL.
    virtual std::string label() const = 0;
    // C-ECHO; DICOMweb: a QIDO-RS the service must answer. Throws InputError when it does not.
    virtual void echo() const = 0;
    // The studies matching the keys (at most `limit`, 1 or more), each with its series. A series
    // search that fails is that study's seriesProblem, the others listed; the series searches
    // together take at most the timeout, the studies left when it is over marked so.
    virtual FindResult findStudies(const FindKeys& keys, int limit = kDefaultFindLimit) const = 0;
    // The series of one study, by Series Number.
    virtual std::vector<SeriesInfo> findSeries(const std::string& studyUid) const = 0;
    // The study, or one series of it when seriesUid is not empty, into `folder` (which must
    // exist), one file an instance. The UIDs must be DICOM UIDs (isDicomUid; else InputError).
    // Returns only when every instance arrived, was written and belongs to that study (and series);
    // otherwise throws InputError (or Cancelled, when `progress` said so), the files already
    // written left for the caller to remove.
    virtual Retrieved retrieve(const std::string& studyUid, const std::string& seriesUid,
                               const std::string& folder,
                               const InstanceProgress& progress = {}) const = 0;
    // Stores one DICOM file. Returns its SOP Instance UID once the archive confirmed it; throws
    // InputError when the archive refuses it.
    virtual std::string store(const std::string& file) const = 0;
};

}  // namespace clearview::io::net
