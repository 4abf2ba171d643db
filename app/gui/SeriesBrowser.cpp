#include "app/gui/SeriesBrowser.h"

#include <QDialogButtonBox>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTabWidget>
#include <QTableWidget>
#include <QVBoxLayout>

#include <filesystem>
#include <vector>

#include "io/SeriesSummary.h"
#include "io/net/StudyStore.h"

namespace clearview::app {

namespace {

// A number cell that sorts as a number ("10" after "9"), whatever text it shows.
class NumberItem : public QTableWidgetItem {
  public:
    NumberItem(double v, const QString& text) : QTableWidgetItem(text), value_(v) {}
    bool operator<(const QTableWidgetItem& other) const override {
        if (const auto* n = dynamic_cast<const NumberItem*>(&other))
            return value_ < n->value_;
        return QTableWidgetItem::operator<(other);
    }

  private:
    double value_;
};

QTableWidgetItem* numberItem(double v, const QString& text) {
    return new NumberItem(v, text);
}

QTableWidget* newTable(const QStringList& headers, QWidget* parent) {
    auto* table = new QTableWidget(0, int(headers.size()), parent);
    table->setHorizontalHeaderLabels(headers);
    table->setSelectionBehavior(QAbstractItemView::SelectRows);
    table->setSelectionMode(QAbstractItemView::SingleSelection);
    table->setEditTriggers(QAbstractItemView::NoEditTriggers);
    table->verticalHeader()->hide();
    return table;
}

// The column whose item carries what a row opens (Qt::UserRole: the series selector,
// UserRole + 1: the store's study folder, UserRole + 2: a Segmentation's file).
constexpr int kSeriesColumn = 5;

}  // namespace

QString dicomDateText(const std::string& d) {
    if (d.size() != 8)
        return QString::fromStdString(d);
    return QString::fromStdString(d.substr(0, 4) + "-" + d.substr(4, 2) + "-" + d.substr(6, 2));
}

QString personNameText(const std::string& pn) {
    QString s = QString::fromStdString(pn);
    s.replace('^', ' ');
    return s.simplified();
}

SeriesBrowser::SeriesBrowser(const QString& folder, const io::FolderScan& scan, QWidget* parent,
                             const std::string& store)
    : QDialog(parent), folder_(folder) {
    setWindowTitle("Series in " + folder);
    const QStringList headers = {"Patient", "Patient ID", "Study date",    "Study",
                                 "No.",     "Series",     "Modality",      "Body part",
                                 "Kernel",  "Slices",     "Thickness (mm)"};
    table_ = newTable(headers, this);
    int row = 0, number = 0;
    for (const io::SeriesEntry& e : scan.series) {
        if (!e.images && !(e.segmentation && !e.paths.empty()))
            continue;
        if (e.images)
            ++number;  // the same numbering as the CLI's --series N
        table_->insertRow(row);
        const QStringList cells = {personNameText(e.patientName),
                                   QString::fromStdString(e.patientId), dicomDateText(e.studyDate),
                                   QString::fromStdString(e.studyDescription)};
        for (int c = 0; c < cells.size(); ++c)
            table_->setItem(row, c, new QTableWidgetItem(cells[c]));
        table_->setItem(row, 4,
                        numberItem(e.number.value_or(0),
                                   QString::fromStdString(io::seriesNumberText(e.number))));
        auto* description = new QTableWidgetItem(QString::fromStdString(e.description));
        // The selector this row opens: its UID, or its number where the files carry no UID or
        // share it with another series (split by study or frame of reference: io/DicomScan.h).
        description->setData(Qt::UserRole, e.seriesUid.empty() || (e.images && e.sharedUid > 1)
                                               ? QString::number(number)
                                               : QString::fromStdString(e.seriesUid));
        if (e.segmentation)
            description->setData(Qt::UserRole + 2, QString::fromStdString(e.paths.front()));
        description->setToolTip(e.damaged.empty() ? QString::fromStdString(e.seriesUid)
                                                  : QString::fromStdString(e.damaged.front()));
        table_->setItem(row, 5, description);
        table_->setItem(row, 6, new QTableWidgetItem(QString::fromStdString(e.modality)));
        table_->setItem(row, 7, new QTableWidgetItem(QString::fromStdString(e.bodyPart)));
        table_->setItem(row, 8, new QTableWidgetItem(QString::fromStdString(e.kernel)));
        table_->setItem(row, 9, numberItem(e.files, QString::number(e.files)));
        table_->setItem(
            row, 10,
            numberItem(e.sliceThicknessMm,
                       e.sliceThicknessMm > 0 ? QString::number(e.sliceThicknessMm, 'g', 4) : ""));
        if (!e.damaged.empty())
            for (int c = 0; c < table_->columnCount(); ++c)
                table_->item(row, c)->setForeground(Qt::red);
        ++row;
    }
    table_->setSortingEnabled(true);
    table_->resizeColumnsToContents();
    if (row > 0)
        table_->selectRow(0);

    tabs_ = new QTabWidget(this);
    auto* page = new QWidget(tabs_);
    auto* pageLayout = new QVBoxLayout(page);
    pageLayout->setContentsMargins(0, 0, 0, 0);
    pageLayout->addWidget(table_);
    const std::string notice = scan.notice(folder.toStdString());
    if (!notice.empty() || scan.dicomdirs > 0) {
        QString text = QString::fromStdString(notice);
        if (scan.dicomdirs > 0)
            text += QString(text.isEmpty() ? "" : "\n") +
                    "Indexed by a DICOMDIR; every file was read itself.";
        auto* note = new QLabel(text, page);
        note->setWordWrap(true);
        pageLayout->addWidget(note);
    }
    tabs_->addTab(page, QString("&Folder (%1 series)").arg(row));
    connect(table_, &QTableWidget::cellDoubleClicked, this, &SeriesBrowser::openChosen);
    listStore(store);
    finish();
}

SeriesBrowser::SeriesBrowser(QWidget* parent, const std::string& store) : QDialog(parent) {
    setWindowTitle("Study store");
    tabs_ = new QTabWidget(this);
    listStore(store);
    finish();
}

void SeriesBrowser::listStore(const std::string& store) {
    const QStringList headers = {"Patient", "Patient ID", "Study date", "Study", "No.",
                                 "Series",  "Modality",   "Files",      "Held"};
    auto* page = new QWidget(tabs_);
    auto* pageLayout = new QVBoxLayout(page);
    pageLayout->setContentsMargins(0, 0, 0, 0);
    storeTable_ = newTable(headers, page);
    storeTable_->setObjectName("storeTable");
    storeNote_ = new QLabel(page);
    storeNote_->setObjectName("storeNote");
    storeNote_->setWordWrap(true);
    pageLayout->addWidget(storeTable_);
    pageLayout->addWidget(storeNote_);
    int row = 0, studies = 0;
    std::string root = store;
    try {
        if (root.empty())
            root = io::net::StudyStore::defaultRoot();
        // Browsing creates no store: one that does not exist yet holds nothing.
        std::vector<io::net::StoredStudyEntry> entries;
        if (std::filesystem::exists(std::filesystem::path(root) / "index.sqlite"))
            entries = io::net::StudyStore(root).studies();
        for (const io::net::StoredStudyEntry& study : entries) {
            ++studies;
            for (const io::net::StoredSeries& e : study.series) {
                storeTable_->insertRow(row);
                const QStringList cells = {
                    personNameText(study.patientName), QString::fromStdString(study.patientId),
                    dicomDateText(study.studyDate), QString::fromStdString(study.description)};
                for (int c = 0; c < cells.size(); ++c)
                    storeTable_->setItem(row, c, new QTableWidgetItem(cells[c]));
                storeTable_->setItem(
                    row, 4,
                    numberItem(e.number.value_or(0),
                               QString::fromStdString(io::seriesNumberText(e.number))));
                auto* description = new QTableWidgetItem(QString::fromStdString(e.description));
                description->setData(Qt::UserRole, QString::fromStdString(e.seriesUid));
                description->setData(Qt::UserRole + 1, QString::fromStdString(study.folder));
                description->setToolTip(QString::fromStdString(e.folder));
                storeTable_->setItem(row, kSeriesColumn, description);
                storeTable_->setItem(row, 6,
                                     new QTableWidgetItem(QString::fromStdString(e.modality)));
                storeTable_->setItem(row, 7, numberItem(e.files, QString::number(e.files)));
                storeTable_->setItem(
                    row, 8, new QTableWidgetItem(study.whole ? "whole study" : "this series"));
                ++row;
            }
        }
        storeNote_->setText(
            QString("%1 stud%2 in the study store %3 (retrieved from archives, imported "
                    "with File > Import Folder into Store)")
                .arg(studies)
                .arg(studies == 1 ? "y" : "ies")
                .arg(QString::fromStdString(root)));
    } catch (const std::exception& e) {
        storeNote_->setText("The study store cannot be read: " + QString::fromStdString(e.what()));
    }
    storeTable_->setSortingEnabled(true);
    storeTable_->resizeColumnsToContents();
    if (row > 0)
        storeTable_->selectRow(0);
    tabs_->addTab(page, QString("Study &store (%1 series)").arg(row));
    connect(storeTable_, &QTableWidget::cellDoubleClicked, this, &SeriesBrowser::openChosen);
}

void SeriesBrowser::finish() {
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Open | QDialogButtonBox::Cancel, this);
    connect(buttons, &QDialogButtonBox::accepted, this, &SeriesBrowser::openChosen);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(tabs_);
    layout->addWidget(buttons);
    resize(1050, 420);
}

void SeriesBrowser::openChosen() {
    if (storeTable_ && tabs_->currentWidget() == storeTable_->parentWidget()) {
        const auto rows = storeTable_->selectionModel()->selectedRows();
        if (rows.isEmpty())
            return;
        const QTableWidgetItem* item = storeTable_->item(rows.front().row(), kSeriesColumn);
        emit seriesChosen(item->data(Qt::UserRole + 1).toString(),
                          item->data(Qt::UserRole).toString());
        accept();
        return;
    }
    if (!table_)
        return;
    const auto rows = table_->selectionModel()->selectedRows();
    if (rows.isEmpty())
        return;
    const QString seg =
        table_->item(rows.front().row(), kSeriesColumn)->data(Qt::UserRole + 2).toString();
    if (!seg.isEmpty())
        emit segmentationChosen(folder_, seg);
    else
        emit seriesChosen(folder_, selectedSeries());
    accept();
}

QString SeriesBrowser::selectedSeries() const {
    if (!table_)
        return {};
    const auto rows = table_->selectionModel()->selectedRows();
    if (rows.isEmpty())
        return {};
    return table_->item(rows.front().row(), 5)->data(Qt::UserRole).toString();
}

}  // namespace clearview::app
