// The window's own files in $XDG_CONFIG_HOME/ClearView (recent-studies.json, archive-nodes.json):
// read only as regular files of at most kMaxConfigFileBytes (never a pipe, a device such as
// /dev/zero, or a folder: core/BoundedFile.h), written whole or not at all and never onto
// anything but a regular file (core/AtomicFile.h). What is wrong in one is summarised for one
// dialog of a few lines, whatever the file holds.
#pragma once

#include <QJsonObject>
#include <QString>
#include <QStringList>

#include <cstdint>
#include <string>

namespace clearview::app {

inline constexpr std::uint64_t kMaxConfigFileBytes = std::uint64_t(1) << 20;

struct ConfigJson {
    bool exists = false;  // false: there is no such file yet (no problem)
    QJsonObject object;   // the file's top-level object, when it is one
    QString problem;      // why the file as a whole cannot be used ("" when it can)
};

// Reads `file` as one JSON object. `what` names it in messages ("the list of archives").
ConfigJson readConfigJson(const QString& file, const std::string& what);

// Writes `object` as indented JSON to `file`, making its folder; throws OutputError naming the
// file and the system's reason (and refusing a file that is a pipe, a device or a folder).
void writeConfigJson(const QString& file, const QJsonObject& object);

// `text` for a message: control characters shown as \xNN (a terminal or a label takes none raw),
// at most maxChars characters (then "...").
QString printable(const QString& text, int maxChars = 200);
std::string printable(const std::string& text, int maxChars = 200);

// The problems of a file's entries, for one dialog: how many, and the first few.
class ProblemList {
  public:
    explicit ProblemList(int shown = 5) : shown_(shown) {}
    void add(const QString& problem);  // kept (made printable) only while fewer than `shown`
    int count() const { return count_; }
    // "" when there are none; else the first ones a line each, then "... and N more".
    QString text() const;

  private:
    int shown_;
    int count_ = 0;
    QStringList first_;
};

}  // namespace clearview::app
