// A DICOM node (an archive, a PACS) as the user names it: AET@HOST:PORT, and how we talk to it.
#pragma once

#include <cstdint>
#include <string>

namespace clearview::io::net {

struct DicomNode {
    std::string aet;   // the archive's (called) AE title
    std::string host;  // name or address
    int port = 0;      // TCP port, 1-65535

    // "ORTHANC@127.0.0.1:4242", the form every message names the node in.
    std::string label() const { return aet + "@" + host + ":" + std::to_string(port); }
};

// The defaults of --max-instance-mb and --max-transfer-mb (docs/CLI.md, Archives).
constexpr std::uint64_t kDefaultMaxInstanceMb = 1024;
constexpr std::uint64_t kDefaultMaxTransferMb = 16384;

// How we talk to an archive, either kind (DicomArchive, DicomWebArchive): our own AE title, the
// longest we wait for the connection and for each answer (seconds; an HTTP answer must also keep
// a least rate once this has passed), and the most an archive may send.
struct AssociationSettings {
    std::string ourAet = "CLEARVIEW";
    int timeoutSeconds = 30;
    // C-MOVE instead of C-GET: our storage SCP listens on this port (0: C-GET).
    int movePort = 0;
    std::uint64_t maxInstanceBytes = kDefaultMaxInstanceMb << 20;  // one instance
    std::uint64_t maxTransferBytes = kDefaultMaxTransferMb << 20;  // one retrieve's answer(s)
};

// "AET@HOST:PORT" -> node. Throws UsageError naming `option` for anything else (an AE title of
// 1-16 characters without backslash, a port from 1 to 65535).
DicomNode parseDicomNode(const std::string& text, const std::string& option = "--pacs");

// Throws UsageError naming `option` unless `aet` is a valid AE title (1-16 characters, no
// backslash or control character, not only spaces).
void checkAeTitle(const std::string& aet, const std::string& option);

}  // namespace clearview::io::net
