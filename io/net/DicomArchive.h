// Talking to a DICOM archive through DCMTK's dcmnet: C-ECHO, C-FIND (study and series level,
// Study Root), C-GET or C-MOVE (our own storage SCP listening on a port) and C-STORE.
// Every failure throws InputError naming the node (AET@HOST:PORT) and what happened: the
// association refused, the node not listening or not answering within the timeout, a retrieve
// that stopped part-way. No DCMTK type leaves this header.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/net/DicomNode.h"

namespace cv::io::net {

struct SeriesInfo {
    std::string seriesUid, modality, description;
    std::optional<int> number;  // Series Number, when the archive gives one
    int instances = 0;          // Number of Series Related Instances
};

struct StudyInfo {
    std::string studyUid, patientId, patientName, studyDate, accession, description;
    std::vector<std::string> modalities;  // Modalities in Study
    std::vector<SeriesInfo> series;
};

// Matching keys of a study-level C-FIND, DICOM attribute keywords and values: PatientID,
// PatientName (with * wildcards), StudyDate (YYYYMMDD or YYYYMMDD-YYYYMMDD), AccessionNumber,
// ModalitiesInStudy, StudyInstanceUID.
using FindKeys = std::vector<std::pair<std::string, std::string>>;
// Throws UsageError unless `key` is one of the keys above and `value` fits it.
void checkFindKey(const std::string& key, const std::string& value);

// What a retrieve put into the folder it was given.
struct Retrieved {
    std::vector<std::string> files;  // one DICOM file an instance, each written and fsync'ed
    double seconds = 0;              // from the association's start to the last instance
    std::string method;              // "C-GET" or "C-MOVE"
};

class DicomArchive {
  public:
    DicomArchive(DicomNode node, AssociationSettings settings);

    const DicomNode& node() const { return node_; }
    const AssociationSettings& settings() const { return settings_; }

    // C-ECHO. Throws InputError when the node does not answer it.
    void echo() const;
    // Study-level C-FIND, then a series-level one per study found.
    std::vector<StudyInfo> findStudies(const FindKeys& keys) const;
    std::vector<SeriesInfo> findSeries(const std::string& studyUid) const;

    // C-GET (settings.movePort == 0) or C-MOVE to our storage SCP on that port of the study, or
    // of one series of it when seriesUid is not empty, into `folder` (which must exist). Returns
    // only when every instance the archive announced arrived, was written and belongs to that
    // study; otherwise throws InputError (the files already written are left for the caller,
    // who owns the folder, to remove).
    Retrieved retrieve(const std::string& studyUid, const std::string& seriesUid,
                       const std::string& folder) const;

    // C-STORE of one DICOM file. Returns its SOP Instance UID; throws InputError when the
    // archive refuses it.
    std::string store(const std::string& file) const;

  private:
    DicomNode node_;
    AssociationSettings settings_;
};

}  // namespace cv::io::net
