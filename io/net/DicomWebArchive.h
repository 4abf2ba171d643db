// Talking to a DICOMweb service through libcurl: QIDO-RS to search (studies and their series, as
// application/dicom+json), WADO-RS to retrieve a study or a series (a multipart/related answer
// parsed as it arrives, each instance streamed to its own file, checked with DCMTK to be of the
// study asked for and fsync'ed), STOW-RS to store one file. The same study model, progress and
// errors as DicomArchive (io/net/Archive.h): every failure throws InputError naming the service's
// URL (its credentials masked) and what happened (not listening, not answering within the
// timeout, too slow, too large, an HTTP error, an answer cut off part-way). No curl type leaves
// this header.
//
// Every request is bounded (docs/CLI.md, Archives): nothing for --timeout seconds ends it, and
// so does an answer slower than kMinBytesPerSecond once --timeout has passed (a request may take
// --timeout plus its bytes at that rate); a search answer is at most 64 MB of JSON nested at
// most 32 deep, an instance at most maxInstanceBytes, a retrieve's answer at most
// maxTransferBytes. Redirects are followed on the same host only, never from https to http.
#pragma once

#include <string>
#include <vector>

#include "io/net/Archive.h"
#include "io/net/DicomNode.h"
#include "io/net/Urls.h"

namespace clearview::io::net {

// The least rate of an answer once the timeout has passed, bytes a second.
constexpr double kMinBytesPerSecond = 16 * 1024;

class DicomWebArchive : public Archive {
  public:
    // `url` the service root (checkDicomWebUrl); `timeoutSeconds` the longest we wait for the
    // connection and, once connected, for the next byte (the limits otherwise the defaults).
    explicit DicomWebArchive(const std::string& url, int timeoutSeconds = 30);
    // The timeout and the size limits from `settings` (its AE titles and ports do not apply).
    DicomWebArchive(const std::string& url, AssociationSettings settings);

    const std::string& url() const { return url_; }
    // The URL with its credentials masked.
    std::string label() const override { return label_; }

    // QIDO-RS of one study (limit=1): the service must answer it with DICOM JSON.
    void echo() const override;
    // QIDO-RS /studies with the keys (limit: one more than asked, to know whether there are
    // more), then /studies/UID/series of each study found, together within the timeout.
    FindResult findStudies(const FindKeys& keys, int limit = kDefaultFindLimit) const override;
    std::vector<SeriesInfo> findSeries(const std::string& studyUid) const override;
    // WADO-RS /studies/UID (or /studies/UID/series/UID), the instances as stored
    // (transfer-syntax=*), after a QIDO-RS of the series for the count to expect. Returns only
    // when the closing boundary came and every instance the search announced arrived (and no
    // more), each of that study (and series); `progress` hears of each written. Cancelling
    // aborts the transfer.
    Retrieved retrieve(const std::string& studyUid, const std::string& seriesUid,
                       const std::string& folder,
                       const InstanceProgress& progress = {}) const override;
    // STOW-RS of the file to /studies. Returns its SOP Instance UID; throws InputError when the
    // service lists it as failed, or does not list it as stored.
    std::string store(const std::string& file) const override;

  private:
    std::string url_, label_;
    AssociationSettings settings_;
};

}  // namespace clearview::io::net
