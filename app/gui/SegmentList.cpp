#include "app/gui/SegmentList.h"

#include <QColorDialog>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPainter>
#include <QPushButton>
#include <QTableView>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "segmentation/LabelOps.h"

namespace clearview::app {

namespace {

QColor toQColor(const std::array<uint8_t, 3>& c) {
    return QColor(c[0], c[1], c[2]);
}

// Names as the search and the sort compare them: no case, spaces and '_' alike.
QString folded(const QString& s) {
    QString out = s.toLower();
    out.replace('_', ' ').replace('-', ' ');
    return out.simplified();
}

QString volumeText(double ml) {
    return QString::number(ml, 'f', ml < 10 ? 2 : 1);
}

}  // namespace

std::vector<SegmentRow> segmentRows(const LabelMap& map, const LabelMap* onVolume) {
    auto rowsOf = [](const LabelMap& m) {
        const std::vector<seg::SegmentStats> stats = seg::segmentStats(m);
        const double voxelMl = m.grid.spacing.x * m.grid.spacing.y * m.grid.spacing.z / 1000.0;
        std::vector<SegmentRow> rows;
        for (std::size_t i = 0; i < m.segments.size(); ++i)
            rows.push_back({m.segments[i], stats[i].voxels, double(stats[i].voxels) * voxelMl});
        return rows;
    };
    std::vector<SegmentRow> rows = rowsOf(map);
    if (onVolume && onVolume != &map) {
        for (SegmentRow& r : rowsOf(*onVolume))
            if (!map.find(r.segment.value))
                rows.push_back(std::move(r));
        std::sort(rows.begin(), rows.end(), [](const SegmentRow& a, const SegmentRow& b) {
            return a.segment.value < b.segment.value;
        });
    }
    return rows;
}

// ---- SegmentTableModel

void SegmentTableModel::setRows(std::vector<SegmentRow> rows) {
    beginResetModel();
    rows_ = std::move(rows);
    shown_.assign(rows_.size(), false);
    endResetModel();
}

int SegmentTableModel::rowOf(int value) const {
    for (std::size_t i = 0; i < rows_.size(); ++i)
        if (rows_[i].segment.value == value)
            return int(i);
    return -1;
}

void SegmentTableModel::setShown(const std::vector<int>& values) {
    for (std::size_t i = 0; i < rows_.size(); ++i) {
        const bool on =
            std::find(values.begin(), values.end(), rows_[i].segment.value) != values.end();
        if (shown_[i] != on) {
            shown_[i] = on;
            emit dataChanged(index(int(i), Shown), index(int(i), Shown), {Qt::CheckStateRole});
        }
    }
}

void SegmentTableModel::setStyle(int value, const std::array<uint8_t, 3>& color, float opacity) {
    const int row = rowOf(value);
    if (row < 0)
        return;
    rows_[std::size_t(row)].segment.color = color;
    rows_[std::size_t(row)].segment.opacity = opacity;
    emit dataChanged(index(row, Colour), index(row, Opacity));
}

int SegmentTableModel::rowCount(const QModelIndex& parent) const {
    return parent.isValid() ? 0 : int(rows_.size());
}

int SegmentTableModel::columnCount(const QModelIndex& parent) const {
    return parent.isValid() ? 0 : ColumnCount;
}

QVariant SegmentTableModel::data(const QModelIndex& index, int role) const {
    if (!index.isValid() || index.row() >= int(rows_.size()))
        return {};
    const SegmentRow& r = rows_[std::size_t(index.row())];
    const Segment& s = r.segment;
    switch (index.column()) {
        case Shown:
            if (role == Qt::CheckStateRole)
                return shown_[std::size_t(index.row())] ? Qt::Checked : Qt::Unchecked;
            if (role == kSortRole)
                return shown_[std::size_t(index.row())] ? 1 : 0;
            if (role == Qt::ToolTipRole)
                return QString("Ticked: shown as a focus layer");
            break;
        case Name:
            if (role == Qt::DisplayRole || role == Qt::EditRole)
                return QString::fromStdString(s.name);
            if (role == kSortRole)
                return folded(QString::fromStdString(s.name));
            break;
        case Label:
            if (role == Qt::DisplayRole || role == kSortRole)
                return s.value;
            break;
        case Voxels:
            if (role == Qt::DisplayRole || role == kSortRole)
                return qulonglong(r.voxels);
            break;
        case Volume:
            if (role == Qt::DisplayRole)
                return volumeText(r.ml);
            if (role == kSortRole)
                return r.ml;
            break;
        case Colour:
            if (role == Qt::DecorationRole)
                return toQColor(s.color);
            if (role == Qt::DisplayRole)
                return toQColor(s.color).name();
            if (role == kSortRole)  // by hue, then lightness
                return toQColor(s.color).hslHue() * 1000 + toQColor(s.color).lightness();
            if (role == Qt::ToolTipRole)
                return QString("Double-click to choose the colour");
            break;
        case Opacity:
            if (role == Qt::DisplayRole)
                return QString("%1 %").arg(std::lround(s.opacity * 100));
            if (role == Qt::EditRole || role == kSortRole)
                return double(s.opacity);
            break;
        default:
            break;
    }
    if (role == Qt::TextAlignmentRole && index.column() >= Label && index.column() != Colour)
        return int(Qt::AlignRight | Qt::AlignVCenter);
    return {};
}

QVariant SegmentTableModel::headerData(int section, Qt::Orientation o, int role) const {
    if (o != Qt::Horizontal || role != Qt::DisplayRole)
        return QAbstractTableModel::headerData(section, o, role);
    switch (section) {
        case Shown:
            return QString("Show");
        case Name:
            return QString("Name");
        case Label:
            return QString("Label");
        case Voxels:
            return QString("Voxels");
        case Volume:
            return QString("Volume (ml)");
        case Colour:
            return QString("Colour");
        case Opacity:
            return QString("Opacity");
        default:
            return {};
    }
}

Qt::ItemFlags SegmentTableModel::flags(const QModelIndex& index) const {
    Qt::ItemFlags f = QAbstractTableModel::flags(index);
    if (index.column() == Shown)
        f |= Qt::ItemIsUserCheckable;
    return f;
}

bool SegmentTableModel::setData(const QModelIndex& index, const QVariant& value, int role) {
    if (!index.isValid() || index.row() >= int(rows_.size()))
        return false;
    const std::size_t row = std::size_t(index.row());
    if (index.column() == Shown && role == Qt::CheckStateRole) {
        const bool on = value.toInt() == Qt::Checked;
        if (shown_[row] == on)
            return true;
        shown_[row] = on;
        emit dataChanged(index, index, {Qt::CheckStateRole});
        emit toggled(rows_[row].segment.value, on);
        return true;
    }
    return false;
}

// ---- SegmentFilter

SegmentFilter::SegmentFilter(QObject* parent) : QSortFilterProxyModel(parent) {
    setSortRole(SegmentTableModel::kSortRole);
    setSortCaseSensitivity(Qt::CaseInsensitive);
}

void SegmentFilter::setSearch(const QString& text) {
    search_ = folded(text);
    invalidateFilter();
}

bool SegmentFilter::filterAcceptsRow(int row, const QModelIndex& parent) const {
    if (search_.isEmpty())
        return true;
    const QAbstractItemModel* m = sourceModel();
    const QString name = folded(m->index(row, SegmentTableModel::Name, parent).data().toString());
    const QString label = m->index(row, SegmentTableModel::Label, parent).data().toString();
    return name.contains(search_) || label == search_;
}

// ---- SegmentList

SegmentList::SegmentList(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    search_ = new QLineEdit(this);
    search_->setObjectName("segmentSearch");
    search_->setPlaceholderText("Search segments by name or label");
    search_->setClearButtonEnabled(true);
    layout->addWidget(search_);

    model_ = new SegmentTableModel(this);
    filter_ = new SegmentFilter(this);
    filter_->setSourceModel(model_);
    table_ = new QTableView(this);
    table_->setObjectName("segmentTable");
    table_->setModel(filter_);
    table_->setSortingEnabled(true);
    table_->sortByColumn(SegmentTableModel::Label, Qt::AscendingOrder);
    table_->setSelectionBehavior(QAbstractItemView::SelectRows);
    table_->setSelectionMode(QAbstractItemView::ExtendedSelection);
    table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    table_->verticalHeader()->hide();
    table_->verticalHeader()->setDefaultSectionSize(table_->fontMetrics().height() + 6);
    table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    table_->horizontalHeader()->setSectionResizeMode(SegmentTableModel::Name, QHeaderView::Stretch);
    table_->setMinimumHeight(240);
    // No minimum width: on a laptop's screen the dock is narrowed (names elide, the table
    // scrolls sideways) rather than pushing the window past the screen's edge.
    layout->addWidget(table_, 1);

    auto* row = new QHBoxLayout;
    summary_ = new QLabel(this);
    summary_->setObjectName("segmentSummary");
    row->addWidget(summary_, 1);
    color_ = new QPushButton("Colour...", this);
    color_->setObjectName("segmentColour");
    row->addWidget(color_);
    row->addWidget(new QLabel("Opacity", this));
    opacity_ = new QDoubleSpinBox(this);
    opacity_->setObjectName("segmentOpacity");
    opacity_->setRange(0, 100);
    opacity_->setDecimals(0);
    opacity_->setSingleStep(10);
    opacity_->setSuffix(" %");
    opacity_->setKeyboardTracking(false);
    row->addWidget(opacity_);
    layout->addLayout(row);

    connect(search_, &QLineEdit::textChanged, this, [this](const QString& t) {
        filter_->setSearch(t);
        showSelection();
    });
    connect(model_, &SegmentTableModel::toggled, this, &SegmentList::toggled);
    connect(table_, &QTableView::doubleClicked, this, [this](const QModelIndex& i) {
        if (i.column() == SegmentTableModel::Colour)
            chooseColor(
                {filter_->mapToSource(i).siblingAtColumn(SegmentTableModel::Label).data().toInt()});
    });
    connect(table_->selectionModel(), &QItemSelectionModel::selectionChanged, this,
            &SegmentList::showSelection);
    connect(color_, &QPushButton::clicked, this, [this] { chooseColor(selectedValues()); });
    connect(opacity_, &QDoubleSpinBox::valueChanged, this, [this](double percent) {
        if (syncing_)
            return;
        for (int v : selectedValues())
            setSegmentOpacity(v, float(percent / 100.0));
    });
    showSelection();
}

void SegmentList::setLabelMap(const LabelMap* asStored, const LabelMap* onVolume) {
    model_->setRows(asStored ? segmentRows(*asStored, onVolume) : std::vector<SegmentRow>{});
    showSelection();
}

std::vector<Segment> SegmentList::segments() const {
    std::vector<Segment> out;
    for (const SegmentRow& r : model_->rows())
        out.push_back(r.segment);
    return out;
}

void SegmentList::setSegments(const std::vector<Segment>& segments) {
    for (const Segment& s : segments)
        model_->setStyle(s.value, s.color, s.opacity);
    showSelection();
}

const Segment* SegmentList::segment(int value) const {
    const int row = model_->rowOf(value);
    return row < 0 ? nullptr : &model_->rows()[std::size_t(row)].segment;
}

void SegmentList::setSegmentColor(int value, const std::array<uint8_t, 3>& color) {
    const Segment* s = segment(value);
    if (!s || s->color == color)
        return;
    model_->setStyle(value, color, s->opacity);
    emit styleChanged(*segment(value));
}

void SegmentList::setSegmentOpacity(int value, float opacity) {
    const Segment* s = segment(value);
    opacity = std::clamp(opacity, 0.0f, 1.0f);
    if (!s || s->opacity == opacity)
        return;
    model_->setStyle(value, s->color, opacity);
    emit styleChanged(*segment(value));
    showSelection();
}

std::vector<int> SegmentList::selectedValues() const {
    std::vector<int> out;
    for (const QModelIndex& i : table_->selectionModel()->selectedRows(SegmentTableModel::Label))
        out.push_back(i.data().toInt());
    return out;
}

void SegmentList::showSelection() {
    const std::vector<int> chosen = selectedValues();
    const std::vector<SegmentRow>& rows = model_->rows();
    double ml = 0;
    for (const SegmentRow& r : rows)
        ml += r.ml;
    summary_->setText(filter_->rowCount() == int(rows.size())
                          ? QString("%1 segments, %2 ml").arg(rows.size()).arg(volumeText(ml))
                          : QString("%1 of %2 segments").arg(filter_->rowCount()).arg(rows.size()));
    color_->setEnabled(!chosen.empty());
    opacity_->setEnabled(!chosen.empty());
    if (!chosen.empty()) {
        syncing_ = true;
        opacity_->setValue(double(segment(chosen.front())->opacity) * 100);
        syncing_ = false;
    }
}

void SegmentList::chooseColor(const std::vector<int>& values) {
    if (values.empty() || !segment(values.front()))
        return;
    const QColor c =
        QColorDialog::getColor(toQColor(segment(values.front())->color), this, "Segment colour");
    if (!c.isValid())
        return;
    for (int v : values)
        setSegmentColor(v, {uint8_t(c.red()), uint8_t(c.green()), uint8_t(c.blue())});
}

}  // namespace clearview::app
