// File > Archive...: the archives the window knows (ArchiveNodes.h) with Add, Edit, Remove and
// Echo; a search (Patient ID, Patient Name with * wildcards, a study date range, modality,
// accession) whose results show as patient > study > series; Retrieve of the chosen study or
// series into the local study store on a worker thread, with a progress bar and Cancel (a
// cancelled retrieve stores nothing); then the study opens in the window as a folder would.
// What the store holds already is marked "in store" and opened from there, not fetched again.
// Every failure is a dialog naming the archive.
//
// ArchiveSender: the Secondary Capture export's "Send to archive" (and File > Send Last Capture
// to Archive...) on a worker thread.
//
// StoreImporter: File > Import Folder into Store..., a folder's studies copied into the store
// (the folder is only read) on a worker thread, with a progress dialog and Cancel.
//
// What an archive sends, and the nodes' names and addresses, are shown as plain text
// (Qt::PlainText) in every label and message box here, and a URL's credentials masked.
#pragma once

#include <QDialog>
#include <QPointer>
#include <QProgressDialog>

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/common/Archive.h"
#include "app/gui/ArchiveNodes.h"
#include "app/gui/BackgroundTask.h"
#include "io/net/StudyStore.h"

class QCheckBox;
class QMessageBox;
class QComboBox;
class QDateEdit;
class QLabel;
class QLineEdit;
class QListWidget;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTreeWidget;
class QTreeWidgetItem;

namespace clearview::app {

// "Radiology PACS (ORTHANC@10.0.0.5:104)", a DICOMweb URL's credentials masked: how the views
// name a node.
QString nodeLabel(const ArchiveNode& node);
// A window-modal error box over `parent` whose text is plain text, deleted when closed.
QMessageBox* showPlainError(QWidget* parent, const QString& title, const QString& message);

// Add or edit one archive: its name, DICOM (AE title, host, port, our AE title, C-GET or C-MOVE
// to a port of ours) or DICOMweb (URL), and the timeout. OK is refused, with the reason shown,
// until the node is one the CLI would take and its name is not taken.
class NodeEditor : public QDialog {
    Q_OBJECT
  public:
    NodeEditor(const ArchiveNode& node, std::vector<std::string> takenNames, QWidget* parent);
    ArchiveNode node() const;

    QLineEdit *name = nullptr, *aet = nullptr, *host = nullptr, *ourAet = nullptr, *url = nullptr;
    QComboBox *kind = nullptr, *retrieveWith = nullptr;
    QSpinBox *port = nullptr, *movePort = nullptr, *timeout = nullptr;
    QLabel* problem = nullptr;

    void accept() override;

  private:
    void showKind();
    std::vector<std::string> taken_;
};

class ArchiveDialog : public QDialog {
    Q_OBJECT
  public:
    // `store`: the study store's folder (empty: StudyStore::defaultRoot()).
    explicit ArchiveDialog(QWidget* parent, const std::string& store = "");
    ~ArchiveDialog() override;

    const std::vector<ArchiveNode>& nodes() const { return nodes_; }
    std::optional<ArchiveNode> selectedNode() const;
    std::string storeRoot() const { return store_; }
    bool isBusy() const;

    // The widgets, for the keyboard and for tests.
    QListWidget* nodeList() const { return nodeList_; }
    QPushButton *addButton = nullptr, *editButton = nullptr, *removeButton = nullptr,
                *echoButton = nullptr, *searchButton = nullptr, *retrieveButton = nullptr,
                *cancelButton = nullptr;
    QLabel *echoResult = nullptr, *status = nullptr;
    QLineEdit *patientId = nullptr, *patientName = nullptr, *accession = nullptr;
    QCheckBox* dateRange = nullptr;
    QDateEdit *dateFrom = nullptr, *dateTo = nullptr;
    QComboBox* modality = nullptr;
    QTreeWidget* results = nullptr;
    QProgressBar* progress = nullptr;

    void echo();
    void search();
    void retrieve();
    void cancelRetrieve();

  signals:
    // A retrieved study (series empty: the whole study) in the store, to open.
    void studyRetrieved(const QString& folder, const QString& series);
    // From the worker thread, each time an instance is safely on disk.
    void instanceStored(int done, int expected);
    void echoed(bool answered);
    void searched(int studies);
    void retrieveEnded(bool stored);  // false: failed or cancelled

  private:
    struct Found {
        ArchiveNode node;
        io::net::FindResult result;
    };
    struct Fetched {
        ArchiveNode node;
        StoredStudy stored;
        std::string log;
    };

    void loadNodes();
    void saveNodes();
    void editNode(int row);
    void showNodes(int select);
    void showResults(const Found& found);
    void markStored();
    void resetProgress();
    void setBusy(const QString& what);
    void setIdle(const QString& what);
    void fail(const QString& title, const QString& error);
    // The study and series of the chosen result; nullopt with the reason in status.
    std::optional<std::pair<std::string, std::string>> chosen() const;

    std::string store_;
    std::vector<ArchiveNode> nodes_;
    QListWidget* nodeList_ = nullptr;
    std::optional<ArchiveNode> busyNode_;
    std::string foundOn_;        // the archive the results come from
    int searchedInstances_ = 0;  // of the study or series being retrieved, as the search said
    BackgroundTask<ArchiveNode> echoTask_;
    BackgroundTask<Found> findTask_;
    BackgroundTask<Fetched> retrieveTask_;
};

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
