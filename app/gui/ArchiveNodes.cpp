#include "app/gui/ArchiveNodes.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSaveFile>
#include <QStandardPaths>

#include <cctype>
#include <set>

#include "io/data/Error.h"
#include "io/net/DicomNode.h"
#include "io/net/DicomWebArchive.h"

namespace cv::app {

namespace {

const char* kindName(ArchiveNode::Kind k) {
    return k == ArchiveNode::Kind::Dicom ? "dicom" : "dicomweb";
}

std::string text(const QJsonObject& o, const char* key) {
    return o.value(key).toString().toStdString();
}

}  // namespace

std::string ArchiveNode::address() const {
    if (kind == Kind::DicomWeb)
        return url;
    return io::net::DicomNode{aet, host, port}.label();
}

QString ArchiveNode::label() const {
    return QString::fromStdString(name + " (" + address() + ")");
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
    if (n.timeoutSeconds < 1 || n.timeoutSeconds > 3600)
        throw UsageError("Timeout: whole seconds, from 1 to 3600");
    if (n.kind == ArchiveNode::Kind::DicomWeb) {
        io::net::checkDicomWebUrl(n.url, "URL");
        return;
    }
    if (n.host.empty() || n.host.find_first_of(" @") != std::string::npos)
        throw UsageError("Host: a host name or address, e.g. 127.0.0.1, got \"" + n.host + "\"");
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
    QFile f(file);
    if (!f.exists())
        return out;
    if (!f.open(QIODevice::ReadOnly)) {
        out.problem = file + ": cannot be read (" + f.errorString() + ")";
        return out;
    }
    QJsonParseError error;
    const QJsonDocument doc = QJsonDocument::fromJson(f.readAll(), &error);
    if (doc.isNull()) {
        out.problem = QString("%1: not JSON (%2 at byte %3)")
                          .arg(file, error.errorString())
                          .arg(error.offset);
        return out;
    }
    if (!doc.isObject() || !doc.object().value("nodes").isArray()) {
        out.problem = file + ": expected {\"nodes\": [...]}";
        return out;
    }
    const QJsonArray list = doc.object().value("nodes").toArray();
    std::set<std::string> names;
    QStringList problems;
    for (qsizetype i = 0; i < list.size(); ++i) {
        const QString where = QString("%1: node %2").arg(file).arg(i + 1);
        if (!list[i].isObject()) {
            problems << where + ": not an object";
            continue;
        }
        const QJsonObject o = list[i].toObject();
        ArchiveNode n;
        n.name = text(o, "name");
        const std::string kind = text(o, "kind");
        if (kind == "dicomweb")
            n.kind = ArchiveNode::Kind::DicomWeb;
        else if (kind != "dicom") {
            problems << where + ": kind \"" + QString::fromStdString(kind) +
                            "\" is neither dicom nor dicomweb";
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
            problems << where + " (" + QString::fromStdString(n.name) +
                            "): " + QString::fromStdString(e.what());
            continue;
        }
        if (!names.insert(n.name).second) {
            problems << where + ": a second node named \"" + QString::fromStdString(n.name) + "\"";
            continue;
        }
        out.nodes.push_back(n);
    }
    out.problem = problems.join("\n");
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
    QDir().mkpath(QFileInfo(file).path());
    QSaveFile f(file);  // written whole or not at all
    if (!f.open(QIODevice::WriteOnly) ||
        f.write(QJsonDocument(QJsonObject{{"version", 1}, {"nodes", list}}).toJson()) < 0 ||
        !f.commit())
        throw OutputError(file.toStdString() + ": cannot be written (" +
                          f.errorString().toStdString() + ")");
}

}  // namespace cv::app
