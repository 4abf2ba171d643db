// The segment list: every segment of the label map in a table (shown as focus, name, label value,
// voxels, volume in ml, colour, opacity), a search box that keeps the rows whose name or label
// value holds the text, sorting by any column (a click on its header), and the colour and opacity
// of the selected segments (a double-click on a colour cell or the Colour... button, the opacity
// box). Ticking a row shows that segment as a focus layer (LayersPanel does it).
#pragma once

#include <QAbstractTableModel>
#include <QSortFilterProxyModel>
#include <QWidget>

#include <vector>

#include "core/LabelMap.h"

class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QTableView;

namespace clearview::app {

// One row: a segment (its name, colour and opacity as the user set them) and its size, counted on
// the label map as stored.
struct SegmentRow {
    Segment segment;
    std::size_t voxels = 0;
    double ml = 0;  // voxels x the volume of one voxel (mm^3) / 1000
};

// The rows of a label map: each segment's voxels counted on the map as stored (every layer);
// with `onVolume` (the map on the volume's grid, where it differs), also the segments only that
// one holds (made in ClearView on the volume's grid), counted there; in label order.
std::vector<SegmentRow> segmentRows(const LabelMap& asStored, const LabelMap* onVolume = nullptr);

class SegmentTableModel : public QAbstractTableModel {
    Q_OBJECT
  public:
    enum Column { Shown, Name, Label, Voxels, Volume, Colour, Opacity, ColumnCount };
    static constexpr int kSortRole = Qt::UserRole + 1;  // numbers as numbers, names folded

    explicit SegmentTableModel(QObject* parent = nullptr) : QAbstractTableModel(parent) {}
    void setRows(std::vector<SegmentRow> rows);
    const std::vector<SegmentRow>& rows() const { return rows_; }
    int rowOf(int value) const;  // -1: none
    // Which segments are ticked (shown as focus layers); does not emit toggled.
    void setShown(const std::vector<int>& values);
    // Sets a segment's colour and opacity (SegmentList says what changed).
    void setStyle(int value, const std::array<uint8_t, 3>& color, float opacity);

    int rowCount(const QModelIndex& parent = {}) const override;
    int columnCount(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role) const override;
    QVariant headerData(int section, Qt::Orientation o, int role) const override;
    Qt::ItemFlags flags(const QModelIndex& index) const override;
    bool setData(const QModelIndex& index, const QVariant& value, int role) override;

  signals:
    void toggled(int value, bool shown);

  private:
    std::vector<SegmentRow> rows_;
    std::vector<bool> shown_;
};

// Keeps the rows whose name (case, spaces and '_' alike) or label value holds the search text.
class SegmentFilter : public QSortFilterProxyModel {
    Q_OBJECT
  public:
    explicit SegmentFilter(QObject* parent = nullptr);
    void setSearch(const QString& text);

  protected:
    bool filterAcceptsRow(int row, const QModelIndex& parent) const override;

  private:
    QString search_;
};

class SegmentList : public QWidget {
    Q_OBJECT
  public:
    explicit SegmentList(QWidget* parent = nullptr);

    // The label map's segments (null: none), and those only `onVolume` holds (segmentRows);
    // every row unticked.
    void setLabelMap(const LabelMap* asStored, const LabelMap* onVolume = nullptr);
    // The segments' names, colours and opacities as shown now, in label order.
    std::vector<Segment> segments() const;
    // Puts these names, colours and opacities back (an undo; does not emit).
    void setSegments(const std::vector<Segment>& segments);
    void setShown(const std::vector<int>& values) { model_->setShown(values); }
    // A segment's colour or opacity, as the dialog and the opacity box set them (emits
    // styleChanged).
    void setSegmentColor(int value, const std::array<uint8_t, 3>& color);
    void setSegmentOpacity(int value, float opacity);
    const Segment* segment(int value) const;

    SegmentTableModel* model() const { return model_; }
    SegmentFilter* filter() const { return filter_; }
    QTableView* view() const { return table_; }
    QLineEdit* searchBox() const { return search_; }

  signals:
    void toggled(int value, bool shown);
    void styleChanged(const clearview::Segment& segment);

  private:
    std::vector<int> selectedValues() const;
    void showSelection();
    void chooseColor(const std::vector<int>& values);

    SegmentTableModel* model_ = nullptr;
    SegmentFilter* filter_ = nullptr;
    QTableView* table_ = nullptr;
    QLineEdit* search_ = nullptr;
    QLabel* summary_ = nullptr;
    QPushButton* color_ = nullptr;
    QDoubleSpinBox* opacity_ = nullptr;
    bool syncing_ = false;
};

}  // namespace clearview::app
