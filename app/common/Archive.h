// An archive as the window and the CLI use it (docs/CLI.md, Archives), a DICOM node
// (--pacs) or a DICOMweb service (--dicomweb): searching it, retrieving a study into the local
// study store unless the store holds it, and sending a Secondary Capture back. Errors:
// InputError naming the node or the URL (io/net/Archive.h).
#pragma once

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/net/Archive.h"
#include "io/net/DicomNode.h"

namespace clearview::app {

struct ArchiveOptions {
    std::string pacs;      // --pacs AET@HOST:PORT
    std::string dicomweb;  // --dicomweb URL (the service root)
    // --aet, --timeout, --max-instance-mb, --max-transfer-mb (both kinds), --move-port
    io::net::AssociationSettings association;
    io::net::FindKeys find;                  // --find KEY=VALUE...
    int limit = io::net::kDefaultFindLimit;  // --limit N: the most studies --find lists
    std::string study;                       // --study UID
    bool send = false;                       // --send
    std::string store;                       // --store DIR; empty: StudyStore::defaultRoot()

    std::string storeRoot() const;
};

// The archive the options name (--pacs or --dicomweb). Throws UsageError for neither or both.
std::unique_ptr<io::net::Archive> openArchive(const ArchiveOptions& options);

// --find: the archive's studies matching the keys (at most --limit), each with its series, as
// docs/CLI.md's JSON {"studies": [{study_uid, patient_id, patient_name, study_date, accession,
// description, modalities, series: [{series_uid, number, modality, description, instances}]
// [, series_error]}], limit, more}: `series_error` (only on a study whose series search failed)
// says why its series are not listed; `more` that the archive holds more matches than `limit`.
nlohmann::ordered_json findStudiesJson(const ArchiveOptions& options);
// The same JSON from a search's result.
nlohmann::ordered_json studiesJson(const io::net::FindResult& found, int limit);

struct StoredStudy {
    std::string folder;  // the study's folder in the store, to open as --dicom
    std::string series;  // the series asked for as a Series Instance UID; empty: any
};

// --study: the study in the store, retrieved first (the whole study, or with `series`, a Series
// Instance UID or a Series Number as --find gives it, that series) unless the store holds it.
// A study or series that is no UID (io::net::isDicomUid) is a UsageError, before any request.
// Says on `log` what was fetched, from where and how long it took, or that nothing was.
// `progress` hears of each instance retrieved (io/net/Archive.h); when it returns false the
// retrieve stops, nothing is stored, and Cancelled is thrown.
StoredStudy retrieveIntoStore(const ArchiveOptions& options, const std::string& series,
                              std::ostream& log, const io::net::Progress& progress = {});

// --send: C-STORE (DICOMweb: STOW-RS) of the file; returns its SOP Instance UID.
std::string sendToArchive(const ArchiveOptions& options, const std::string& file);

}  // namespace clearview::app
