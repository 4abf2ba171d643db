// File > Archive...: the archives the window knows (ArchiveNodes.h) with Add, Edit, Remove and
// Echo; a search (Patient ID, Patient Name with * wildcards, a study date range, modality,
// accession) whose results show as patient > study > series; Retrieve of the chosen study or
// series into the local study store on a worker thread, with a progress bar and Cancel (a
// cancelled retrieve stores nothing); then the study opens in the window as a folder would.
// What the store holds already is marked "in store" and opened from there, not fetched again.
// Every failure is a dialog naming the archive.
// The archives are added and edited in NodeEditor.h; sending and importing are
// ArchiveTransfers.h.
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
class QLayout;
class QLineEdit;
class QListWidget;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTreeWidget;
class QTreeWidgetItem;

namespace clearview::app {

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

    QWidget* buildArchivesBox();
    QWidget* buildSearchBox();
    QWidget* buildResults();
    QLayout* buildRetrieveRow();
    void connectControls();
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

}  // namespace clearview::app
