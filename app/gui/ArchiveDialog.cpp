#include "app/gui/ArchiveDialog.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDateEdit>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMainWindow>
#include <QMessageBox>
#include <QProgressBar>
#include <QProgressDialog>
#include <QPushButton>
#include <QSpinBox>
#include <QStatusBar>
#include <QTimer>
#include <QTreeWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <map>
#include <sstream>

#include "app/gui/NodeEditor.h"
#include "app/gui/PlainText.h"
#include "app/gui/SeriesBrowser.h"
#include "core/Error.h"
#include "io/SeriesSummary.h"
#include "io/net/Archive.h"
#include "io/net/DicomWebArchive.h"

namespace clearview::app {

namespace {

QString q(const std::string& s) {
    return QString::fromStdString(s);
}

enum Column { What, Id, Date, Description, Modality, Instances, Held };
enum Role { StudyRole = Qt::UserRole, SeriesRole };

}  // namespace

ArchiveDialog::ArchiveDialog(QWidget* parent, const std::string& store)
    : QDialog(parent),
      store_(store.empty() ? io::net::StudyStore::defaultRoot() : store),
      echoTask_(this, {.done =
                           [this](ArchiveNode&& n) {
                               setIdle({});
                               echoResult->setText(nodeLabel(n) + " answered the echo");
                               echoResult->setStyleSheet("color: #006000");
                               emit echoed(true);
                           },
                       .failed =
                           [this](const QString& error) {
                               echoResult->setText("No answer");
                               echoResult->setStyleSheet("color: #b00000");
                               fail("The archive does not answer", error);
                               emit echoed(false);
                           }}),
      findTask_(this, {.done =
                           [this](Found&& found) {
                               showResults(found);
                               const int n = int(found.result.studies.size());
                               int unlisted = 0;
                               for (const io::net::StudyInfo& s : found.result.studies)
                                   unlisted += s.seriesProblem.empty() ? 0 : 1;
                               QString text = QString("%1 stud%2 on %3")
                                                  .arg(n)
                                                  .arg(n == 1 ? "y" : "ies")
                                                  .arg(q(found.node.name));
                               if (found.result.more)
                                   text += QString(
                                               " (more match: only the first %1 are listed; "
                                               "narrow the search)")
                                               .arg(io::net::kDefaultFindLimit);
                               if (unlisted > 0)
                                   text += QString(
                                               "; the series of %1 stud%2 could not be "
                                               "listed (see the study's row)")
                                               .arg(unlisted)
                                               .arg(unlisted == 1 ? "y" : "ies");
                               setIdle(text);
                               emit searched(n);
                           },
                       .failed =
                           [this](const QString& error) {
                               fail("Cannot search the archive", error);
                               emit searched(-1);
                           }}),
      retrieveTask_(this, {.done =
                               [this](Fetched&& f) {
                                   markStored();
                                   setIdle(q(f.log).trimmed());
                                   emit retrieveEnded(true);
                                   emit studyRetrieved(q(f.stored.folder), q(f.stored.series));
                               },
                           .failed =
                               [this](const QString& error) {
                                   resetProgress();
                                   fail("Cannot retrieve the study",
                                        error + "\nNothing was stored.");
                                   emit retrieveEnded(false);
                               },
                           .cancelled =
                               [this] {
                                   resetProgress();
                                   setIdle("Retrieve cancelled: nothing was stored");
                                   emit retrieveEnded(false);
                               }}) {
    setWindowTitle("Archive");
    setObjectName("archiveDialog");

    auto* close = new QDialogButtonBox(QDialogButtonBox::Close, this);
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(buildArchivesBox());
    layout->addWidget(buildSearchBox());
    layout->addWidget(buildResults(), 1);
    layout->addLayout(buildRetrieveRow());
    layout->addWidget(status);
    layout->addWidget(close);
    connect(close, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connectControls();

    plainLabels(this);
    loadNodes();
    resize(900, 720);
}

ArchiveDialog::~ArchiveDialog() {
    // A retrieve under way stops at its next instance and stores nothing.
    retrieveTask_.abandon();
    retrieveTask_.waitForFinished();
}

// The archives, with Add, Edit, Remove and Echo.
QWidget* ArchiveDialog::buildArchivesBox() {
    auto* nodesBox = new QGroupBox("Arc&hives", this);
    nodeList_ = new QListWidget(nodesBox);
    nodeList_->setObjectName("archiveNodes");
    nodeList_->setMaximumHeight(110);
    addButton = new QPushButton("&Add...", nodesBox);
    editButton = new QPushButton("&Edit...", nodesBox);
    removeButton = new QPushButton("Remo&ve", nodesBox);
    echoButton = new QPushButton("E&cho", nodesBox);
    echoButton->setToolTip("Checks that the archive answers (C-ECHO, or a DICOMweb query)");
    echoResult = new QLabel(nodesBox);
    echoResult->setObjectName("echoResult");
    echoResult->setWordWrap(true);
    auto* nodeButtons = new QVBoxLayout;
    for (QPushButton* b : {addButton, editButton, removeButton, echoButton})
        nodeButtons->addWidget(b);
    nodeButtons->addStretch();
    auto* nodesRow = new QHBoxLayout;
    nodesRow->addWidget(nodeList_, 1);
    nodesRow->addLayout(nodeButtons);
    auto* nodesLayout = new QVBoxLayout(nodesBox);
    nodesLayout->addLayout(nodesRow);
    nodesLayout->addWidget(echoResult);

    return nodesBox;
}

// Patient ID and name, study dates, modality, accession number.
QWidget* ArchiveDialog::buildSearchBox() {
    auto* searchBox = new QGroupBox("Search", this);
    patientId = new QLineEdit(searchBox);
    patientId->setObjectName("findPatientId");
    patientName = new QLineEdit(searchBox);
    patientName->setObjectName("findPatientName");
    patientName->setPlaceholderText("* matches anything: SMITH*");
    accession = new QLineEdit(searchBox);
    accession->setObjectName("findAccession");
    modality = new QComboBox(searchBox);
    modality->setObjectName("findModality");
    modality->setEditable(true);
    modality->addItems({"", "CT", "MR", "PT", "US", "CR", "DX", "XA", "NM", "SEG"});
    dateRange = new QCheckBox("Study da&te from", searchBox);
    dateFrom = new QDateEdit(QDate::currentDate().addDays(-7), searchBox);
    dateTo = new QDateEdit(QDate::currentDate(), searchBox);
    for (QDateEdit* d : {dateFrom, dateTo}) {
        d->setCalendarPopup(true);
        d->setDisplayFormat("yyyy-MM-dd");
        d->setEnabled(false);
    }
    connect(dateRange, &QCheckBox::toggled, dateFrom, &QWidget::setEnabled);
    connect(dateRange, &QCheckBox::toggled, dateTo, &QWidget::setEnabled);
    searchButton = new QPushButton("&Search", searchBox);
    searchButton->setDefault(true);
    auto* grid = new QGridLayout(searchBox);
    auto* idLabel = new QLabel("&Patient ID", searchBox);
    idLabel->setBuddy(patientId);
    auto* nameLabel = new QLabel("Patient &name", searchBox);
    nameLabel->setBuddy(patientName);
    auto* modLabel = new QLabel("&Modality", searchBox);
    modLabel->setBuddy(modality);
    auto* accLabel = new QLabel("Accession n&umber", searchBox);
    accLabel->setBuddy(accession);
    auto* toLabel = new QLabel("to", searchBox);
    grid->addWidget(idLabel, 0, 0);
    grid->addWidget(patientId, 0, 1);
    grid->addWidget(nameLabel, 0, 2);
    grid->addWidget(patientName, 0, 3, 1, 3);
    grid->addWidget(dateRange, 1, 0);
    grid->addWidget(dateFrom, 1, 1);
    grid->addWidget(toLabel, 1, 2, Qt::AlignRight);
    grid->addWidget(dateTo, 1, 3);
    grid->addWidget(modLabel, 2, 0);
    grid->addWidget(modality, 2, 1);
    grid->addWidget(accLabel, 2, 2);
    grid->addWidget(accession, 2, 3);
    grid->addWidget(searchButton, 2, 5);

    return searchBox;
}

// Patient > study > series, as the search found them.
QWidget* ArchiveDialog::buildResults() {
    results = new QTreeWidget(this);
    results->setObjectName("archiveResults");
    results->setHeaderLabels({"Patient / study / series", "ID / No.", "Date", "Description",
                              "Modality", "Instances", "Store"});
    results->setSelectionMode(QAbstractItemView::SingleSelection);
    results->setAlternatingRowColors(true);
    return results;
}

// Retrieve, its progress, Cancel, and the status line below them.
QLayout* ArchiveDialog::buildRetrieveRow() {
    retrieveButton = new QPushButton("&Retrieve", this);
    retrieveButton->setToolTip(
        "Fetches the chosen study or series into the local study store and "
        "opens it (what the store holds opens at once)");
    cancelButton = new QPushButton("Cance&l retrieve", this);
    cancelButton->setEnabled(false);
    progress = new QProgressBar(this);
    progress->setObjectName("retrieveProgress");
    progress->setRange(0, 1);
    progress->setValue(0);
    progress->setFormat("%v of %m instances");
    progress->setTextVisible(false);  // until a retrieve counts
    status = new QLabel(this);
    status->setObjectName("archiveStatus");
    status->setWordWrap(true);
    auto* retrieveRow = new QHBoxLayout;
    retrieveRow->addWidget(retrieveButton);
    retrieveRow->addWidget(progress, 1);
    retrieveRow->addWidget(cancelButton);

    return retrieveRow;
}

void ArchiveDialog::connectControls() {
    connect(addButton, &QPushButton::clicked, this, [this] { editNode(-1); });
    connect(editButton, &QPushButton::clicked, this, [this] { editNode(nodeList_->currentRow()); });
    connect(nodeList_, &QListWidget::itemDoubleClicked, this,
            [this] { editNode(nodeList_->currentRow()); });
    connect(removeButton, &QPushButton::clicked, this, [this] {
        const int row = nodeList_->currentRow();
        if (row < 0 || row >= int(nodes_.size()))
            return;
        nodes_.erase(nodes_.begin() + row);
        saveNodes();
        showNodes(std::min(row, int(nodes_.size()) - 1));
    });
    connect(nodeList_, &QListWidget::currentRowChanged, this, [this] { echoResult->clear(); });
    connect(echoButton, &QPushButton::clicked, this, &ArchiveDialog::echo);
    connect(searchButton, &QPushButton::clicked, this, &ArchiveDialog::search);
    for (QLineEdit* e : {patientId, patientName, accession})
        connect(e, &QLineEdit::returnPressed, this, &ArchiveDialog::search);
    connect(retrieveButton, &QPushButton::clicked, this, &ArchiveDialog::retrieve);
    connect(results, &QTreeWidget::itemDoubleClicked, this, &ArchiveDialog::retrieve);
    connect(cancelButton, &QPushButton::clicked, this, &ArchiveDialog::cancelRetrieve);
    connect(results, &QTreeWidget::currentItemChanged, this, [this] {
        const auto c = chosen();
        bool held = false;
        if (c) {
            const QTreeWidgetItem* item = results->currentItem();
            held = !item->text(Held).isEmpty();
        }
        retrieveButton->setText(held ? "&Open from Store" : "&Retrieve");
    });
    // The progress comes from the worker thread, queued onto this one.
    connect(
        this, &ArchiveDialog::instanceStored, this,
        [this](int done, int expected) {
            if (!retrieveTask_.isRunning())
                return;
            if (expected <= 0)  // the archive has not said: as many as the search found
                expected = searchedInstances_;
            progress->setRange(0, std::max({expected, done, 1}));
            progress->setValue(done);
            status->setText(QString("Retrieving from %1: %2 %3instance%4 stored")
                                .arg(busyNode_ ? q(busyNode_->name) : QString())
                                .arg(done)
                                .arg(expected > 0 ? QString("of %1 ").arg(expected) : "")
                                .arg(std::max(expected, done) == 1 ? "" : "s"));
        },
        Qt::QueuedConnection);
}

void ArchiveDialog::resetProgress() {
    progress->setRange(0, 1);
    progress->setValue(0);
    progress->setTextVisible(false);
}

bool ArchiveDialog::isBusy() const {
    return echoTask_.isRunning() || findTask_.isRunning() || retrieveTask_.isRunning();
}

void ArchiveDialog::loadNodes() {
    const ArchiveNodeList list = loadArchiveNodes();
    nodes_ = list.nodes;
    showNodes(0);
    if (!list.problem.isEmpty())  // once the dialog shows, over it
        QTimer::singleShot(0, this, [this, problem = list.problem] {
            fail("Some archives were not read", problem);
        });
}

void ArchiveDialog::saveNodes() {
    try {
        saveArchiveNodes(nodes_);
    } catch (const std::exception& e) {
        fail("Cannot keep the archives", q(e.what()));
    }
}

void ArchiveDialog::showNodes(int select) {
    nodeList_->clear();
    for (const ArchiveNode& n : nodes_)
        nodeList_->addItem(nodeLabel(n));
    if (!nodes_.empty())
        nodeList_->setCurrentRow(std::clamp(select, 0, int(nodes_.size()) - 1));
    const bool any = !nodes_.empty();
    for (QPushButton* b : {editButton, removeButton, echoButton, searchButton})
        b->setEnabled(any);
}

void ArchiveDialog::editNode(int row) {
    const bool adding = row < 0 || row >= int(nodes_.size());
    std::vector<std::string> taken;
    for (int i = 0; i < int(nodes_.size()); ++i)
        if (i != row || adding)
            taken.push_back(nodes_[std::size_t(i)].name);
    auto* editor = new NodeEditor(adding ? ArchiveNode{} : nodes_[std::size_t(row)], taken, this);
    editor->setAttribute(Qt::WA_DeleteOnClose);
    connect(editor, &QDialog::accepted, this, [this, editor, row, adding] {
        if (adding) {
            nodes_.push_back(editor->node());
            showNodes(int(nodes_.size()) - 1);
        } else if (row < int(nodes_.size())) {
            nodes_[std::size_t(row)] = editor->node();
            showNodes(row);
        }
        saveNodes();
    });
    editor->open();
}

std::optional<ArchiveNode> ArchiveDialog::selectedNode() const {
    const int row = nodeList_->currentRow();
    if (row < 0 || row >= int(nodes_.size()))
        return std::nullopt;
    return nodes_[std::size_t(row)];
}

void ArchiveDialog::setBusy(const QString& what) {
    for (QPushButton* b : {echoButton, searchButton, retrieveButton, removeButton, editButton})
        b->setEnabled(false);
    status->setText(what);
}

void ArchiveDialog::setIdle(const QString& what) {
    const bool any = !nodes_.empty();
    for (QPushButton* b : {echoButton, searchButton, removeButton, editButton})
        b->setEnabled(any);
    retrieveButton->setEnabled(true);
    cancelButton->setEnabled(false);
    busyNode_.reset();
    status->setText(what);
}

void ArchiveDialog::fail(const QString& title, const QString& error) {
    const QString message = busyNode_ ? namingNode(*busyNode_, error) : error;
    setIdle(message);
    showPlainError(this, title, message);
}

void ArchiveDialog::echo() {
    const std::optional<ArchiveNode> node = selectedNode();
    if (!node || isBusy())
        return;
    busyNode_ = node;
    echoResult->setText("Asking " + nodeLabel(*node) + "...");
    echoResult->setStyleSheet({});
    setBusy({});
    echoTask_.start([n = *node, store = store_] {
        openArchive(n.options(store))->echo();
        return n;
    });
}

void ArchiveDialog::search() {
    const std::optional<ArchiveNode> node = selectedNode();
    if (!node || isBusy())
        return;
    io::net::FindKeys keys;
    const auto add = [&keys](const char* key, const QString& value) {
        if (!value.trimmed().isEmpty())
            keys.emplace_back(key, value.trimmed().toStdString());
    };
    add("PatientID", patientId->text());
    add("PatientName", patientName->text());
    add("AccessionNumber", accession->text());
    add("ModalitiesInStudy", modality->currentText().toUpper());
    if (dateRange->isChecked())
        add("StudyDate",
            dateFrom->date().toString("yyyyMMdd") + "-" + dateTo->date().toString("yyyyMMdd"));
    try {
        for (const auto& [key, value] : keys)
            io::net::checkFindKey(key, value);
        if (dateRange->isChecked() && dateFrom->date() > dateTo->date())
            throw UsageError("the study date range ends before it starts");
    } catch (const std::exception& e) {
        status->setText(QString("Cannot search: %1").arg(e.what()).replace("--find ", ""));
        return;
    }
    busyNode_ = node;
    setBusy("Searching " + nodeLabel(*node) + "...");
    findTask_.start([n = *node, keys, store = store_] {
        Found found{n,
                    openArchive(n.options(store))->findStudies(keys, io::net::kDefaultFindLimit)};
        return found;
    });
}

void ArchiveDialog::showResults(const Found& found) {
    results->clear();
    foundOn_ = found.node.name;
    std::map<std::pair<std::string, std::string>, QTreeWidgetItem*> patients;
    for (const io::net::StudyInfo& s : found.result.studies) {
        QTreeWidgetItem*& patient = patients[{s.patientId, s.patientName}];
        if (!patient) {
            patient = new QTreeWidgetItem(results);
            const QString name = personNameText(s.patientName);
            patient->setText(What, name.isEmpty() ? "(no name)" : name);
            patient->setText(Id, q(s.patientId));
            patient->setExpanded(true);
        }
        auto* study = new QTreeWidgetItem(patient);
        QStringList modalities;
        for (const std::string& m : s.modalities)
            modalities << q(m);
        int instances = 0;
        for (const io::net::SeriesInfo& x : s.series)
            instances += x.instances;
        study->setText(What, s.description.empty() ? "Study" : q(s.description));
        study->setText(Id, s.accession.empty() ? QString() : "Acc. " + q(s.accession));
        study->setText(Date, dicomDateText(s.studyDate));
        study->setText(Description, q(s.description));
        study->setText(Modality, modalities.join("/"));
        study->setText(Instances, QString::number(instances));
        study->setToolTip(What, q(s.studyUid));
        study->setData(What, StudyRole, q(s.studyUid));
        study->setExpanded(true);
        if (!s.seriesProblem.empty()) {  // the study is there; why its series are not
            auto* problem = new QTreeWidgetItem(study);
            problem->setText(What, "Series not listed: " + q(s.seriesProblem));
            problem->setFlags(Qt::ItemIsEnabled);
        }
        for (const io::net::SeriesInfo& x : s.series) {
            auto* series = new QTreeWidgetItem(study);
            series->setText(What, x.description.empty() ? "Series" : q(x.description));
            series->setText(Id, q(io::seriesNumberText(x.number)));
            series->setText(Description, q(x.description));
            series->setText(Modality, q(x.modality));
            series->setText(Instances, QString::number(x.instances));
            series->setToolTip(What, q(x.seriesUid));
            series->setData(What, StudyRole, q(s.studyUid));
            series->setData(What, SeriesRole, q(x.seriesUid));
        }
    }
    markStored();
    for (int c = 0; c < results->columnCount(); ++c)
        results->resizeColumnToContents(c);
    if (results->topLevelItemCount() > 0 && results->topLevelItem(0)->childCount() > 0)
        results->setCurrentItem(results->topLevelItem(0)->child(0));
}

void ArchiveDialog::markStored() {
    std::optional<io::net::StudyStore> store;
    try {
        store.emplace(store_);
    } catch (const std::exception& e) {
        status->setText("The study store cannot be read: " + q(e.what()));
        return;
    }
    for (int p = 0; p < results->topLevelItemCount(); ++p) {
        QTreeWidgetItem* patient = results->topLevelItem(p);
        for (int s = 0; s < patient->childCount(); ++s) {
            QTreeWidgetItem* study = patient->child(s);
            const std::string uid = study->data(What, StudyRole).toString().toStdString();
            const bool whole = store->find(uid).has_value();
            study->setText(Held, whole ? "in store" : "");
            for (int x = 0; x < study->childCount(); ++x) {
                QTreeWidgetItem* series = study->child(x);
                const std::string su = series->data(What, SeriesRole).toString().toStdString();
                series->setText(Held, whole || store->find(uid, su) ? "in store" : "");
            }
        }
    }
    if (QTreeWidgetItem* item = results->currentItem())
        retrieveButton->setText(item->text(Held).isEmpty() ? "&Retrieve" : "&Open from Store");
}

std::optional<std::pair<std::string, std::string>> ArchiveDialog::chosen() const {
    const QTreeWidgetItem* item = results->currentItem();
    if (!item || item->data(What, StudyRole).toString().isEmpty())
        return std::nullopt;
    return std::pair{item->data(What, StudyRole).toString().toStdString(),
                     item->data(What, SeriesRole).toString().toStdString()};
}

void ArchiveDialog::retrieve() {
    if (isBusy())
        return;
    const auto c = chosen();
    if (!c) {
        status->setText("Choose a study or a series in the results first");
        return;
    }
    // The results' archive, which may no longer be the one selected in the list.
    const auto it = std::find_if(nodes_.begin(), nodes_.end(),
                                 [this](const ArchiveNode& n) { return n.name == foundOn_; });
    const std::optional<ArchiveNode> node =
        it != nodes_.end() ? std::optional(*it) : selectedNode();
    if (!node) {
        status->setText("The archive of these results is no longer in the list");
        return;
    }
    busyNode_ = node;
    searchedInstances_ = results->currentItem()->text(Instances).toInt();
    setBusy("Retrieving from " + nodeLabel(*node) + "...");
    cancelButton->setEnabled(true);
    progress->setRange(0, 0);  // busy until the first instance
    progress->setValue(0);
    progress->setTextVisible(true);
    retrieveTask_.start([this, n = *node, study = c->first, series = c->second,
                         store = store_](const TaskControl& control) {
        ArchiveOptions o = n.options(store);
        o.study = study;
        std::ostringstream log;
        const io::net::InstanceProgress onInstance = [this, control](int done, int expected) {
            emit instanceStored(done, expected);  // queued to the UI thread
            return !control.stopRequested();
        };
        StoredStudy stored = retrieveIntoStore(o, series, log, onInstance);
        if (control.stopRequested())  // Cancel pressed after the last instance: it stands,
            log << "(Cancel came after the last instance: the study is stored)\n";
        return Fetched{n, std::move(stored), log.str()};
    });
}

void ArchiveDialog::cancelRetrieve() {
    if (!retrieveTask_.isRunning())
        return;
    retrieveTask_.cancel();
    cancelButton->setEnabled(false);
    status->setText("Cancelling: the instances received so far are being removed...");
}

}  // namespace clearview::app
