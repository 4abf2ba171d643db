// A DICOM archive as the window and the CLI use it (../shared/CLI.md, "Archives"): searching it,
// retrieving a study into the local study store unless the store holds it, and sending a
// Secondary Capture back. Errors: InputError naming the node (io/net/DicomArchive.h).
#pragma once

#include <iosfwd>
#include <string>

#include <nlohmann/json.hpp>

#include "io/net/DicomArchive.h"
#include "io/net/DicomNode.h"

namespace cv::app {

struct ArchiveOptions {
    std::string pacs;                          // --pacs AET@HOST:PORT
    io::net::AssociationSettings association;  // --aet, --timeout, --move-port
    io::net::FindKeys find;                    // --find KEY=VALUE...
    std::string study;                         // --study UID
    bool send = false;                         // --send
    std::string store;                         // --store DIR; empty: StudyStore::defaultRoot()

    std::string storeRoot() const;
};

// --find: the archive's studies matching the keys, each with its series, as CLI.md's JSON
// {"studies": [{study_uid, patient_id, patient_name, study_date, accession, description,
// modalities, series: [{series_uid, number, modality, description, instances}]}]}.
nlohmann::ordered_json findStudiesJson(const ArchiveOptions& options);

struct StoredStudy {
    std::string folder;  // the study's folder in the store, to open as --dicom
    std::string series;  // the series asked for as a Series Instance UID; empty: any
};

// --study: the study in the store, retrieved first (the whole study, or with `series`, a Series
// Instance UID or a Series Number as --find gives it, that series) unless the store holds it.
// Says on `log` what was fetched, from where and how long it took, or that nothing was.
StoredStudy retrieveIntoStore(const ArchiveOptions& options, const std::string& series,
                              std::ostream& log);

// --send: C-STORE of the file; returns its SOP Instance UID.
std::string sendToArchive(const ArchiveOptions& options, const std::string& file);

}  // namespace cv::app
