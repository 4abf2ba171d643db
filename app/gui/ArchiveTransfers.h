// What the window sends to and copies into the study store besides File > Archive...
// (ArchiveDialog.h): a written file sent to an archive, a folder imported into the store. Both run
// on a worker thread; every failure is a plain-text dialog naming the archive or the folder.
#pragma once

#include <QObject>
#include <QPointer>
#include <QProgressDialog>

#include <optional>
#include <string>

#include "app/gui/ArchiveNodes.h"
#include "app/gui/BackgroundTask.h"
#include "io/net/StudyStore.h"

class QWidget;

namespace clearview::app {

// File > Import Folder into Store...: copies every DICOM instance under a folder into the store,
// study by study, with a progress dialog and Cancel (the studies copied whole before it stay, the
// one under way is not stored); then says what it copied and emits imported. The folder is only
// read.
class StoreImporter : public QObject {
    Q_OBJECT
  public:
    StoreImporter(QWidget* window, const std::string& store = "");
    void start(const QString& folder);
    bool isRunning() const { return task_.isRunning(); }
    QProgressDialog* progressDialog() const { return dialog_; }

  signals:
    void imported(const QString& summary);
    void importFailed(const QString& error);
    void importCancelled();

  private:
    QWidget* window_;
    std::string store_;
    QString folder_;
    QPointer<QProgressDialog> dialog_;
    BackgroundTask<io::net::ImportResult> task_;
};

// Sending a written file (the Secondary Capture) to an archive on a worker thread: the status bar
// of `window` says the SOP Instance UID it was stored as; a refusal is a dialog naming the
// archive and the file.
class ArchiveSender : public QObject {
    Q_OBJECT
  public:
    explicit ArchiveSender(QWidget* window);
    // `what` names the file in messages: "the Secondary Capture", "the segmentation".
    void send(const QString& file, const ArchiveNode& node,
              const QString& what = "the Secondary Capture");
    bool isSending() const { return task_.isRunning(); }

  signals:
    void sent(const QString& sopUid);
    void sendFailed(const QString& error);

  private:
    struct Sent {
        QString file, sopUid;
        ArchiveNode node;
    };
    QWidget* window_;
    std::optional<ArchiveNode> node_;
    QString file_, what_;
    BackgroundTask<Sent> task_;
};

}  // namespace clearview::app
