#include "app/gui/LayersPanel.h"

#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QMenu>
#include <QPushButton>
#include <QVBoxLayout>

#include <algorithm>

#include "app/common/LayerData.h"
#include "app/common/TransferFunctions.h"
#include "app/gui/HistogramSlider.h"
#include "app/gui/SegmentList.h"
#include "app/gui/SettingWidgets.h"

namespace clearview::app {

namespace {

QString describe(const render::Layer& l, bool hounsfield) {
    QString what;
    switch (l.source) {
        case render::LayerSource::Iso:
            what = QString("iso %1%2").arg(l.isoHu).arg(hounsfield ? " HU" : "");
            break;
        case render::LayerSource::Segment:
            what = QString("segment %1").arg(QString::fromStdString(l.name));
            break;
        case render::LayerSource::Volume:
            what = QString("volume (%1)").arg(QString::fromStdString(l.transferFunction));
            break;
        case render::LayerSource::Mesh:
            what = QString("mesh %1").arg(QString::fromStdString(l.meshPath).section('/', -1));
            break;
    }
    return QString("%1 · %2 · %3").arg(render::toString(l.role), what, render::toString(l.shader));
}

QColor toQColor(const std::array<float, 3>& c) {
    return QColor::fromRgbF(c[0], c[1], c[2]);
}

}  // namespace

render::Layer LayersPanel::meshLayer(const std::string& path) {
    render::Layer l;
    l.source = render::LayerSource::Mesh;
    l.role = render::LayerRole::Focus;
    l.meshPath = path;
    l.shader = render::SurfaceShader::Gooch;
    l.color = {0.85f, 0.35f, 0.3f};
    return l;
}

LayersPanel::LayersPanel(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    list_ = new QListWidget(this);
    list_->setObjectName("layerList");
    list_->setMinimumHeight(110);
    layout->addWidget(list_);

    auto* buttons = new QHBoxLayout;
    auto* add = new QPushButton("Add", this);
    auto* menu = new QMenu(add);
    menu->addAction("Iso surface", this, [this] {
        render::Layer l;
        l.isoHu = 300;
        l.role = render::LayerRole::Focus;
        l.shader = render::SurfaceShader::Bone;
        layers_.push_back(l);
        commit();
    });
    menu->addAction("Volume (transfer function)", this, [this] {
        render::Layer l;
        l.source = render::LayerSource::Volume;
        layers_.insert(layers_.begin(), l);
        commit();
    });
    menu->addAction("Mesh file...", this, [this] {
        const QString f = QFileDialog::getOpenFileName(this, "Mesh in patient coordinates (LPS mm)",
                                                       {}, "Meshes (*.stl *.obj *.ply)");
        if (!f.isEmpty())
            emit meshFileChosen(f);
    });
    add->setMenu(menu);
    auto* remove = new QPushButton("Remove", this);
    auto* up = new QPushButton("Up", this);
    auto* down = new QPushButton("Down", this);
    for (QPushButton* b : {add, remove, up, down})
        buttons->addWidget(b);
    layout->addLayout(buttons);
    connect(remove, &QPushButton::clicked, this, [this] {
        const int row = list_->currentRow();
        if (row < 0 || row >= int(layers_.size()))
            return;
        layers_.erase(layers_.begin() + row);
        commit();
    });
    auto move = [this](int delta) {
        const int row = list_->currentRow(), to = row + delta;
        if (row < 0 || to < 0 || to >= int(layers_.size()))
            return;
        std::swap(layers_[std::size_t(row)], layers_[std::size_t(to)]);
        commit();
        list_->setCurrentRow(to);
    };
    connect(up, &QPushButton::clicked, this, [move] { move(-1); });
    connect(down, &QPushButton::clicked, this, [move] { move(1); });

    auto* form = new QFormLayout;
    role_ = new QComboBox(this);
    role_->addItems({"Context", "Focus"});
    shader_ = new QComboBox(this);
    shader_->addItems({"Skin", "Bone", "Diffuse", "Cool to warm"});
    iso_ = new QDoubleSpinBox(this);
    iso_->setObjectName("isoValue");
    rangeFromTable(iso_, Setting::IsoHu);
    iso_->setSingleStep(10);
    iso_->setKeyboardTracking(false);
    transfer_ = new QComboBox(this);
    for (const std::string& n : transferPresetNames())
        transfer_->addItem(QString::fromStdString(n));
    transfer_->addItem("From file...");
    color_ = new QPushButton("Colour...", this);
    form->addRow("Role", role_);
    form->addRow("Shader", shader_);
    form->addRow("Iso-value", iso_);
    histogram_ = new HistogramSlider(this);
    histogram_->setObjectName("isoHistogram");
    form->addRow(histogram_);
    form->addRow("Transfer function", transfer_);
    form->addRow("Colour", color_);
    layout->addLayout(form);
    connect(role_, &QComboBox::currentIndexChanged, this,
            [this](int i) { edit([i](render::Layer& l) { l.role = render::LayerRole(i); }); });
    connect(shader_, &QComboBox::currentIndexChanged, this, [this](int i) {
        edit([i](render::Layer& l) { l.shader = render::SurfaceShader(i); });
    });
    connect(iso_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
        histogram_->setValue(v);
        edit([v](render::Layer& l) {
            if (l.source == render::LayerSource::Iso)
                l.isoHu = v;
        });
    });
    // The histogram sets the value through the spin box, so that both always agree.
    connect(histogram_, &HistogramSlider::valueChanged, this,
            [this](double hu) { iso_->setValue(hu); });
    connect(transfer_, &QComboBox::currentTextChanged, this, [this](const QString& chosen) {
        if (syncing_)
            return;
        QString t = chosen;
        if (t == "From file...") {
            // A JSON file of one's own, in the form of resources/transfer-functions/*.json.
            t = QFileDialog::getOpenFileName(this, "Transfer function", {},
                                             "Transfer functions (*.json)");
            if (t.isEmpty()) {
                showSelected();
                return;
            }
        }
        edit([t](render::Layer& l) {
            if (l.source == render::LayerSource::Volume)
                l.transferFunction = t.toStdString();
        });
    });
    connect(color_, &QPushButton::clicked, this, [this] {
        const int row = list_->currentRow();
        if (row < 0 || row >= int(layers_.size()))
            return;
        const QColor c =
            QColorDialog::getColor(toQColor(layers_[std::size_t(row)].color), this, "Layer colour");
        if (c.isValid())
            edit([c](render::Layer& l) {
                l.color = {float(c.redF()), float(c.greenF()), float(c.blueF())};
            });
    });
    connect(list_, &QListWidget::currentRowChanged, this, &LayersPanel::showSelected);
    connect(list_, &QListWidget::itemChanged, this, [this](QListWidgetItem* item) {
        const int row = list_->row(item);
        if (syncing_ || row < 0 || row >= int(layers_.size()))
            return;
        const bool visible = item->checkState() == Qt::Checked;
        if (layers_[std::size_t(row)].visible == visible)
            return;
        layers_[std::size_t(row)].visible = visible;
        emit layersChanged(layers_);  // the list stays as it is; the frame leaves the layer out
    });

    segmentList_ = new SegmentList(this);
    segmentList_->setObjectName("segmentList");
    layout->addWidget(segmentList_, 1);
    keepBone_ = new QCheckBox("Keep the iso-surface focus with segments", this);
    keepBone_->setObjectName("keepIsoFocus");
    keepBone_->setToolTip(
        "Unticked, a ticked segment replaces the bone iso-surface as the focus "
        "(they would overlap where the segment is a bone)");
    layout->addWidget(keepBone_);
    // A segment's colour and opacity are those of the layers that show it alone.
    connect(segmentList_, &SegmentList::styleChanged, this, [this](const Segment& s) {
        bool changed = false;
        for (render::Layer& l : layers_)
            if (l.source == render::LayerSource::Segment &&
                l.segments == std::vector<int>{s.value}) {
                l.color = layerColor(s);
                l.opacity = s.opacity;
                changed = true;
            }
        if (changed)
            commit();
    });
    connect(segmentList_, &SegmentList::toggled, this, [this](int value, bool on) {
        if (syncing_)
            return;
        if (on) {
            addSegmentLayer(value);
        } else {
            layers_.erase(std::remove_if(layers_.begin(), layers_.end(),
                                         [value](const render::Layer& l) {
                                             return l.source == render::LayerSource::Segment &&
                                                    l.segments == std::vector<int>{value};
                                         }),
                          layers_.end());
            // The last segment focus gone: the iso-surface focus it replaced comes back.
            const bool segmentFocusLeft =
                std::any_of(layers_.begin(), layers_.end(), [](const render::Layer& l) {
                    return l.role == render::LayerRole::Focus &&
                           l.source == render::LayerSource::Segment;
                });
            if (!segmentFocusLeft)
                for (render::Layer& l : layers_)
                    if (l.role == render::LayerRole::Focus &&
                        l.source == render::LayerSource::Iso && hiddenBySegments_)
                        l.visible = true;
            if (!segmentFocusLeft)
                hiddenBySegments_ = false;
            commit();
        }
    });
    showSelected();
}

void LayersPanel::setLayers(const std::vector<render::Layer>& layers) {
    layers_ = layers;
    rebuildList();
    syncSegmentChecks();
}

void LayersPanel::setStudy(const Study* study) {
    study_ = study;
    histogram_->setVolume(study ? &study->volume : nullptr);
    syncing_ = true;
    const LabelMap* map = !study                  ? nullptr
                          : study->labelsAsStored ? &*study->labelsAsStored
                          : study->labels         ? &*study->labels
                                                  : nullptr;
    // Segments made on the volume's grid (app/common/MadeSegments.h) are only in `labels` where the
    // map as stored lies on another grid.
    segmentList_->setLabelMap(map, study && study->labels ? &*study->labels : nullptr);
    syncing_ = false;
    syncSegmentChecks();
}

void LayersPanel::addSegmentLayer(int value) {
    const Segment* s = segmentList_->segment(value);
    if (!study_ || !study_->labels || !s)
        return;
    layers_.push_back(focusSegmentLayer(*s, render::SurfaceShader::Diffuse));
    // A segment replaces the iso-surface focus (the 200 HU bone), unless the user keeps it.
    if (!keepBone_->isChecked())
        for (render::Layer& l : layers_)
            if (l.role == render::LayerRole::Focus && l.source == render::LayerSource::Iso &&
                l.visible) {
                l.visible = false;
                hiddenBySegments_ = true;
            }
    commit();
}

int LayersPanel::selectedLayer() const {
    const int row = list_->currentRow();
    return row >= 0 && row < int(layers_.size()) ? row : -1;
}

void LayersPanel::rebuildList() {
    syncing_ = true;
    const int row = list_->currentRow();
    list_->clear();
    for (const render::Layer& l : layers_) {
        auto* item =
            new QListWidgetItem(describe(l, !study_ || showsHounsfield(study_->volume)), list_);
        item->setFlags(item->flags() | Qt::ItemIsUserCheckable);  // ticked: shown
        item->setCheckState(l.visible ? Qt::Checked : Qt::Unchecked);
        QPixmap swatch(12, 12);
        swatch.fill(toQColor(l.color));
        item->setIcon(QIcon(swatch));
    }
    list_->setCurrentRow(std::min(std::max(row, 0), int(layers_.size()) - 1));
    syncing_ = false;
    showSelected();
}

void LayersPanel::showSelected() {
    const int row = list_->currentRow();
    const bool valid = row >= 0 && row < int(layers_.size());
    for (QWidget* w : std::initializer_list<QWidget*>{role_, shader_, iso_, transfer_, color_})
        w->setEnabled(valid);
    if (!valid)
        return;
    const render::Layer& l = layers_[std::size_t(row)];
    syncing_ = true;
    role_->setCurrentIndex(int(l.role));
    shader_->setCurrentIndex(int(l.shader));
    iso_->setEnabled(l.source == render::LayerSource::Iso);
    iso_->setValue(l.isoHu);
    histogram_->setEnabled(l.source == render::LayerSource::Iso);
    histogram_->setValue(l.isoHu);
    transfer_->setEnabled(l.source == render::LayerSource::Volume);
    const QString tf = QString::fromStdString(l.transferFunction);
    if (transfer_->findText(tf) < 0)
        transfer_->insertItem(transfer_->count() - 1, tf);  // a file chosen before
    transfer_->setCurrentText(tf);
    shader_->setEnabled(l.source != render::LayerSource::Volume);
    syncing_ = false;
}

void LayersPanel::edit(const std::function<void(render::Layer&)>& change) {
    const int row = list_->currentRow();
    if (syncing_ || row < 0 || row >= int(layers_.size()))
        return;
    change(layers_[std::size_t(row)]);
    commit();
}

void LayersPanel::commit() {
    rebuildList();
    syncSegmentChecks();
    emit layersChanged(layers_);
}

void LayersPanel::syncSegmentChecks() {
    syncing_ = true;
    std::vector<int> shown;
    for (const render::Layer& l : layers_)
        if (l.source == render::LayerSource::Segment && l.segments.size() == 1)
            shown.push_back(l.segments.front());
    segmentList_->setShown(shown);
    syncing_ = false;
}

}  // namespace clearview::app
