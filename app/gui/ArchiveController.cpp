#include "app/gui/ArchiveController.h"

#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QInputDialog>
#include <QMainWindow>
#include <QMenu>
#include <QStatusBar>

#include <algorithm>

#include "app/gui/ArchiveDialog.h"
#include "app/gui/ArchiveNodes.h"
#include "app/gui/ArchiveTransfers.h"
#include "app/gui/SeriesBrowser.h"
#include "app/gui/WindowContext.h"

namespace clearview::app {

ArchiveController::ArchiveController(WindowContext& window) : window_(window) {}

ArchiveController::~ArchiveController() {
    // Children of the window for their dialogs' sake, but this controller's: they go with it.
    delete storeBrowser_.data();
    delete sender_;
    delete importer_;
    delete dialog_;
}

void ArchiveController::addMenuActions(QMenu* file) {
    file->addAction("&Archive (search, retrieve)...", this, [this] { showArchiveDialog(); })
        ->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_A));
    file->addAction("Study Stor&e...", this, [this] { showStudyStore(); })
        ->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_B));
    file->addAction("Import Folder into S&tore...", this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(
            window_.window(), "Import a DICOM folder into the study store");
        if (!dir.isEmpty())
            importFolderIntoStore(dir);
    });
}

ArchiveDialog* ArchiveController::showArchiveDialog() {
    if (!dialog_) {
        dialog_ = new ArchiveDialog(window_.window());
        connect(dialog_, &ArchiveDialog::studyRetrieved, this,
                [this](const QString& folder, const QString& series) {
                    // Exports of this study go back to where it came from by default.
                    if (const std::optional<ArchiveNode> from = dialog_->selectedNode())
                        retrieved_ = {folder.toStdString(), QString::fromStdString(from->name)};
                    // As a folder open: a study of several series shows the series browser.
                    if (series.isEmpty())
                        window_.browseFolder(folder);
                    else
                        window_.openStudy(StudyRequest{folder.toStdString(), series.toStdString(),
                                                       "", "", "", ""});
                });
    }
    dialog_->show();
    dialog_->raise();
    dialog_->activateWindow();
    return dialog_;
}

SeriesBrowser* ArchiveController::showStudyStore() {
    if (storeBrowser_)
        storeBrowser_->deleteLater();
    storeBrowser_ = new SeriesBrowser(window_.window());
    storeBrowser_->setAttribute(Qt::WA_DeleteOnClose);
    connect(storeBrowser_, &SeriesBrowser::seriesChosen, this,
            [this](const QString& folder, const QString& series) {
                window_.openStudy(
                    StudyRequest{folder.toStdString(), series.toStdString(), "", "", "", ""});
            });
    storeBrowser_->open();
    return storeBrowser_;
}

SeriesBrowser* ArchiveController::storeBrowser() const {
    return storeBrowser_;
}

void ArchiveController::importFolderIntoStore(const QString& folder) {
    if (!importer_) {
        importer_ = new StoreImporter(window_.window());
        connect(importer_, &StoreImporter::imported, this, [this](const QString& summary) {
            window_.statusBar()->showMessage(summary, 20000);
            showStudyStore();
        });
        connect(importer_, &StoreImporter::importFailed, this,
                [this](const QString& error) { window_.noteError(error); });
        connect(importer_, &StoreImporter::importCancelled, this, [this] {
            window_.statusBar()->showMessage(
                "Import cancelled: the studies copied whole before stay in "
                "the store, the one under way was not stored",
                10000);
        });
    }
    importer_->start(folder);
}

ArchiveSender* ArchiveController::sender() {
    if (!sender_) {
        sender_ = new ArchiveSender(window_.window());
        connect(sender_, &ArchiveSender::sendFailed, this,
                [this](const QString& error) { window_.noteError(error); });
    }
    return sender_;
}

std::optional<QString> ArchiveController::askArchiveToSend(const QString& title,
                                                           const QString& preferred) {
    const ArchiveNodeList list = loadArchiveNodes();
    if (list.nodes.empty())
        return QString();  // nothing configured: File > Archive... adds archives
    QDialog dialog(window_.window());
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

bool ArchiveController::send(const QString& file, const QString& nodeName, const QString& what) {
    const ArchiveNodeList list = loadArchiveNodes();
    for (const ArchiveNode& n : list.nodes)
        if (QString::fromStdString(n.name) == nodeName) {
            sender()->send(file, n, what);
            return true;
        }
    window_.showError("Cannot send " + what,
                      QString("No archive is called \"%1\" (File > Archive... lists them)%2")
                          .arg(nodeName, list.problem.isEmpty() ? "" : "\n" + list.problem));
    return false;
}

void ArchiveController::captureWritten(const QString& path) {
    lastCapture_ = path;
}

void ArchiveController::studyShown(const StudyRequest& request) {
    studyFrom_ = !retrieved_.first.empty() && request.dicomFolder.rfind(retrieved_.first, 0) == 0
                     ? retrieved_.second
                     : QString();
}

void ArchiveController::sendLastCaptureDialog() {
    if (lastCapture_.isEmpty() || !QFileInfo::exists(lastCapture_)) {
        window_.showError("Cannot send the Secondary Capture",
                          "No Secondary Capture was exported in this window yet (File > Export "
                          "DICOM Secondary Capture...)");
        return;
    }
    const ArchiveNodeList list = loadArchiveNodes();
    if (list.nodes.empty()) {
        window_.showError("Cannot send the Secondary Capture",
                          "No archive is configured: add one in File > Archive..." +
                              (list.problem.isEmpty() ? QString() : "\n" + list.problem));
        return;
    }
    QStringList names;
    for (const ArchiveNode& n : list.nodes)
        names << QString::fromStdString(n.name);
    bool ok = false;
    const QString name =
        QInputDialog::getItem(window_.window(), "Send to archive", "Send " + lastCapture_ + " to",
                              names, std::max(0, int(names.indexOf(lastSendTo_))), false, &ok);
    if (!ok)
        return;
    lastSendTo_ = name;
    send(lastCapture_, name);
}

}  // namespace clearview::app
