#include "app/gui/SeriesBrowser.h"

#include <QDialogButtonBox>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

#include <cstdlib>

namespace cv::app {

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

QString dicomDate(const std::string& d) {
    if (d.size() != 8)
        return QString::fromStdString(d);
    return QString::fromStdString(d.substr(0, 4) + "-" + d.substr(4, 2) + "-" + d.substr(6, 2));
}

QString personName(const std::string& pn) {
    QString s = QString::fromStdString(pn);
    s.replace('^', ' ');
    return s.simplified();
}

}  // namespace

SeriesBrowser::SeriesBrowser(const QString& folder, const io::FolderScan& scan, QWidget* parent)
    : QDialog(parent), folder_(folder) {
    setWindowTitle("Series in " + folder);
    const QStringList headers = {"Patient", "Patient ID", "Study date",    "Study",
                                 "No.",     "Series",     "Modality",      "Body part",
                                 "Kernel",  "Slices",     "Thickness (mm)"};
    table_ = new QTableWidget(0, int(headers.size()), this);
    table_->setHorizontalHeaderLabels(headers);
    table_->setSelectionBehavior(QAbstractItemView::SelectRows);
    table_->setSelectionMode(QAbstractItemView::SingleSelection);
    table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    table_->verticalHeader()->hide();
    int row = 0, number = 0;
    for (const io::SeriesEntry& e : scan.series) {
        if (!e.images && !(e.segmentation && !e.paths.empty()))
            continue;
        if (e.images)
            ++number;  // the same numbering as the CLI's --series N
        table_->insertRow(row);
        const QStringList cells = {personName(e.patientName), QString::fromStdString(e.patientId),
                                   dicomDate(e.studyDate),
                                   QString::fromStdString(e.studyDescription)};
        for (int c = 0; c < cells.size(); ++c)
            table_->setItem(row, c, new QTableWidgetItem(cells[c]));
        table_->setItem(
            row, 4,
            numberItem(std::atof(e.seriesNumber.c_str()), QString::fromStdString(e.seriesNumber)));
        auto* description = new QTableWidgetItem(QString::fromStdString(e.description));
        // The selector this row opens: its UID, or its number where the files carry no UID or
        // share it with another series (split by study or frame of reference: io/DicomScan.h).
        description->setData(Qt::UserRole, e.uid.empty() || (e.images && e.sharedUid > 1)
                                               ? QString::number(number)
                                               : QString::fromStdString(e.uid));
        if (e.segmentation)
            description->setData(Qt::UserRole + 2, QString::fromStdString(e.paths.front()));
        description->setToolTip(e.damaged.empty() ? QString::fromStdString(e.uid)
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

    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Open | QDialogButtonBox::Cancel, this);
    auto open = [this] {
        const auto rows = table_->selectionModel()->selectedRows();
        if (rows.isEmpty())
            return;
        const QString seg = table_->item(rows.front().row(), 5)->data(Qt::UserRole + 2).toString();
        if (!seg.isEmpty())
            emit segmentationChosen(folder_, seg);
        else
            emit seriesChosen(folder_, selectedSeries());
        accept();
    };
    connect(buttons, &QDialogButtonBox::accepted, this, open);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(table_, &QTableWidget::cellDoubleClicked, this, open);

    auto* layout = new QVBoxLayout(this);
    layout->addWidget(table_);
    const std::string notice = scan.notice(folder.toStdString());
    if (!notice.empty() || scan.dicomdirs > 0) {
        QString text = QString::fromStdString(notice);
        if (scan.dicomdirs > 0)
            text += QString(text.isEmpty() ? "" : "\n") +
                    "Indexed by a DICOMDIR; every file was read itself.";
        auto* note = new QLabel(text, this);
        note->setWordWrap(true);
        layout->addWidget(note);
    }
    layout->addWidget(buttons);
    resize(1050, 420);
}

QString SeriesBrowser::selectedSeries() const {
    const auto rows = table_->selectionModel()->selectedRows();
    if (rows.isEmpty())
        return {};
    return table_->item(rows.front().row(), 5)->data(Qt::UserRole).toString();
}

}  // namespace cv::app
