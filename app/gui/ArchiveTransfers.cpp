#include "app/gui/ArchiveTransfers.h"

#include <QMainWindow>
#include <QStatusBar>

#include "app/gui/PlainText.h"

namespace clearview::app {

namespace {

QString q(const std::string& s) {
    return QString::fromStdString(s);
}

}  // namespace

StoreImporter::StoreImporter(QWidget* window, const std::string& store)
    : QObject(window),
      window_(window),
      store_(store.empty() ? io::net::StudyStore::defaultRoot() : store),
      task_(this, {.done =
                       [this](io::net::ImportResult&& r) {
                           if (dialog_)
                               dialog_->deleteLater();
                           QString summary =
                               QString(
                                   "Copied %1 instance%2 of %3 stud%4 from %5 into the "
                                   "study store %6")
                                   .arg(r.instances)
                                   .arg(r.instances == 1 ? "" : "s")
                                   .arg(r.studyFolders.size())
                                   .arg(r.studyFolders.size() == 1 ? "y" : "ies")
                                   .arg(folder_, q(store_));
                           if (r.skipped > 0)
                               summary += QString(
                                              " (%1 file%2 that are no DICOM instances "
                                              "skipped)")
                                              .arg(r.skipped)
                                              .arg(r.skipped == 1 ? "" : "s");
                           emit imported(summary);
                       },
                   .failed =
                       [this](const QString& error) {
                           if (dialog_)
                               dialog_->deleteLater();
                           showPlainError(window_, "Cannot import the folder", error);
                           emit importFailed(error);
                       },
                   .cancelled =
                       [this] {
                           if (dialog_)
                               dialog_->deleteLater();
                           emit importCancelled();
                       }}) {}

void StoreImporter::start(const QString& folder) {
    if (task_.isRunning())
        return;
    folder_ = folder;
    dialog_ = new QProgressDialog("Copying " + folder + " into the study store...", "Cancel", 0, 0,
                                  window_);
    dialog_->setWindowTitle("Import folder into store");
    dialog_->setWindowModality(Qt::WindowModal);
    dialog_->setMinimumDuration(0);
    dialog_->setAutoClose(false);
    dialog_->setAutoReset(false);
    dialog_->setValue(0);
    const QPointer<QProgressDialog> dialog = dialog_;
    connect(dialog_, &QProgressDialog::canceled, this, [this] {
        task_.cancel();
        if (dialog_)
            dialog_->setLabelText("Cancelling: the study under way is being removed...");
    });
    task_.start([folder, store = store_, dialog](const TaskControl& control) {
        io::net::StudyStore s(store);
        return s.importFolder(folder.toStdString(), [dialog, control](int done, int expected) {
            QMetaObject::invokeMethod(
                dialog,
                [dialog, done, expected] {
                    if (!dialog)
                        return;
                    dialog->setMaximum(std::max(expected, done));
                    dialog->setValue(done);
                },
                Qt::QueuedConnection);
            return !control.stopRequested();
        });
    });
}

ArchiveSender::ArchiveSender(QWidget* window)
    : QObject(window),
      window_(window),
      task_(this, {.done =
                       [this](Sent&& s) {
                           if (auto* w = qobject_cast<QMainWindow*>(window_))
                               w->statusBar()->showMessage(
                                   QString("Sent %1 to %2: stored as SOP Instance UID %3")
                                       .arg(s.file, q(s.node.name), s.sopUid),
                                   20000);
                           emit sent(s.sopUid);
                       },
                   .failed =
                       [this](const QString& error) {
                           const QString again =
                               what_ == "the Secondary Capture"
                                   ? "File > Send Last Capture to Archive tries again"
                                   : "exporting it again sends it again";
                           const QString message = (node_ ? namingNode(*node_, error) : error) +
                                                   "\n(" + file_ + " is saved; " + again + ")";
                           if (auto* w = qobject_cast<QMainWindow*>(window_))
                               w->statusBar()->clearMessage();
                           showPlainError(window_, "Cannot send " + what_, message);
                           emit sendFailed(message);
                       }}) {}

void ArchiveSender::send(const QString& file, const ArchiveNode& node, const QString& what) {
    node_ = node;
    file_ = file;
    what_ = what;
    if (auto* w = qobject_cast<QMainWindow*>(window_))
        w->statusBar()->showMessage("Sending " + file + " to " + nodeLabel(node) + "...");
    task_.start([file, node] {
        const std::string uid = sendToArchive(node.options(), file.toStdString());
        return Sent{file, q(uid), node};
    });
}

}  // namespace clearview::app
