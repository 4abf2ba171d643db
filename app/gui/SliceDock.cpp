#include "app/gui/SliceDock.h"

#include <QAction>
#include <QActionGroup>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QSplitter>
#include <QTableWidget>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "app/common/SlicePlane.h"
#include "app/gui/MeasurementStore.h"
#include "render/Camera.h"

namespace clearview::app {

namespace {

// The layout box's entries: the layouts of several views (and the 3D view alone), then one slice
// view alone.
constexpr SliceLayout kLayoutEntries[] = {SliceLayout::ThreeDAndSlices, SliceLayout::TwoByTwo,
                                          SliceLayout::OneByThree, SliceLayout::ThreeDAlone};
constexpr int kSingleEntries = 4;

int layoutEntry(SliceLayout l, SliceOrientation single) {
    for (int i = 0; i < kSingleEntries; ++i)
        if (kLayoutEntries[i] == l)
            return i;
    return kSingleEntries + int(single);
}

// The sizes of the views a splitter shows, in order: what a session keeps (the hidden ones and
// their order depend on the layouts shown before).
std::vector<int> shownSizes(const QSplitter* s) {
    std::vector<int> sizes;
    const QList<int> all = s->sizes();
    for (int i = 0; i < s->count(); ++i)
        if (s->widget(i)->isVisibleTo(s))
            sizes.push_back(all[i]);
    return sizes;
}

void setShownSizes(QSplitter* s, const std::vector<int>& shown) {
    if (shown.empty())
        return;
    QList<int> sizes;
    std::size_t next = 0;
    for (int i = 0; i < s->count(); ++i) {
        const bool visible = s->widget(i)->isVisibleTo(s) && next < shown.size();
        sizes << (visible ? shown[next++] : 0);
    }
    s->setSizes(sizes);
}

}  // namespace

SliceDock::SliceDock(QWidget* threeD, QWidget* parent)
    : QWidget(parent), threeD_(threeD), store_(new MeasurementStore(this)) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->setSpacing(2);
    // A tool bar: where the window is narrow, what does not fit goes behind its ">>" button
    // instead of widening the window past the screen.
    auto* row = new QToolBar(this);
    row->setObjectName("sliceToolBar");
    row->setToolButtonStyle(Qt::ToolButtonTextOnly);
    row->setIconSize(QSize(1, 1));
    auto* lay = new QComboBox(this);
    lay->setObjectName("sliceLayout");
    lay->addItems({"3D + three slices", "2x2 slices (with oblique)", "Three slices (1x3)",
                   "3D alone", "Axial alone", "Coronal alone", "Sagittal alone", "Oblique alone"});
    lay->setToolTip("The layout of the views (View > Layout)");
    row->addWidget(lay);
    auto* wl = new QComboBox(this);
    wl->setObjectName("windowLevel");
    for (const WindowLevel& p : windowLevelPresets())
        wl->addItem(QString("%1  %2/%3").arg(p.name).arg(p.window).arg(p.level));
    row->addWidget(new QLabel(" W/L (HU): ", this));
    row->addWidget(wl);
    row->addWidget(new QLabel(" Labels: ", this));
    auto* opacity = new QSlider(Qt::Horizontal, this);
    opacity->setObjectName("overlayOpacity");
    opacity->setRange(0, 100);
    opacity->setValue(int(overlayOpacity_ * 100));
    opacity->setFixedWidth(90);
    opacity->setToolTip("The label overlay's opacity in the slice views");
    row->addWidget(opacity);
    auto* outline = new QCheckBox("Outline", this);
    outline->setObjectName("overlayOutline");
    outline->setToolTip("Only the segments' borders");
    row->addWidget(outline);

    // The thick slab of every slice view, the oblique one too (app/common/SliceImage.h).
    row->addWidget(new QLabel(" Slab: ", this));
    auto* slabMm = new QDoubleSpinBox(this);
    slabMm->setObjectName("slabThickness");
    slabMm->setRange(0, kMaxSlabMm);
    slabMm->setDecimals(1);
    slabMm->setSingleStep(1);
    slabMm->setSuffix(" mm");
    slabMm->setSpecialValueText("off");
    slabMm->setToolTip("Thick slab about each slice, mm (off: the slice alone)");
    row->addWidget(slabMm);
    auto* slabMode = new QComboBox(this);
    slabMode->setObjectName("slabMode");
    for (SlabMode m : {SlabMode::Mip, SlabMode::MinIp, SlabMode::Mean})
        slabMode->addItem(slabModeTitle(m));
    slabMode->setToolTip("How the slab's slices make one: maximum (MIP), minimum (MinIP) or mean");
    row->addWidget(slabMode);

    // Cine through the current view's slices.
    auto* cine = new QPushButton("Cine", this);
    cine->setObjectName("cinePlay");
    cine->setCheckable(true);
    cine->setToolTip("Play through the slices of the view clicked last");
    row->addWidget(cine);
    auto* fps = new QDoubleSpinBox(this);
    fps->setObjectName("cineFps");
    fps->setRange(1, 30);
    fps->setDecimals(0);
    fps->setValue(cineFps_);
    fps->setSuffix(" fps");
    fps->setToolTip("Cine frames (slices) a second");
    row->addWidget(fps);
    cine_ = new QTimer(this);
    cine_->setInterval(int(std::lround(1000 / cineFps_)));
    connect(cine_, &QTimer::timeout, this, [this] {
        if (current_ && current_->isVisible())
            current_->advanceSlice();
    });
    connect(cine, &QPushButton::toggled, this, [this](bool on) { setCine(on); });
    connect(fps, &QDoubleSpinBox::valueChanged, this, [this](double f) { setCineFps(f); });

    // A free oblique plane (tilted by its handles) faces the 3D view again.
    auto* follow = new QAction("Follow 3D View", this);
    follow->setObjectName("obliqueFollow3D");
    follow->setToolTip("The oblique view faces the 3D view again (a double click on a handle)");
    follow->setEnabled(false);
    row->addAction(follow);

    auto* tools = new QActionGroup(this);
    const std::pair<const char*, SliceTool> toolNames[] = {
        {"&Navigate (click sets the focus point)", SliceTool::Navigate},
        {"&Length (drag)", SliceTool::Length},
        {"&Angle (click three points)", SliceTool::Angle},
        {"&Ellipse ROI (drag corner to corner)", SliceTool::Ellipse},
        {"&Polygon ROI (click points, double-click to close)", SliceTool::Polygon}};
    const char* shortText[] = {"Navigate", "Length", "Angle", "Ellipse", "Polygon"};
    for (int i = 0; i < 5; ++i) {
        const SliceTool t = toolNames[i].second;
        auto* a = new QAction(toolNames[i].first, this);
        a->setCheckable(true);
        a->setChecked(i == 0);
        a->setShortcut(QKeySequence(Qt::Key_F2 + i));
        a->setIconText(shortText[i]);
        a->setObjectName(QString("sliceTool%1").arg(shortText[i]));
        tools->addAction(a);
        connect(a, &QAction::triggered, this, [this, t] { setTool(t); });
        toolActions_.push_back(a);
        row->addAction(a);
    }
    layout->addWidget(row);

    outer_ = new QSplitter(Qt::Vertical, this);
    outer_->setObjectName("sliceSplitter");
    top_ = new QSplitter(Qt::Horizontal, outer_);
    bottom_ = new QSplitter(Qt::Horizontal, outer_);
    for (QSplitter* s : {outer_, top_, bottom_})
        s->setChildrenCollapsible(false);
    top_->addWidget(threeD_);
    for (SliceOrientation o : {SliceOrientation::Axial, SliceOrientation::Coronal,
                               SliceOrientation::Sagittal, SliceOrientation::Oblique}) {
        auto* v = new SliceView(o, this);
        views_.push_back(v);
        bottom_->addWidget(v);
        v->setMeasurements(store_);
        v->setOverlay(overlayOpacity_, overlayOutline_);
        connect(v, &SliceView::focusPicked, this, [this, v](const Vec3& lps) {
            current_ = v;
            emit focusPicked(lps);
        });
        connect(v, &SliceView::cursorText, this, [this, v](const QString& t) {
            current_ = v;
            emit cursorText(t);
        });
        connect(v, &SliceView::windowLevelChanged, this, [this, v](double w, double l) {
            for (SliceView* other : views_)
                if (other != v)
                    other->setWindowLevel(w, l);
            showInBox(w, l);
        });
    }
    current_ = views_.front();
    layout->addWidget(outer_, 1);
    SliceView* oblique = view(SliceOrientation::Oblique);
    connect(follow, &QAction::triggered, oblique, &SliceView::followCamera);
    connect(oblique, &SliceView::obliqueFreeChanged, follow, &QAction::setEnabled);

    // The measurements' list, for a dock of the window.
    list_ = new QWidget;
    list_->setObjectName("measurementList");
    auto* listLayout = new QVBoxLayout(list_);
    table_ = new QTableWidget(0, 4, list_);
    table_->setObjectName("measurementTable");
    table_->setHorizontalHeaderLabels({"#", "Measurement", "Slice", "Figures"});
    table_->verticalHeader()->hide();
    table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    table_->setSelectionBehavior(QAbstractItemView::SelectRows);
    table_->setSelectionMode(QAbstractItemView::SingleSelection);
    table_->horizontalHeader()->setStretchLastSection(true);
    listLayout->addWidget(table_);
    auto* buttons = new QHBoxLayout;
    auto* remove = new QPushButton("Delete", list_);
    auto* removeAll = new QPushButton("Delete All", list_);
    auto* exportCsv = new QPushButton("Export CSV...", list_);
    exportCsv->setObjectName("exportMeasurements");
    buttons->addWidget(remove);
    buttons->addWidget(removeAll);
    buttons->addStretch();
    buttons->addWidget(exportCsv);
    listLayout->addLayout(buttons);
    connect(remove, &QPushButton::clicked, this, [this] { store_->remove(store_->selected()); });
    connect(removeAll, &QPushButton::clicked, this, [this] { store_->setAll({}); });
    connect(exportCsv, &QPushButton::clicked, this, &SliceDock::exportMeasurementsRequested);
    connect(store_, &MeasurementStore::changed, this, &SliceDock::fillList);
    connect(table_, &QTableWidget::itemSelectionChanged, this, [this] {
        const auto rows = table_->selectionModel()->selectedRows();
        if (rows.isEmpty())
            return;
        const int i = rows.front().row();
        if (i == store_->selected())
            return;
        store_->select(i);
        // The slices go to the measurement's plane.
        const Measurement& m = store_->list()[std::size_t(i)];
        if (!m.points.empty()) {
            setFocusPoint(m.points[0]);
            emit focusPicked(m.points[0]);
        }
    });

    connect(wl, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (i < 0 || std::size_t(i) >= windowLevelPresets().size())
            return;  // the "Custom" entry: what a right-drag set, already shown
        const WindowLevel& p = windowLevelPresets()[std::size_t(i)];
        setWindowLevel(p.window, p.level);
    });
    connect(lay, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (i >= 0 && i < kSingleEntries)
            setSliceLayout(kLayoutEntries[i], single_);
        else if (i >= kSingleEntries)
            setSliceLayout(SliceLayout::Single, SliceOrientation(i - kSingleEntries));
    });
    connect(opacity, &QSlider::valueChanged, this,
            [this](int v) { setOverlay(v / 100.0, overlayOutline_); });
    connect(outline, &QCheckBox::toggled, this,
            [this](bool on) { setOverlay(overlayOpacity_, on); });
    connect(slabMm, &QDoubleSpinBox::valueChanged, this, [this](double mm) {
        setSlab({mm, slab_.mode});
    });
    connect(slabMode, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (i >= 0)
            setSlab({slab_.thicknessMm, SlabMode(i)});
    });
    setSliceLayout(SliceLayout::ThreeDAndSlices);
}

void SliceDock::setCine(bool on) {
    if (on && !cine_->isActive())
        cine_->start();
    else if (!on)
        cine_->stop();
    if (auto* b = findChild<QPushButton*>("cinePlay")) {
        const QSignalBlocker quiet(b);
        b->setChecked(on);
        b->setText(on ? "Stop" : "Cine");
    }
}

bool SliceDock::cineRunning() const {
    return cine_->isActive();
}

void SliceDock::setCineFps(double fps) {
    cineFps_ = std::clamp(fps, 1.0, 30.0);
    cine_->setInterval(int(std::lround(1000 / cineFps_)));
    if (auto* s = findChild<QDoubleSpinBox*>("cineFps")) {
        const QSignalBlocker quiet(s);
        s->setValue(cineFps_);
    }
}

void SliceDock::setSlab(const Slab& slab) {
    slab_ = Slab{std::clamp(slab.thicknessMm, 0.0, kMaxSlabMm), slab.mode};
    for (SliceView* v : views_)
        v->setSlab(slab_);
    if (auto* s = findChild<QDoubleSpinBox*>("slabThickness")) {
        const QSignalBlocker quiet(s);
        s->setValue(slab_.thicknessMm);
    }
    if (auto* m = findChild<QComboBox*>("slabMode")) {
        const QSignalBlocker quiet(m);
        m->setCurrentIndex(int(slab_.mode));
    }
}

void SliceDock::setSliceLayout(SliceLayout layout, SliceOrientation single) {
    layout_ = layout;
    single_ = single;
    // The 3D view stays first in the top splitter whatever the layout (a GL widget is not moved
    // between parents); the slice views move to where the layout wants them.
    std::vector<SliceView*> top, bottom;
    const std::vector<SliceView*>& v = views_;
    switch (layout) {
        case SliceLayout::ThreeDAndSlices:
            bottom = {v[0], v[1], v[2]};
            break;
        case SliceLayout::TwoByTwo:
            top = {v[0], v[1]};
            bottom = {v[2], v[3]};
            break;
        case SliceLayout::Single:
            top = {view(single)};
            break;
        case SliceLayout::OneByThree:
            top = {v[0], v[1], v[2]};
            break;
        case SliceLayout::ThreeDAlone:
            break;
    }
    for (std::size_t i = 0; i < top.size(); ++i)
        top_->insertWidget(int(i) + 1, top[i]);
    for (std::size_t i = 0; i < bottom.size(); ++i)
        bottom_->insertWidget(int(i), bottom[i]);
    for (SliceView* s : views_) {
        const bool shown = std::find(top.begin(), top.end(), s) != top.end() ||
                           std::find(bottom.begin(), bottom.end(), s) != bottom.end();
        s->setVisible(shown);
    }
    threeD_->setVisible(layout == SliceLayout::ThreeDAndSlices ||
                        layout == SliceLayout::ThreeDAlone);
    top_->setVisible(true);  // a splitter whose widgets were all hidden hides itself
    bottom_->setVisible(!bottom.empty());
    applySizes();
    // Once more when the splitters have taken in the widgets moved and shown (they do so on
    // posted events, and would keep a row that was empty at zero height); sizes from a session
    // are used by that one and then let go.
    QTimer::singleShot(0, this, [this] {
        applySizes();
        restoredSizes_ = false;
        savedSizes_ = {};
    });
    if (auto* box = findChild<QComboBox*>("sliceLayout")) {
        const QSignalBlocker quiet(box);
        box->setCurrentIndex(layoutEntry(layout, single));
    }
    if (!views_.empty() && !current_->isVisibleTo(this))
        for (SliceView* s : views_)
            if (s->isVisibleTo(this)) {
                current_ = s;
                break;
            }
}

void SliceDock::applySizes() {
    if (restoredSizes_) {  // as a session left them
        setShownSizes(outer_, savedSizes_.rowSizes);
        setShownSizes(top_, savedSizes_.topSizes);
        setShownSizes(bottom_, savedSizes_.bottomSizes);
        return;
    }
    // The 3D view over a strip of a third; otherwise equal shares.
    const int h = std::max(outer_->height(), 400), w = std::max(outer_->width(), 600);
    if (layout_ == SliceLayout::ThreeDAndSlices)
        outer_->setSizes({h * 2 / 3, h / 3});
    else
        outer_->setSizes({h / 2, h / 2});
    auto share = [w](QSplitter* s) {
        QList<int> sizes;
        int shown = 0;
        for (int i = 0; i < s->count(); ++i)
            shown += s->widget(i)->isVisibleTo(s) ? 1 : 0;
        for (int i = 0; i < s->count(); ++i)
            sizes << (s->widget(i)->isVisibleTo(s) ? w / std::max(1, shown) : 0);
        s->setSizes(sizes);
    };
    share(top_);
    share(bottom_);
}

void SliceDock::setSegmentStyles(const std::vector<Segment>& segments) {
    for (SliceView* v : views_)
        v->setSegmentStyles(segments);
}

void SliceDock::setStudySegments(const std::shared_ptr<const Study>& study) {
    study_ = study;
    for (SliceView* v : views_)
        v->setStudySegments(study);
}

void SliceDock::setSliceInput(SliceInput* input) {
    for (SliceView* v : views_)
        v->setInput(input);
}

void SliceDock::setMaskOverlay(const SliceMaskOverlay& overlay) {
    for (SliceView* v : views_)
        v->setMaskOverlay(overlay);
}

void SliceDock::refreshMaskOverlay() {
    for (SliceView* v : views_)
        v->refreshMaskOverlay();
}

void SliceDock::setStudy(const std::shared_ptr<const Study>& study) {
    const bool sameSeries = study && study_ &&
                            study->volume.study.sourcePath == study_->volume.study.sourcePath &&
                            study->volume.study.seriesUid == study_->volume.study.seriesUid;
    study_ = study;
    shownAt_.reset();
    if (!sameSeries)
        setCine(false);  // another study starts still
    for (SliceView* v : views_)
        v->setStudy(study);
    if (camera_)
        setCamera(*camera_);
    if (pending_)
        setState(*std::exchange(pending_, std::nullopt));
    else if (!sameSeries)
        store_->setAll({});
}

void SliceDock::setFocusPoint(const Vec3& lps) {
    if (shownAt_ && *shownAt_ == lps)
        return;
    shownAt_ = lps;
    for (SliceView* v : views_)
        v->setFocusPoint(lps);
}

void SliceDock::setCamera(const render::CameraSettings& camera) {
    camera_ = camera;
    if (!study_)
        return;
    const render::CameraFrame c = render::makeCamera(camera, study_->volume.grid, 100, 100);
    view(SliceOrientation::Oblique)->setObliqueAxes(c.forward, c.right, -c.up);
}

void SliceDock::setWindowLevel(double window, double level) {
    for (SliceView* v : views_)
        v->setWindowLevel(window, level);
    showInBox(window, level);
}

void SliceDock::setOverlay(double opacity, bool outline) {
    overlayOpacity_ = std::clamp(opacity, 0.0, 1.0);
    overlayOutline_ = outline;
    for (SliceView* v : views_)
        v->setOverlay(overlayOpacity_, overlayOutline_);
    if (auto* s = findChild<QSlider*>("overlayOpacity")) {
        const QSignalBlocker quiet(s);
        s->setValue(int(std::lround(overlayOpacity_ * 100)));
    }
    if (auto* c = findChild<QCheckBox*>("overlayOutline")) {
        const QSignalBlocker quiet(c);
        c->setChecked(overlayOutline_);
    }
}

void SliceDock::setTool(SliceTool tool) {
    for (SliceView* v : views_)
        v->setTool(tool);
    toolActions_[std::size_t(tool)]->setChecked(true);
}

void SliceDock::resetZoomPan() {
    for (SliceView* v : views_)
        v->resetZoomPan();
}

SliceViewState SliceDock::state() const {
    SliceViewState s;
    s.layout = layout_;
    s.single = single_;
    s.overlayOpacity = overlayOpacity_;
    s.overlayOutline = overlayOutline_;
    s.slab = slab_;
    s.measurements = store_->list();
    if (restoredSizes_) {  // not laid out yet: what the session asked for
        s.rowSizes = savedSizes_.rowSizes;
        s.topSizes = savedSizes_.topSizes;
        s.bottomSizes = savedSizes_.bottomSizes;
    } else {
        s.rowSizes = shownSizes(outer_);
        s.topSizes = shownSizes(top_);
        s.bottomSizes = shownSizes(bottom_);
    }
    for (std::size_t i = 0; i < views_.size(); ++i)
        s.zoom[i] = {views_[i]->zoom(), views_[i]->panRightMm(), views_[i]->panDownMm()};
    s.obliqueFree = view(SliceOrientation::Oblique)->freeOblique();
    return s;
}

void SliceDock::setState(const SliceViewState& s) {
    setSliceLayout(s.layout, s.single);
    // The splitters take the session's sizes (on the pass setSliceLayout posted, once the views
    // moved are laid out); a session without them keeps the layout's shares.
    savedSizes_ = s;
    restoredSizes_ = !s.rowSizes.empty() || !s.topSizes.empty() || !s.bottomSizes.empty();
    applySizes();
    for (std::size_t i = 0; i < views_.size(); ++i)
        views_[i]->setZoomPan(s.zoom[i].zoom, s.zoom[i].panRightMm, s.zoom[i].panDownMm);
    view(SliceOrientation::Oblique)->setFreeOblique(s.obliqueFree);
    setOverlay(s.overlayOpacity, s.overlayOutline);
    setSlab(s.slab);
    store_->setAll(s.measurements);
}

void SliceDock::fillList() {
    const QSignalBlocker quiet(table_);
    const auto& list = store_->list();
    table_->setRowCount(int(list.size()));
    for (std::size_t i = 0; i < list.size(); ++i) {
        const Measurement& m = list[i];
        SlicePlane p;
        p.normal = m.normal;
        p.centre = m.points.empty() ? Vec3{} : m.points[0];
        QString slice = m.in3D ? QString("3D view") : QString(orientationName(m.view));
        if (study_ && m.view != SliceOrientation::Oblique && !m.in3D) {
            const SliceIndex s = sliceIndexOf(p, study_->volume.grid, kSliceNumberTiltDeg);
            if (s.axis >= 0)
                slice += QString(" %1/%2").arg(s.index + 1).arg(s.count);
        }
        QString figures =
            study_ ? QString::fromStdString(figuresText(m, study_->volume)) : QString();
        if (m.in3D && m.points.size() == 2) {  // on no slice: where its ends lie
            auto lps = [](const Vec3& q) {
                return QString("%1, %2, %3")
                    .arg(q.x, 0, 'f', 1)
                    .arg(q.y, 0, 'f', 1)
                    .arg(q.z, 0, 'f', 1);
            };
            figures += QString("  LPS %1 to %2 mm").arg(lps(m.points[0]), lps(m.points[1]));
        }
        const QString cells[] = {QString::number(i + 1), kindName(m.kind), slice, figures};
        for (int c = 0; c < 4; ++c)
            table_->setItem(int(i), c, new QTableWidgetItem(cells[c]));
    }
    table_->resizeColumnsToContents();
    table_->clearSelection();
    if (store_->selected() >= 0)
        table_->selectRow(store_->selected());
}

void SliceDock::showInBox(double window, double level) {
    auto* box = findChild<QComboBox*>("windowLevel");
    const QSignalBlocker quiet(box);  // showing the values, not choosing them
    const auto& presets = windowLevelPresets();
    for (std::size_t i = 0; i < presets.size(); ++i)
        if (presets[i].window == window && presets[i].level == level) {
            box->setCurrentIndex(int(i));
            return;
        }
    const QString text = QString("Custom  %1/%2").arg(window, 0, 'f', 0).arg(level, 0, 'f', 0);
    if (box->count() == int(presets.size()))
        box->addItem(text);
    else
        box->setItemText(box->count() - 1, text);
    box->setCurrentIndex(box->count() - 1);
}

void SliceDock::choosePreset(int i) {
    if (auto* box = findChild<QComboBox*>("windowLevel"))
        box->setCurrentIndex(i);
}

double SliceDock::window() const {
    return views_.front()->window();
}
double SliceDock::level() const {
    return views_.front()->level();
}

}  // namespace clearview::app
