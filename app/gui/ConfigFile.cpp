#include "app/gui/ConfigFile.h"

#include <QDir>
#include <QFileInfo>
#include <QJsonDocument>

#include <cstdio>

#include "core/AtomicFile.h"
#include "core/BoundedFile.h"
#include "core/Error.h"

namespace clearview::app {

ConfigJson readConfigJson(const QString& file, const std::string& what) {
    ConfigJson out;
    const std::string path = file.toStdString();
    std::string bytes;
    try {
        bytes = readWholeFile(path, what, kMaxConfigFileBytes);
    } catch (const InputError& e) {
        // No file yet is no problem; anything else there (a pipe, /dev/zero, 50 MB) is one.
        QFileInfo info(file);
        out.exists = info.exists() || info.isSymLink();
        if (out.exists)
            out.problem = printable(QString::fromStdString(e.what()), 400);
        return out;
    }
    out.exists = true;
    QJsonParseError error;
    const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(bytes), &error);
    if (doc.isNull()) {
        out.problem = QString("%1 (%2): not JSON (%3 at byte %4)")
                          .arg(printable(file), QString::fromStdString(what), error.errorString())
                          .arg(error.offset);
        return out;
    }
    if (!doc.isObject()) {
        out.problem = QString("%1 (%2): not a JSON object").arg(printable(file), what.c_str());
        return out;
    }
    out.object = doc.object();
    return out;
}

void writeConfigJson(const QString& file, const QJsonObject& object) {
    QDir().mkpath(QFileInfo(file).path());
    writeFileAtomic(file.toStdString(), QJsonDocument(object).toJson().toStdString(), true);
}

std::string printable(const std::string& text, int maxChars) {
    std::string out;
    int chars = 0;
    for (const char byte : text) {
        const auto c = static_cast<unsigned char>(byte);
        if ((c & 0xC0) != 0x80 && ++chars > maxChars) {  // a UTF-8 character starts
            out += "...";
            break;
        }
        if (c < 0x20 || c == 0x7f) {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", c);
            out += hex;
        } else {
            out += char(c);
        }
    }
    return out;
}

QString printable(const QString& text, int maxChars) {
    QString out;
    int chars = 0;
    for (const QChar c : text) {
        if (++chars > maxChars) {
            out += "...";
            break;
        }
        if (c.category() == QChar::Other_Control || c.category() == QChar::Other_Format ||
            c == QChar::LineSeparator || c == QChar::ParagraphSeparator)
            out += QString("\\x%1").arg(c.unicode(), 2, 16, QChar('0'));
        else
            out += c;
    }
    return out;
}

void ProblemList::add(const QString& problem) {
    if (++count_ <= shown_)
        first_ << printable(problem);
}

QString ProblemList::text() const {
    if (count_ == 0)
        return {};
    QString t = first_.join("\n");
    if (count_ > shown_)
        t += QString("\n... and %1 more").arg(count_ - shown_);
    return t;
}

}  // namespace clearview::app
