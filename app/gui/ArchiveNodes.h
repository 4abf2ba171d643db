// The archives the window knows (File > Archive...): DICOM nodes (their AE title, host and port,
// our AE title, C-GET or C-MOVE to a port of ours, a timeout) and DICOMweb services (a URL), kept
// in $XDG_CONFIG_HOME/ClearView/archive-nodes.json. Checked with the CLI's rules (--pacs, --aet,
// --timeout, --move-port, --dicomweb: docs/CLI.md, Archives), so a node the window takes is one the
// CLI takes too.
#pragma once

#include <QString>

#include <string>
#include <vector>

#include "app/common/Archive.h"

namespace clearview::app {

struct ArchiveNode {
    enum class Kind { Dicom, DicomWeb };
    std::string name;  // the user's name for it ("Radiology PACS"); unique in the list
    Kind kind = Kind::Dicom;
    // DICOM
    std::string aet, host;
    int port = 104;
    std::string ourAet = "CLEARVIEW";
    int movePort = 0;  // C-MOVE to our storage SCP on this port; 0: C-GET
    // DICOMweb: the service root, http(s)://host[:port]/path
    std::string url;
    int timeoutSeconds = 30;

    // "ORTHANC@127.0.0.1:4242" or the URL: how every message names the node.
    std::string address() const;
    // "Radiology PACS (ORTHANC@127.0.0.1:4242)".
    QString label() const;
    // The options the CLI would be given for it (--pacs or --dicomweb, --aet, --timeout,
    // --move-port), the study store `store` (empty: the default one). Throws UsageError.
    ArchiveOptions options(const std::string& store = "") const;
};

// Throws UsageError naming the field and the problem unless the node is one the CLI would take
// (and its name and host hold no control character).
void checkArchiveNode(const ArchiveNode& node);

// $XDG_CONFIG_HOME/ClearView/archive-nodes.json.
QString archiveNodesFile();

// A list holds at most this many archives; more are not read (and said so).
inline constexpr int kMaxArchiveNodes = 1000;

struct ArchiveNodeList {
    std::vector<ArchiveNode> nodes;
    // Empty, or why the file (or nodes in it) were not taken, for one dialog of a few lines: the
    // file named, what is wrong with it, or how many nodes were not taken and why for the first
    // few (app/gui/ConfigFile.h). The nodes that were fine are kept.
    QString problem;
};
// The nodes in the file (a regular file of at most 1 MB: app/gui/ConfigFile.h); none (no problem)
// when there is no file yet.
ArchiveNodeList loadArchiveNodes(const QString& file = archiveNodesFile());
// Writes them (the whole file or nothing, never onto a pipe or a device); throws OutputError
// naming the file and the reason.
void saveArchiveNodes(const std::vector<ArchiveNode>& nodes,
                      const QString& file = archiveNodesFile());

}  // namespace clearview::app
