#include "app/gui/CropPanel.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QScrollArea>
#include <QSignalBlocker>
#include <QSlider>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "app/gui/SettingWidgets.h"
#include "render/Camera.h"

namespace clearview::app {

namespace {

// The patient's sides along each LPS axis: the low end, then the high end.
constexpr const char* kSides[3][2] = {
    {"right", "left"}, {"anterior", "posterior"}, {"inferior", "superior"}};
constexpr const char* kLimitNames[6] = {"cropXMin", "cropXMax", "cropYMin",
                                        "cropYMax", "cropZMin", "cropZMax"};
constexpr const char* kLimitLabels[6] = {"Right (x min)",    "Left (x max)",
                                         "Anterior (y min)", "Posterior (y max)",
                                         "Inferior (z min)", "Superior (z max)"};

// "cuts away the anterior side of L 1.0 P -20.0 S 30.0": the side the normal points away from.
QString describe(const render::ClipPlane& p) {
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(p.normal[a]) > std::abs(p.normal[axis]))
            axis = a;
    const char* side = kSides[axis][p.normal[axis] > 0 ? 0 : 1];
    return QString("cuts away the %1 side of L %2 P %3 S %4")
        .arg(side)
        .arg(p.point.x, 0, 'f', 1)
        .arg(p.point.y, 0, 'f', 1)
        .arg(p.point.z, 0, 'f', 1);
}

}  // namespace

CropPanel::CropPanel(QWidget* parent) : QWidget(parent) {
    // In a scroll area: the panel is taller than the Hotspot panel it shares a dock with, and
    // must not make the window taller than the screen.
    auto* outer = new QVBoxLayout(this);
    outer->setContentsMargins(0, 0, 0, 0);
    auto* scroll = new QScrollArea(this);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    auto* content = new QWidget(scroll);
    scroll->setWidget(content);
    outer->addWidget(scroll);
    auto* layout = new QVBoxLayout(content);

    crop_ = new QCheckBox("Crop", this);
    crop_->setObjectName("cropEnabled");
    crop_->setToolTip("Keep only what lies inside the box below (LPS mm)");
    layout->addWidget(crop_);
    auto* form = new QFormLayout;
    for (int i = 0; i < 6; ++i) {
        auto* slider = new QSlider(Qt::Horizontal, this);
        slider->setObjectName(QString(kLimitNames[i]) + "Slider");
        auto* spin = new QDoubleSpinBox(this);
        spin->setObjectName(kLimitNames[i]);
        spin->setDecimals(1);
        spin->setSingleStep(1);
        spin->setSuffix(" mm");
        spin->setKeyboardTracking(false);
        sliders_[std::size_t(i)] = slider;
        limits_[std::size_t(i)] = spin;
        auto* row = new QHBoxLayout;
        row->addWidget(slider, 1);
        row->addWidget(spin);
        form->addRow(kLimitLabels[i], row);
        connect(slider, &QSlider::valueChanged, this, [this, spin](int v) {
            if (!syncing_)
                spin->setValue(v);
        });
        connect(spin, &QDoubleSpinBox::valueChanged, this, [this, slider, i](double v) {
            const QSignalBlocker block(slider);
            slider->setValue(int(std::lround(v)));
            if (syncing_)
                return;
            // The other limit of the axis gives way, so that the box never turns inside out.
            const std::size_t other = std::size_t(i ^ 1);
            const QSignalBlocker blockOther(limits_[other]);
            if (i % 2 == 0 && limits_[other]->value() < v)
                limits_[other]->setValue(v);
            if (i % 2 == 1 && limits_[other]->value() > v)
                limits_[other]->setValue(v);
            sliders_[other]->blockSignals(true);
            sliders_[other]->setValue(int(std::lround(limits_[other]->value())));
            sliders_[other]->blockSignals(false);
            // Moving a limit means cropping.
            if (!crop_->isChecked()) {
                const QSignalBlocker blockCrop(crop_);
                crop_->setChecked(true);
            }
            emitCrop();
        });
    }
    layout->addLayout(form);
    auto* whole = new QPushButton("Whole volume", this);
    whole->setObjectName("cropReset");
    layout->addWidget(whole);
    connect(whole, &QPushButton::clicked, this, [this] {
        if (!bounds_)
            return;
        showLimits(*bounds_);
        emitCrop();
    });
    connect(crop_, &QCheckBox::toggled, this, [this] {
        if (!syncing_)
            emitCrop();
    });

    atHotspot_ = new QCheckBox("Cut in front of the hotspot", this);
    atHotspot_->setObjectName("clipAtHotspot");
    atHotspot_->setToolTip(
        "Cut away what lies between the eye and the focus point, along the view");
    layout->addWidget(atHotspot_);
    connect(atHotspot_, &QCheckBox::toggled, this, [this](bool on) {
        if (!syncing_)
            emit settingsEdited([on](render::ViewSettings& s) { s.clipAtHotspot = on; });
    });

    auto* planesBox = new QGroupBox("Clip planes", this);
    auto* planesLayout = new QVBoxLayout(planesBox);
    planes_ = new QListWidget(planesBox);
    planes_->setObjectName("clipPlaneList");
    planes_->setMaximumHeight(100);
    planesLayout->addWidget(planes_);
    addPlane_ = new QPushButton("Add plane through the hotspot facing the view", planesBox);
    addPlane_->setObjectName("addClipPlane");
    removePlane_ = new QPushButton("Remove", planesBox);
    removePlane_->setObjectName("removeClipPlane");
    planesLayout->addWidget(addPlane_);
    planesLayout->addWidget(removePlane_);
    layout->addWidget(planesBox);
    connect(addPlane_, &QPushButton::clicked, this, [this] {
        if (!grid_ || !shown_.hasFocusPoint)
            return;
        const Grid grid = *grid_;
        emit settingsEdited([grid](render::ViewSettings& s) {
            if (!s.hasFocusPoint ||
                int(s.clipPlanes.size()) >= render::ViewSettings::kMaxClipPlanes)
                return;
            // The forward direction does not depend on the image's size.
            s.clipPlanes.push_back(
                {s.focusPoint, render::makeCamera(s.camera, grid, 1, 1).forward});
        });
    });
    connect(removePlane_, &QPushButton::clicked, this, [this] {
        const int row = planes_->currentRow() >= 0 ? planes_->currentRow() : planes_->count() - 1;
        if (row < 0)
            return;
        emit settingsEdited([row](render::ViewSettings& s) {
            if (row < int(s.clipPlanes.size()))
                s.clipPlanes.erase(s.clipPlanes.begin() + row);
        });
    });

    auto* cutForm = new QFormLayout;
    cutWindow_ = new QDoubleSpinBox(this);
    cutWindow_->setObjectName("cutWindow");
    rangeFromTable(cutWindow_, Setting::CutWindow);
    cutLevel_ = new QDoubleSpinBox(this);
    cutLevel_->setObjectName("cutLevel");
    rangeFromTable(cutLevel_, Setting::CutLevel);
    for (QDoubleSpinBox* b : {cutWindow_, cutLevel_}) {
        b->setDecimals(0);
        b->setSingleStep(10);
        b->setKeyboardTracking(false);
    }
    cutForm->addRow("Cut faces: window", cutWindow_);
    cutForm->addRow("level", cutLevel_);
    layout->addLayout(cutForm);
    connect(cutWindow_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
        if (!syncing_)
            emit settingsEdited([v](render::ViewSettings& s) { s.cutWindow = v; });
    });
    connect(cutLevel_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
        if (!syncing_)
            emit settingsEdited([v](render::ViewSettings& s) { s.cutLevel = v; });
    });

    removeTable_ = new QCheckBox("Remove table", this);
    removeTable_->setObjectName("removeTable");
    removeTable_->setToolTip(
        "Reload the study without what is not connected to the body (the table, a head holder); "
        "the files are not changed");
    layout->addWidget(removeTable_);
    connect(removeTable_, &QCheckBox::toggled, this, [this](bool on) {
        if (!syncing_)
            emit removeTableRequested(on);
    });
    fillGaps_ = new QCheckBox("Interpolate across missing slices", this);
    fillGaps_->setObjectName("fillGaps");
    fillGaps_->setToolTip(
        "Stretches of the series without slices are shown as no data; ticked, the study is "
        "reloaded with them interpolated between the slices on either side (said in the header "
        "and in exports)");
    layout->addWidget(fillGaps_);
    connect(fillGaps_, &QCheckBox::toggled, this, [this](bool on) {
        if (!syncing_)
            emit fillGapsRequested(on);
    });
    layout->addStretch();
    setStudy(nullptr, false, false);
}

void CropPanel::setStudy(const Study* study, bool removeTable, bool fillGaps) {
    syncing_ = true;
    removeTable_->setChecked(removeTable);
    fillGaps_->setChecked(fillGaps);
    // Only a series with stretches without slices has anything to interpolate.
    fillGaps_->setEnabled(study && !study->volume.gaps.empty());
    if (study) {
        grid_ = study->volume.grid;
        render::CropBox b{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
        for (const Vec3& c : grid_->cornersLps())
            for (int a = 0; a < 3; ++a) {
                b.min[a] = std::min(b.min[a], c[a]);
                b.max[a] = std::max(b.max[a], c[a]);
            }
        bounds_ = b;
        for (int i = 0; i < 6; ++i) {
            const double lo = b.min[i / 2], hi = b.max[i / 2];
            limits_[std::size_t(i)]->setRange(lo, hi);
            sliders_[std::size_t(i)]->setRange(int(std::ceil(lo)), int(std::floor(hi)));
        }
        showLimits(b);
    } else {
        grid_.reset();
        bounds_.reset();
    }
    setEnabled(study != nullptr);
    syncing_ = false;
    setSettings(shown_);
}

void CropPanel::showLimits(const render::CropBox& box) {
    const bool was = syncing_;
    syncing_ = true;
    for (int i = 0; i < 6; ++i) {
        const double v = i % 2 == 0 ? box.min[i / 2] : box.max[i / 2];
        limits_[std::size_t(i)]->setValue(v);
        sliders_[std::size_t(i)]->setValue(int(std::lround(v)));
    }
    syncing_ = was;
}

void CropPanel::setSettings(const render::ViewSettings& s) {
    shown_ = s;
    syncing_ = true;
    crop_->setChecked(bool(s.cropLps));
    if (s.cropLps)
        showLimits(*s.cropLps);  // without a crop the limits stay where the user left them
    atHotspot_->setChecked(s.clipAtHotspot);
    const int row = planes_->currentRow();
    planes_->clear();
    for (const render::ClipPlane& p : s.clipPlanes)
        planes_->addItem(describe(p));
    if (row >= 0 && row < planes_->count())
        planes_->setCurrentRow(row);
    const bool room = int(s.clipPlanes.size()) < render::ViewSettings::kMaxClipPlanes;
    addPlane_->setEnabled(s.hasFocusPoint && room);
    addPlane_->setToolTip(
        !room ? QString("At most %1 clip planes").arg(render::ViewSettings::kMaxClipPlanes)
        : s.hasFocusPoint ? QString()
                          : QString("Move the mouse over the view to place the hotspot first"));
    removePlane_->setEnabled(!s.clipPlanes.empty());
    cutWindow_->setValue(s.cutWindow);
    cutLevel_->setValue(s.cutLevel);
    syncing_ = false;
}

void CropPanel::emitCrop() {
    std::optional<render::CropBox> box;
    if (crop_->isChecked()) {
        render::CropBox b;
        for (int i = 0; i < 6; ++i)
            (i % 2 == 0 ? b.min : b.max)[i / 2] = limits_[std::size_t(i)]->value();
        box = b;
    }
    emit settingsEdited([box](render::ViewSettings& s) { s.cropLps = box; });
}

}  // namespace clearview::app
