// The main window and the archives: File > Archive... (search, retrieve), File > Study Store...
// (the series browser on the local study store), File > Import Folder into Store..., and a file
// written by the window (the Secondary Capture, the DICOM Segmentation) sent to an archive.
// It owns the archive dialog (made once and kept: a retrieve goes on while it is closed), the
// store importer, the sender and the store's browser, and what sending remembers: the Secondary
// Capture written last, the archive sent to last, and the archive the study shown was retrieved
// from (its exports go back there unless the user says otherwise). Node names and addresses are
// shown as plain text, credentials masked (ArchiveDialog.h).
#pragma once

#include <QObject>
#include <QPointer>
#include <QString>

#include <optional>
#include <string>
#include <utility>

#include "app/common/Study.h"

class QMenu;

namespace clearview::app {

class ArchiveDialog;
class ArchiveSender;
class SeriesBrowser;
class StoreImporter;
class WindowContext;

class ArchiveController : public QObject {
    Q_OBJECT
  public:
    explicit ArchiveController(WindowContext& window);
    ~ArchiveController() override;

    // File > Archive..., File > Study Store... and File > Import Folder into Store..., added to
    // `file` in that order.
    void addMenuActions(QMenu* file);
    // File > Send Last Capture to Archive...: the archive asked for, then the Secondary Capture
    // written last sent there; a dialog when there is none or no archive is configured.
    void sendLastCaptureDialog();

    // The archive dialog, shown; a retrieved study opens as a folder would.
    ArchiveDialog* showArchiveDialog();
    // The series browser on the local study store alone, made anew.
    SeriesBrowser* showStudyStore();
    SeriesBrowser* storeBrowser() const;
    // The folder's studies copied into the store (the folder is only read), with a progress
    // dialog and Cancel; then the store is shown.
    void importFolderIntoStore(const QString& folder);
    StoreImporter* storeImporter() const { return importer_; }
    // What sends files to archives (made on first use); it says how each send went.
    ArchiveSender* sender();

    // Which archive to send an export to, asked in a dialog titled `title` (`preferred` chosen
    // first, else the one sent to last): "" none (or no archive is configured), nullopt
    // cancelled.
    std::optional<QString> askArchiveToSend(const QString& title = "Export DICOM Secondary Capture",
                                            const QString& preferred = {});
    // Sends `file` to the archive named `nodeName` on a worker thread; false, with a dialog, when
    // there is no such archive. `what` names the file in messages ("the Secondary Capture").
    bool send(const QString& file, const QString& nodeName,
              const QString& what = "the Secondary Capture");
    // A Secondary Capture was written at `path`: the one File > Send Last Capture sends.
    void captureWritten(const QString& path);
    // The study opened for `request` is shown: whether it came from an archive of the dialog.
    void studyShown(const StudyRequest& request);
    // The archive the study shown was retrieved from, to send its exports back to; empty when it
    // came from elsewhere.
    const QString& studyFrom() const { return studyFrom_; }

  private:
    WindowContext& window_;
    ArchiveDialog* dialog_ = nullptr;
    StoreImporter* importer_ = nullptr;
    ArchiveSender* sender_ = nullptr;
    QPointer<SeriesBrowser> storeBrowser_;
    QString lastCapture_;  // the Secondary Capture written last
    QString lastSendTo_;   // the archive it was last sent to
    QString studyFrom_;
    std::pair<std::string, QString> retrieved_;  // the folder retrieved last, and from where
};

}  // namespace clearview::app
