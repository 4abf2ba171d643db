#include "app/gui/ArchiveNodes.h"

#include <QJsonArray>
#include <QJsonObject>
#include <QStandardPaths>

#include <algorithm>
#include <cctype>
#include <set>

#include "app/gui/ConfigFile.h"
#include "core/Error.h"
#include "io/net/DicomNode.h"
#include "io/net/DicomWebArchive.h"

namespace clearview::app {

namespace {

const char* kindName(ArchiveNode::Kind k) {
    return k == ArchiveNode::Kind::Dicom ? "dicom" : "dicomweb";
}

std::string text(const QJsonObject& o, const char* key) {
    return o.value(key).toString().toStdString();
}

bool hasControlCharacter(const std::string& s) {
    for (char c : s)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
            return true;
    return false;
}

constexpr std::size_t kMaxNodeNameBytes = 200;

}  // namespace

std::string ArchiveNode::address() const {
    if (kind == Kind::DicomWeb)
        return url;
    return io::net::DicomNode{aet, host, port}.label();
}

QString ArchiveNode::label() const {  // shown: never a password
    return QString::fromStdString(name + " (" + io::net::maskedUrl(address()) + ")");
}

ArchiveOptions ArchiveNode::options(const std::string& store) const {
    checkArchiveNode(*this);
    ArchiveOptions o;
    if (kind == Kind::Dicom) {
        o.pacs = address();
        o.association.ourAet = ourAet;
        o.association.movePort = movePort;
    } else {
        o.dicomweb = io::net::checkDicomWebUrl(url, "URL");
    }
    o.association.timeoutSeconds = timeoutSeconds;
    o.store = store;
    return o;
}

void checkArchiveNode(const ArchiveNode& n) {
    bool named = false;
    for (char c : n.name)
        named |= !std::isspace(static_cast<unsigned char>(c));
    if (!named)
        throw UsageError("Name: give the archive a name");
    if (hasControlCharacter(n.name))
        throw UsageError("Name: \"" + printable(n.name) + "\" holds a control character");
    if (n.name.size() > kMaxNodeNameBytes)
        throw UsageError("Name: at most " + std::to_string(kMaxNodeNameBytes) +
                         " characters, not " + std::to_string(n.name.size()));
    if (n.timeoutSeconds < 1 || n.timeoutSeconds > 3600)
        throw UsageError("Timeout: whole seconds, from 1 to 3600");
    if (n.kind == ArchiveNode::Kind::DicomWeb) {
        io::net::checkDicomWebUrl(n.url, "URL");
        return;
    }
    // A host is printed in every message and log line, and given to the resolver: no control
    // characters (a terminal's escape codes), no spaces, at most a DNS name's 253 characters.
    if (n.host.empty() || n.host.size() > 253 || hasControlCharacter(n.host) ||
        n.host.find_first_of(" @/") != std::string::npos)
        throw UsageError("Host: a host name or address, e.g. 127.0.0.1, got \"" +
                         printable(n.host) + "\"");
    io::net::parseDicomNode(n.address(), "AE title, host and port");
    io::net::checkAeTitle(n.ourAet, "Our AE title");
    if (n.movePort < 0 || n.movePort > 65535)
        throw UsageError("C-MOVE port: a port number, from 1 to 65535 (or C-GET)");
}

QString archiveNodesFile() {
    return QStandardPaths::writableLocation(QStandardPaths::GenericConfigLocation) +
           "/ClearView/archive-nodes.json";
}

ArchiveNodeList loadArchiveNodes(const QString& file) {
    ArchiveNodeList out;
    const ConfigJson config = readConfigJson(file, "the list of archives");
    if (!config.problem.isEmpty()) {
        out.problem = config.problem;
        return out;
    }
    if (!config.exists)
        return out;
    if (!config.object.value("nodes").isArray()) {
        out.problem = printable(file) + ": expected {\"nodes\": [...]}";
        return out;
    }
    const QJsonArray list = config.object.value("nodes").toArray();
    std::set<std::string> names;
    ProblemList problems;
    const qsizetype read = std::min<qsizetype>(list.size(), kMaxArchiveNodes);
    for (qsizetype i = 0; i < read; ++i) {
        const QString where = QString("node %1").arg(i + 1);
        if (!list[i].isObject()) {
            problems.add(where + ": not an object");
            continue;
        }
        const QJsonObject o = list[i].toObject();
        ArchiveNode n;
        n.name = text(o, "name");
        const std::string kind = text(o, "kind");
        if (kind == "dicomweb")
            n.kind = ArchiveNode::Kind::DicomWeb;
        else if (kind != "dicom") {
            problems.add(where + ": kind \"" + QString::fromStdString(kind) +
                         "\" is neither dicom nor dicomweb");
            continue;
        }
        n.aet = text(o, "aet");
        n.host = text(o, "host");
        n.port = o.value("port").toInt(0);
        n.ourAet = o.contains("our_aet") ? text(o, "our_aet") : n.ourAet;
        n.movePort = o.value("move_port").toInt(0);
        n.url = text(o, "url");
        n.timeoutSeconds = o.value("timeout").toInt(n.timeoutSeconds);
        try {
            checkArchiveNode(n);
        } catch (const std::exception& e) {
            problems.add(where + " (" + QString::fromStdString(printable(n.name, 60)) +
                         "): " + QString::fromStdString(e.what()));
            continue;
        }
        if (!names.insert(n.name).second) {
            problems.add(where + ": a second node named \"" + QString::fromStdString(n.name) +
                         "\"");
            continue;
        }
        out.nodes.push_back(n);
    }
    const qsizetype unread = list.size() - read;
    if (problems.count() > 0 || unread > 0) {
        const qsizetype bad = problems.count() + unread;
        out.problem = QString("%1 of the %2 archives in %3 were not read")
                          .arg(bad)
                          .arg(list.size())
                          .arg(printable(file));
        if (unread > 0)
            out.problem += QString(" (only the first %1 are read)").arg(kMaxArchiveNodes);
        if (problems.count() > 0)
            out.problem += ":\n" + problems.text();
    }
    return out;
}

void saveArchiveNodes(const std::vector<ArchiveNode>& nodes, const QString& file) {
    QJsonArray list;
    for (const ArchiveNode& n : nodes) {
        QJsonObject o{{"name", QString::fromStdString(n.name)},
                      {"kind", kindName(n.kind)},
                      {"timeout", n.timeoutSeconds}};
        if (n.kind == ArchiveNode::Kind::Dicom) {
            o["aet"] = QString::fromStdString(n.aet);
            o["host"] = QString::fromStdString(n.host);
            o["port"] = n.port;
            o["our_aet"] = QString::fromStdString(n.ourAet);
            o["move_port"] = n.movePort;
        } else {
            o["url"] = QString::fromStdString(n.url);
        }
        list.append(o);
    }
    writeConfigJson(file, QJsonObject{{"version", 1}, {"nodes", list}});
}

QString nodeLabel(const ArchiveNode& node) {
    return QString::fromStdString(node.name + " (" + io::net::maskedUrl(node.address()) + ")");
}

QString namingNode(const ArchiveNode& node, const QString& error) {
    if (error.contains(QString::fromStdString(io::net::maskedUrl(node.address()))))
        return QString::fromStdString(node.name) + ": " + error;
    return nodeLabel(node) + ": " + error;
}

}  // namespace clearview::app
