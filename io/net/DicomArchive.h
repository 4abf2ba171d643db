// Talking to a DICOM archive through DCMTK's dcmnet: C-ECHO, C-FIND (study and series level,
// Study Root), C-GET or C-MOVE (our own storage SCP listening on a port) and C-STORE.
// Every failure throws InputError naming the node (AET@HOST:PORT) and what happened: the
// association refused, the node not listening or not answering within the timeout, a retrieve
// that stopped part-way. Every wait of DCMTK's (the connection, ACSE, DIMSE and its sockets)
// comes from the timeout, so a node that stops, even mid-message, fails within it and a second
// or two. No DCMTK type leaves this header.
#pragma once

#include <string>
#include <vector>

#include "io/net/Archive.h"
#include "io/net/DicomNode.h"

namespace clearview::io::net {

class DicomArchive : public Archive {
  public:
    DicomArchive(DicomNode node, AssociationSettings settings);

    const DicomNode& node() const { return node_; }
    const AssociationSettings& settings() const { return settings_; }

    std::string label() const override { return node_.label(); }
    // C-ECHO. Throws InputError when the node does not answer it.
    void echo() const override;
    // Study-level C-FIND (cancelled once it has one match more than `limit`), then a
    // series-level one per study found, on one association, together within the timeout.
    FindResult findStudies(const FindKeys& keys, int limit = kDefaultFindLimit) const override;
    std::vector<SeriesInfo> findSeries(const std::string& studyUid) const override;

    // C-GET (settings.movePort == 0) or C-MOVE to our storage SCP on that port of the study, or
    // of one series of it when seriesUid is not empty, into `folder` (which must exist). Returns
    // only when every instance the archive announced arrived, was written and belongs to that
    // study; otherwise throws InputError (the files already written are left for the caller,
    // who owns the folder, to remove). `progress` hears of each instance written, with the count
    // the archive's pending responses announce; when it returns false the C-GET association is
    // aborted (C-MOVE: a C-CANCEL is sent, then the association aborted) and Cancelled thrown.
    Retrieved retrieve(const std::string& studyUid, const std::string& seriesUid,
                       const std::string& folder,
                       const InstanceProgress& progress = {}) const override;

    // C-STORE of one DICOM file. Returns its SOP Instance UID; throws InputError when the
    // archive refuses it.
    std::string store(const std::string& file) const override;

  private:
    DicomNode node_;
    AssociationSettings settings_;
};

}  // namespace clearview::io::net
