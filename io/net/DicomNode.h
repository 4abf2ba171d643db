// A DICOM node (an archive, a PACS) as the user names it: AET@HOST:PORT, and how we talk to it.
#pragma once

#include <string>

namespace cv::io::net {

struct DicomNode {
    std::string aet;   // the archive's (called) AE title
    std::string host;  // name or address
    int port = 0;      // TCP port, 1-65535

    // "ORTHANC@127.0.0.1:4242", the form every message names the node in.
    std::string label() const { return aet + "@" + host + ":" + std::to_string(port); }
};

// How we associate: our own AE title, and the longest we wait for the connection and for each
// message of the archive (seconds).
struct AssociationSettings {
    std::string ourAet = "CLEARVIEW";
    int timeoutSeconds = 30;
    // C-MOVE instead of C-GET: our storage SCP listens on this port (0: C-GET).
    int movePort = 0;
};

// "AET@HOST:PORT" -> node. Throws UsageError naming `option` for anything else (an AE title of
// 1-16 characters without backslash, a port from 1 to 65535).
DicomNode parseDicomNode(const std::string& text, const std::string& option = "--pacs");

// Throws UsageError naming `option` unless `aet` is a valid AE title (1-16 characters, no
// backslash or control character, not only spaces).
void checkAeTitle(const std::string& aet, const std::string& option);

}  // namespace cv::io::net
