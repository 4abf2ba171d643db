// Talking to a DICOMweb service through libcurl: QIDO-RS to search (studies and their series, as
// application/dicom+json), WADO-RS to retrieve a study or a series (a multipart/related answer
// parsed as it arrives, each instance streamed to its own file, checked with DCMTK to be of the
// study asked for and fsync'ed), STOW-RS to store one file. The same study model, progress and
// errors as DicomArchive (io/net/Archive.h): every failure throws InputError naming the service's
// URL and what happened (not listening, not answering within the timeout, an HTTP error, an
// answer cut off part-way). No curl type leaves this header.
#pragma once

#include <string>
#include <vector>

#include "io/net/Archive.h"

namespace cv::io::net {

// A DICOMweb service root as the user gives it: http:// or https://, a host, then an optional
// port and path; returned without a trailing slash. Throws UsageError naming `option` otherwise.
std::string checkDicomWebUrl(const std::string& url, const std::string& option = "--dicomweb");

class DicomWebArchive : public Archive {
  public:
    // `url` the service root (checkDicomWebUrl); `timeoutSeconds` the longest we wait for the
    // connection and, once connected, for the next byte.
    DicomWebArchive(const std::string& url, int timeoutSeconds = 30);

    const std::string& url() const { return url_; }
    std::string label() const override { return url_; }

    // QIDO-RS of one study (limit=1): the service must answer it with DICOM JSON.
    void echo() const override;
    // QIDO-RS /studies with the keys, then /studies/UID/series of each study found.
    std::vector<StudyInfo> findStudies(const FindKeys& keys) const override;
    std::vector<SeriesInfo> findSeries(const std::string& studyUid) const override;
    // WADO-RS /studies/UID (or /studies/UID/series/UID), the instances as stored
    // (transfer-syntax=*), after a QIDO-RS of the series for the count to expect. Returns only
    // when the closing boundary came and every instance the search announced arrived, each of
    // that study (and series); `progress` hears of each written. Cancelling aborts the transfer.
    Retrieved retrieve(const std::string& studyUid, const std::string& seriesUid,
                       const std::string& folder, const Progress& progress = {}) const override;
    // STOW-RS of the file to /studies. Returns its SOP Instance UID; throws InputError when the
    // service lists it as failed, or does not list it as stored.
    std::string store(const std::string& file) const override;

  private:
    std::string url_;
    int timeoutSeconds_;
};

}  // namespace cv::io::net
