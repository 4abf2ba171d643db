// The window and the archives: File > Archive... (ArchiveDialog), File > Study Store... (the
// series browser on the local study store), File > Import Folder into Store... (StoreImporter),
// and the Secondary Capture sent to an archive (ArchiveSender). Node names and addresses are
// shown as plain text, credentials masked (ArchiveDialog.h).
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QInputDialog>
#include <QMenu>
#include <QStatusBar>

#include "app/gui/ArchiveDialog.h"
#include "app/gui/ArchiveTransfers.h"
#include "app/gui/MainWindow.h"
#include "app/gui/NodeEditor.h"
#include "app/gui/PlainText.h"
#include "app/gui/SeriesBrowser.h"

namespace clearview::app {

void MainWindow::buildArchiveMenu(QMenu* file) {
    file->addAction("&Archive (search, retrieve)...", this, [this] { showArchiveDialog(); })
        ->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_A));
    file->addAction("Study Stor&e...", this, [this] { showStudyStore(); })
        ->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_B));
    file->addAction("Import Folder into S&tore...", this, [this] {
        const QString dir =
            QFileDialog::getExistingDirectory(this, "Import a DICOM folder into the study store");
        if (!dir.isEmpty())
            importFolderIntoStore(dir);
    });
}

ArchiveDialog* MainWindow::showArchiveDialog() {
    if (!archive_) {
        archive_ = new ArchiveDialog(this);
        connect(archive_, &ArchiveDialog::studyRetrieved, this,
                [this](const QString& folder, const QString& series) {
                    // Exports of this study go back to where it came from by default.
                    if (const std::optional<ArchiveNode> from = archive_->selectedNode())
                        retrieved_ = {folder.toStdString(), QString::fromStdString(from->name)};
                    // As a folder open: a study of several series shows the series browser.
                    if (series.isEmpty())
                        browseFolder(folder);
                    else
                        openStudy(StudyRequest{folder.toStdString(), series.toStdString(), "", "",
                                               "", ""});
                });
    }
    archive_->show();
    archive_->raise();
    archive_->activateWindow();
    return archive_;
}

SeriesBrowser* MainWindow::showStudyStore() {
    if (storeBrowser_)
        storeBrowser_->deleteLater();
    storeBrowser_ = new SeriesBrowser(this);
    storeBrowser_->setAttribute(Qt::WA_DeleteOnClose);
    connect(storeBrowser_, &SeriesBrowser::seriesChosen, this,
            [this](const QString& folder, const QString& series) {
                openStudy(StudyRequest{folder.toStdString(), series.toStdString(), "", "", "", ""});
            });
    storeBrowser_->open();
    return storeBrowser_;
}

SeriesBrowser* MainWindow::storeBrowser() const {
    return storeBrowser_;
}

void MainWindow::importFolderIntoStore(const QString& folder) {
    if (!importer_) {
        importer_ = new StoreImporter(this);
        connect(importer_, &StoreImporter::imported, this, [this](const QString& summary) {
            statusBar()->showMessage(summary, 20000);
            showStudyStore();
        });
        connect(importer_, &StoreImporter::importFailed, this,
                [this](const QString& error) { lastError_ = error; });
        connect(importer_, &StoreImporter::importCancelled, this, [this] {
            statusBar()->showMessage(
                "Import cancelled: the studies copied whole before stay in "
                "the store, the one under way was not stored",
                10000);
        });
    }
    importer_->start(folder);
}

ArchiveSender* MainWindow::archiveSender() {
    if (!sender_) {
        sender_ = new ArchiveSender(this);
        connect(sender_, &ArchiveSender::sendFailed, this,
                [this](const QString& error) { lastError_ = error; });
    }
    return sender_;
}

std::optional<QString> MainWindow::askArchiveToSend(const QString& title,
                                                    const QString& preferred) {
    const ArchiveNodeList list = loadArchiveNodes();
    if (list.nodes.empty())
        return QString();  // nothing configured: File > Archive... adds archives
    QDialog dialog(this);
    dialog.setWindowTitle(title);
    auto* form = new QFormLayout(&dialog);
    auto* to = new QComboBox(&dialog);
    to->addItem("Do not send (save the file only)");
    for (const ArchiveNode& n : list.nodes)
        to->addItem("Send to " + nodeLabel(n), QString::fromStdString(n.name));
    const int first = preferred.isEmpty() ? -1 : to->findData(preferred);
    const int last = first > 0 ? first : to->findData(lastSendTo_);
    to->setCurrentIndex(last > 0 ? last : 0);
    form->addRow("After saving", to);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() != QDialog::Accepted)
        return std::nullopt;
    lastSendTo_ = to->currentData().toString();
    return lastSendTo_;
}

bool MainWindow::sendToArchive(const QString& file, const QString& nodeName, const QString& what) {
    const ArchiveNodeList list = loadArchiveNodes();
    for (const ArchiveNode& n : list.nodes)
        if (QString::fromStdString(n.name) == nodeName) {
            archiveSender()->send(file, n, what);
            return true;
        }
    lastError_ = QString("No archive is called \"%1\" (File > Archive... lists them)%2")
                     .arg(nodeName, list.problem.isEmpty() ? "" : "\n" + list.problem);
    showPlainError(this, "Cannot send " + what, lastError_);
    return false;
}

bool MainWindow::exportAndSendSecondaryCapture(const QString& path, const QString& nodeName,
                                               int width, int height,
                                               const AnnotationOptions& annotations) {
    if (!exportSecondaryCapture(path, width, height, annotations))
        return false;
    return nodeName.isEmpty() || sendToArchive(path, nodeName);
}

void MainWindow::sendLastCaptureDialog() {
    if (lastCapture_.isEmpty() || !QFileInfo::exists(lastCapture_)) {
        showError("Cannot send the Secondary Capture",
                  "No Secondary Capture was exported in this window yet (File > Export DICOM "
                  "Secondary Capture...)");
        return;
    }
    const ArchiveNodeList list = loadArchiveNodes();
    if (list.nodes.empty()) {
        lastError_ = "No archive is configured: add one in File > Archive..." +
                     (list.problem.isEmpty() ? QString() : "\n" + list.problem);
        showPlainError(this, "Cannot send the Secondary Capture", lastError_);
        return;
    }
    QStringList names;
    for (const ArchiveNode& n : list.nodes)
        names << QString::fromStdString(n.name);
    bool ok = false;
    const QString name =
        QInputDialog::getItem(this, "Send to archive", "Send " + lastCapture_ + " to", names,
                              std::max(0, int(names.indexOf(lastSendTo_))), false, &ok);
    if (!ok)
        return;
    lastSendTo_ = name;
    sendToArchive(lastCapture_, name);
}

}  // namespace clearview::app
