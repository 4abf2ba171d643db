// The Segment Editor's widgets: the working segment (chosen, or named new), the tools and their
// options, the masking, the message line; and showing the segment as a focus or context layer.
#include "app/gui/SegmentEditor.h"

#include <QButtonGroup>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMainWindow>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QStackedWidget>
#include <QTableView>
#include <QToolButton>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "app/common/LayerData.h"
#include "app/common/SegmentColors.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/SegmentEditorInput.h"
#include "app/gui/SegmentEditorPreview.h"
#include "app/gui/SegmentList.h"
#include "app/gui/SliceDock.h"
#include "app/gui/Viewport.h"
#include "app/gui/WindowContext.h"

namespace clearview::app {

namespace {

using Tool = SegmentEditor::Tool;

struct ToolInfo {
    Tool tool;
    const char* name;
    const char* tip;
};
const ToolInfo kTools[] = {
    {Tool::Threshold, "Threshold", "The voxels within a range of values, previewed as you move it"},
    {Tool::Paint, "Paint",
     "A brush in mm: drag in a slice (a disc, or a sphere) or on a 3D surface"},
    {Tool::Erase, "Erase", "The brush taking voxels away"},
    {Tool::Grow, "Grow", "Click seeds: what is connected to them within a range, previewed"},
    {Tool::Islands, "Islands", "Keep the largest, keep the one clicked, remove small ones"},
    {Tool::Scissors, "Scissors", "Drag a shape over a slice or the 3D view: cut along the view"},
    {Tool::Logical, "Logical", "Add, subtract or intersect another segment"},
    {Tool::Margin, "Margin", "Grow or shrink by millimetres"},
    {Tool::Hollow, "Hollow", "Keep a shell of a thickness"},
    {Tool::Smooth, "Smooth", "Median, opening or closing in mm"},
    {Tool::FillHoles, "Fill holes", "Fill the enclosed cavities"},
};

QDoubleSpinBox* mmBox(QWidget* parent, double lo, double hi, double value, const char* name) {
    auto* b = new QDoubleSpinBox(parent);
    b->setObjectName(name);
    b->setRange(lo, hi);
    b->setDecimals(1);
    b->setSingleStep(0.5);
    b->setSuffix(" mm");
    b->setValue(value);
    b->setKeyboardTracking(false);
    return b;
}

QLabel* hint(QWidget* parent, const QString& text) {
    auto* l = new QLabel(text, parent);
    l->setWordWrap(true);
    l->setStyleSheet("color: palette(mid)");
    return l;
}

}  // namespace

SegmentEditor::SegmentEditor(WindowContext& window, SegmentsController& segments)
    : QWidget(window.window()),
      window_(&window),
      segments_(&segments),
      input_(std::make_unique<SegmentEditorInput>(*this)),
      surface_(std::make_unique<SurfacePreview>(this, window.viewport())) {
    setObjectName("segmentEditor");
    buildWidgets();
    window_->sliceDock()->setSliceInput(input_.get());
    window_->viewport()->setEditInput(input_.get());
    setTool(Tool::None);
}

SegmentEditor::~SegmentEditor() {
    window_->sliceDock()->setSliceInput(nullptr);
    window_->viewport()->setEditInput(nullptr);
}

void SegmentEditor::buildWidgets() {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);

    // The working segment.
    auto* which = new QHBoxLayout;
    which->addWidget(new QLabel("Segment", this));
    segmentBox = new QComboBox(this);
    segmentBox->setObjectName("editorSegment");
    segmentBox->setToolTip("The segment being edited: one made in ClearView");
    which->addWidget(segmentBox, 1);
    layout->addLayout(which);
    auto* named = new QHBoxLayout;
    nameEdit = new QLineEdit(this);
    nameEdit->setObjectName("editorNewName");
    nameEdit->setPlaceholderText("Name of a new segment (tumour, aorta...)");
    named->addWidget(nameEdit, 1);
    newButton = new QPushButton("New", this);
    newButton->setObjectName("editorNew");
    newButton->setToolTip("A new segment of this name: its first edit makes it");
    named->addWidget(newButton);
    layout->addLayout(named);
    segmentInfo = new QLabel(this);
    segmentInfo->setObjectName("editorSegmentInfo");
    segmentInfo->setWordWrap(true);
    layout->addWidget(segmentInfo);
    auto* show = new QHBoxLayout;
    showFocusButton = new QPushButton("Show as focus", this);
    showFocusButton->setObjectName("editorShowFocus");
    showContextButton = new QPushButton("Show as context", this);
    showContextButton->setObjectName("editorShowContext");
    distanceImportance = new QCheckBox("distance importance", this);
    distanceImportance->setObjectName("editorDistanceImportance");
    distanceImportance->setChecked(true);
    distanceImportance->setToolTip(
        "Shown as focus, the context clears by its distance to this segment");
    show->addWidget(showFocusButton);
    show->addWidget(showContextButton);
    show->addWidget(distanceImportance);
    layout->addLayout(show);

    // The tools: a click chooses one, a click on the chosen one gives the mouse back to the views.
    auto* grid = new QGridLayout;
    grid->setSpacing(2);
    toolGroup_ = new QButtonGroup(this);
    toolGroup_->setExclusive(false);
    int n = 0;
    for (const ToolInfo& t : kTools) {
        auto* b = new QToolButton(this);
        b->setText(t.name);
        b->setToolTip(t.tip);
        b->setCheckable(true);
        b->setObjectName(QString("editorTool%1").arg(QString(t.name).remove(' ')));
        b->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
        grid->addWidget(b, n / 3, n % 3);  // three a row: the dock's width
        toolButtons[t.tool] = b;
        toolGroup_->addButton(b);
        const Tool tool = t.tool;
        connect(b, &QToolButton::clicked, this,
                [this, tool](bool on) { setTool(on ? tool : Tool::None); });
        ++n;
    }
    layout->addLayout(grid);

    pages = new QStackedWidget(this);
    pages->setObjectName("editorPages");
    pages->addWidget(
        hint(this, "Choose a tool. Each stroke or Apply is a step of Edit > Undo (Ctrl+Z)."));
    for (const ToolInfo& t : kTools)
        if (t.tool != Tool::Erase)  // Erase shares Paint's page
            pages->addWidget(buildToolPage(t.tool));
    layout->addWidget(pages);
    applyButton = new QPushButton("Apply", this);
    applyButton->setObjectName("editorApply");
    layout->addWidget(applyButton);
    layout->addWidget(buildMasking());
    messageLabel = new QLabel(this);
    messageLabel->setObjectName("editorMessage");
    messageLabel->setWordWrap(true);
    messageLabel->setTextFormat(Qt::PlainText);
    messageLabel->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(messageLabel);
    layout->addStretch(1);

    connect(newButton, &QPushButton::clicked, this, &SegmentEditor::startNewSegment);
    connect(nameEdit, &QLineEdit::returnPressed, this, &SegmentEditor::startNewSegment);
    connect(segmentBox, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (!syncing_ && i >= 0)
            chooseSegment(segmentBox->itemData(i).toInt());
    });
    connect(applyButton, &QPushButton::clicked, this, &SegmentEditor::apply);
    connect(showFocusButton, &QPushButton::clicked, this, [this] { showAs(true); });
    connect(showContextButton, &QPushButton::clicked, this, [this] { showAs(false); });
}

QWidget* SegmentEditor::buildToolPage(Tool tool) {
    auto* page = new QWidget(this);
    auto* form = new QFormLayout(page);
    form->setContentsMargins(0, 0, 0, 0);
    switch (tool) {
        case Tool::Threshold: {
            thresholdLo = new QSlider(Qt::Horizontal, page);
            thresholdLo->setObjectName("thresholdLo");
            thresholdHi = new QSlider(Qt::Horizontal, page);
            thresholdHi->setObjectName("thresholdHi");
            thresholdLoBox = new QDoubleSpinBox(page);
            thresholdLoBox->setObjectName("thresholdLoBox");
            thresholdHiBox = new QDoubleSpinBox(page);
            thresholdHiBox->setObjectName("thresholdHiBox");
            for (QDoubleSpinBox* b : {thresholdLoBox, thresholdHiBox}) {
                b->setDecimals(0);
                b->setKeyboardTracking(false);
            }
            auto row = [&](QSlider* s, QDoubleSpinBox* b) {
                auto* h = new QHBoxLayout;
                h->addWidget(s, 1);
                h->addWidget(b);
                return h;
            };
            form->addRow("From", row(thresholdLo, thresholdLoBox));
            form->addRow("to", row(thresholdHi, thresholdHiBox));
            form->addRow(hint(page,
                              "The preview follows the sliders in the slices and in 3D; "
                              "Apply puts it into the segment."));
            // The slider moves the box, the box the slider; either updates the preview.
            for (auto [s, b] :
                 {std::pair{thresholdLo, thresholdLoBox}, std::pair{thresholdHi, thresholdHiBox}}) {
                connect(s, &QSlider::valueChanged, this, [this, b = b](int v) {
                    if (syncing_)
                        return;
                    {
                        const QSignalBlocker quiet(b);
                        b->setValue(v);
                    }
                    updatePreview();
                });
                connect(b, &QDoubleSpinBox::valueChanged, this, [this, s = s](double v) {
                    if (syncing_)
                        return;
                    {
                        const QSignalBlocker quiet(s);
                        s->setValue(int(std::lround(v)));
                    }
                    updatePreview();
                });
            }
            break;
        }
        case Tool::Paint: {
            brushRadius = mmBox(page, 0.5, 100, 5, "brushRadius");
            brushRadius->setToolTip("The brush's radius (Paint and Erase)");
            form->addRow("Radius", brushRadius);
            sphereBrush = new QCheckBox("A sphere in the slices too (else a disc)", page);
            sphereBrush->setObjectName("sphereBrush");
            form->addRow(sphereBrush);
            form->addRow(hint(page,
                              "Drag in a slice, or on a surface of the 3D view (a sphere "
                              "there); Ctrl+drag still turns the 3D view."));
            break;
        }
        case Tool::Grow: {
            growLo = new QDoubleSpinBox(page);
            growLo->setObjectName("growLo");
            growHi = new QDoubleSpinBox(page);
            growHi->setObjectName("growHi");
            for (QDoubleSpinBox* b : {growLo, growHi}) {
                b->setDecimals(0);
                b->setKeyboardTracking(false);
                connect(b, &QDoubleSpinBox::valueChanged, this, [this] {
                    if (!syncing_)
                        updatePreview();
                });
            }
            auto* h = new QHBoxLayout;
            h->addWidget(growLo);
            h->addWidget(new QLabel("to", page));
            h->addWidget(growHi);
            form->addRow("Range", h);
            seedInfo = new QLabel("No seeds", page);
            seedInfo->setObjectName("seedInfo");
            clearSeedsButton = new QPushButton("Clear seeds", page);
            clearSeedsButton->setObjectName("clearSeeds");
            auto* s = new QHBoxLayout;
            s->addWidget(seedInfo, 1);
            s->addWidget(clearSeedsButton);
            form->addRow(s);
            form->addRow(hint(page,
                              "Click seeds in a slice or on a 3D surface: what is "
                              "connected to them within the range is previewed; Apply "
                              "adds it to the segment."));
            connect(clearSeedsButton, &QPushButton::clicked, this, &SegmentEditor::clearSeeds);
            break;
        }
        case Tool::Islands: {
            islandMode = new QComboBox(page);
            islandMode->setObjectName("islandMode");
            islandMode->addItems(
                {"Keep the largest", "Keep the one clicked", "Remove those smaller than"});
            islandMinMl = new QDoubleSpinBox(page);
            islandMinMl->setObjectName("islandMinMl");
            islandMinMl->setRange(0.001, 100000);
            islandMinMl->setDecimals(3);
            islandMinMl->setValue(1);
            islandMinMl->setSuffix(" mL");
            islandMinMl->setKeyboardTracking(false);
            form->addRow(islandMode);
            form->addRow("Smaller than", islandMinMl);
            islandInfo = new QLabel(page);
            islandInfo->setObjectName("islandInfo");
            form->addRow(islandInfo);
            form->addRow(hint(page, "Keep the one clicked: click it in a slice or in 3D."));
            connect(islandMode, &QComboBox::currentIndexChanged, this, [this](int i) {
                islandMinMl->setEnabled(i == int(IslandMode::Small));
                applyButton->setEnabled(i != int(IslandMode::Clicked));
            });
            break;
        }
        case Tool::Scissors: {
            scissorsMode = new QComboBox(page);
            scissorsMode->setObjectName("scissorsMode");
            scissorsMode->addItems({"Erase inside", "Erase outside", "Fill inside"});
            form->addRow(scissorsMode);
            form->addRow(hint(page,
                              "Drag a shape over a slice or the 3D view; on release it "
                              "cuts through the whole volume along the view."));
            break;
        }
        case Tool::Logical: {
            logicalOperation = new QComboBox(page);
            logicalOperation->setObjectName("logicalOperation");
            logicalOperation->addItems({"Add", "Subtract", "Intersect with"});
            logicalSegment = new QComboBox(page);
            logicalSegment->setObjectName("logicalSegment");
            form->addRow(logicalOperation, logicalSegment);
            break;
        }
        case Tool::Margin:
            marginMm = mmBox(page, -100, 100, 2, "marginMm");
            marginMm->setToolTip("Grow by this much; a negative margin shrinks");
            form->addRow("Margin", marginMm);
            break;
        case Tool::Hollow:
            hollowMm = mmBox(page, 0.1, 100, 2, "hollowMm");
            hollowSide = new QComboBox(page);
            hollowSide->setObjectName("hollowSide");
            hollowSide->addItems(
                {"inside the surface", "across it (half each side)", "outside the surface"});
            form->addRow("Shell", hollowMm);
            form->addRow("lying", hollowSide);
            break;
        case Tool::Smooth:
            smoothKind = new QComboBox(page);
            smoothKind->setObjectName("smoothKind");
            smoothKind->addItems(
                {"Median", "Opening (removes what is thinner)", "Closing (fills gaps narrower)"});
            smoothMm = mmBox(page, 0.5, 100, 3, "smoothMm");
            form->addRow(smoothKind);
            form->addRow("Size", smoothMm);
            break;
        case Tool::FillHoles:
            form->addRow(hint(page, "Fills every cavity the segment encloses."));
            break;
        default:
            break;
    }
    return page;
}

QWidget* SegmentEditor::buildMasking() {
    auto* box = new QGroupBox("Masking: edit only", this);
    box->setObjectName("editorMasking");
    auto* form = new QFormLayout(box);
    maskMode = new QComboBox(box);
    maskMode->setObjectName("maskMode");
    maskMode->addItems({"everywhere", "inside the segments", "outside the segments"});
    maskSegments = new QLineEdit(box);
    maskSegments->setObjectName("maskSegments");
    maskSegments->setPlaceholderText("liver+spleen (names or labels)");
    maskFromList = new QPushButton("Selected", box);
    maskFromList->setObjectName("maskFromList");
    maskFromList->setToolTip("The segments selected in the Segments dock");
    auto* which = new QHBoxLayout;
    which->addWidget(maskSegments, 1);
    which->addWidget(maskFromList);
    form->addRow(maskMode);
    form->addRow(which);
    maskRange = new QCheckBox("within", box);
    maskRange->setObjectName("maskRange");
    maskLo = new QDoubleSpinBox(box);
    maskLo->setObjectName("maskLo");
    maskHi = new QDoubleSpinBox(box);
    maskHi->setObjectName("maskHi");
    auto* range = new QHBoxLayout;
    range->addWidget(maskRange);
    for (QDoubleSpinBox* b : {maskLo, maskHi}) {
        b->setDecimals(0);
        b->setKeyboardTracking(false);
        range->addWidget(b, 1);
    }
    form->addRow(range);
    connect(maskFromList, &QPushButton::clicked, this, [this] {
        // The rows selected in the Segments dock, as segment:A+B names them.
        SegmentList* list = window_->layersPanel()->segmentList();
        QStringList names;
        for (const QModelIndex& i :
             list->view()->selectionModel()->selectedRows(SegmentTableModel::Name))
            names << i.data().toString();
        maskSegments->setText(names.join('+'));
        if (!names.isEmpty() && maskMode->currentIndex() == int(MaskMode::Everywhere))
            maskMode->setCurrentIndex(int(MaskMode::Inside));
    });
    // A change of the masking changes what a preview would make.
    auto again = [this] {
        maskInside_.reset();
        if (!syncing_ && preview_)
            updatePreview();
    };
    connect(maskMode, &QComboBox::currentIndexChanged, this, again);
    connect(maskSegments, &QLineEdit::editingFinished, this, again);
    connect(maskSegments, &QLineEdit::textChanged, this, [this] { maskInside_.reset(); });
    connect(maskRange, &QCheckBox::toggled, this, again);
    connect(maskLo, &QDoubleSpinBox::valueChanged, this, again);
    connect(maskHi, &QDoubleSpinBox::valueChanged, this, again);
    return box;
}

void SegmentEditor::studyShown() {
    clearPreview();
    input_->reset();
    value_ = 0;
    pendingName_.reset();
    pendingMask_ = seg::BitMask();
    masks_.clear();
    maskInside_.reset();
    history_.clear();
    seedPoints_.clear();
    seedVoxels_.clear();
    fitValueRanges();
    fillSegmentBox();
    fillLogicalBox();
    say({});
    showOverlay();
    showSegmentInfo();
}

void SegmentEditor::fitValueRanges() {
    const Study* study = window_->study().get();
    if (!study)
        return;
    const Volume& v = study->volume;
    const auto [lo, hi] = std::minmax_element(v.voxels.begin(), v.voxels.end());
    const double mn = lo == v.voxels.end() ? -1024 : *lo, mx = hi == v.voxels.end() ? 3071 : *hi;
    const bool hu = showsHounsfield(v);
    const QString unit = hu ? " HU" : "";
    const QString tip = hu ? "HU" : "the volume's own values (they are not HU)";
    syncing_ = true;
    for (QDoubleSpinBox* b : {thresholdLoBox, thresholdHiBox, growLo, growHi, maskLo, maskHi}) {
        b->setRange(mn, mx);
        b->setSuffix(unit);
        b->setToolTip(tip);
    }
    for (QSlider* s : {thresholdLo, thresholdHi}) {
        s->setRange(int(mn), int(mx));
        s->setToolTip(tip);
    }
    // A start that means something: bone in a CT, the upper half of other values.
    const double tLo = hu ? std::clamp(200.0, mn, mx) : std::round((mn + mx) / 2);
    thresholdLoBox->setValue(tLo);
    thresholdHiBox->setValue(mx);
    thresholdLo->setValue(int(tLo));
    thresholdHi->setValue(int(mx));
    growLo->setValue(hu ? std::clamp(-50.0, mn, mx) : mn);
    growHi->setValue(hu ? std::clamp(150.0, mn, mx) : mx);
    maskLo->setValue(mn);
    maskHi->setValue(mx);
    syncing_ = false;
}

void SegmentEditor::fillSegmentBox() {
    const Study* study = window_->study().get();
    syncing_ = true;
    segmentBox->clear();
    if (pendingName_)
        segmentBox->addItem(*pendingName_ + " (new, not made yet)", 0);
    if (study && study->labels)
        for (const MadeSegment& m : study->made)
            if (const Segment* s = study->labels->find(m.value))
                segmentBox->addItem(QString::fromStdString(s->name), m.value);
    if (segmentBox->count() == 0)
        segmentBox->addItem("(none: name a new one)", -1);
    const int at = segmentBox->findData(value_ > 0 ? value_ : (pendingName_ ? 0 : -1));
    segmentBox->setCurrentIndex(std::max(at, 0));
    syncing_ = false;
}

void SegmentEditor::fillLogicalBox() {
    const Study* study = window_->study().get();
    const int keep = logicalSegment->currentData().toInt();
    logicalSegment->clear();
    if (study && study->labels)
        for (const Segment& s : study->labels->segments)
            if (s.value != value_)
                logicalSegment->addItem(QString::fromStdString(s.name), s.value);
    const int at = logicalSegment->findData(keep);
    if (at >= 0)
        logicalSegment->setCurrentIndex(at);
}

void SegmentEditor::setTool(Tool tool) {
    if (tool != tool_)
        clearPreview();
    tool_ = tool;
    input_->reset();
    for (auto& [t, b] : toolButtons) {
        const QSignalBlocker quiet(b);
        b->setChecked(t == tool);
    }
    // Erase shares Paint's page: pages hold None, then every tool but Erase in order.
    int page = 0;
    if (tool != Tool::None) {
        const Tool shown = tool == Tool::Erase ? Tool::Paint : tool;
        for (const ToolInfo& t : kTools) {
            if (t.tool == Tool::Erase)
                continue;
            ++page;
            if (t.tool == shown)
                break;
        }
    }
    pages->setCurrentIndex(page);
    const bool applies =
        tool == Tool::Threshold || tool == Tool::Grow || tool == Tool::Logical ||
        tool == Tool::Margin || tool == Tool::Hollow || tool == Tool::Smooth ||
        tool == Tool::FillHoles ||
        (tool == Tool::Islands && islandMode->currentIndex() != int(IslandMode::Clicked));
    applyButton->setEnabled(applies);
    applyButton->setVisible(tool != Tool::None && tool != Tool::Paint && tool != Tool::Erase &&
                            tool != Tool::Scissors);
    if (tool == Tool::Threshold || (tool == Tool::Grow && !seedVoxels_.empty()))
        updatePreview();
    showSegmentInfo();
    window_->sliceDock()->refreshMaskOverlay();  // the brush's outline, the seeds
}

double SegmentEditor::brushRadiusMm() const {
    return brushRadius->value();
}

bool SegmentEditor::islandsByClick() const {
    return islandMode->currentIndex() == int(IslandMode::Clicked);
}

bool SegmentEditor::sphereInSlices() const {
    return sphereBrush->isChecked();
}

void SegmentEditor::say(const QString& text, bool error) {
    message_ = text;
    messageIsError_ = error && !text.isEmpty();
    messageLabel->setStyleSheet(messageIsError_ ? "color: #d03030" : "");
    messageLabel->setText(text);
    if (!text.isEmpty())
        emit said(text, messageIsError_);
}

std::array<uint8_t, 3> SegmentEditor::segmentColor() const {
    const Study* study = window_->study().get();
    if (value_ > 0 && study && study->labels)
        if (const Segment* s = window_->layersPanel()->segmentList()->segment(value_))
            return s->color;
    if (pendingName_)  // as addMadeSegment will choose it where the name is known
        return anatomicalColor(pendingName_->toStdString())
            .value_or(std::array<uint8_t, 3>{255, 220, 0});
    return {255, 220, 0};
}

void SegmentEditor::showOverlay() {
    SliceMaskOverlay o;
    if (hasSegment()) {
        o.mask = shownMask();
        o.color = segmentColor();
        o.replacesLabel = value_;
    }
    window_->sliceDock()->setMaskOverlay(o);
}

void SegmentEditor::showSegmentInfo() {
    const Study* study = window_->study().get();
    QString text;
    if (!study) {
        text = "Open a study to make segments on it.";
    } else if (!hasSegment()) {
        text = "Name a new segment and press New, or choose one made before.";
    } else {
        const seg::MaskStats st =
            mask().dims() == study->volume.grid.dims ? seg::maskStats(mask()) : seg::MaskStats{};
        const QString name = value_ > 0 ? segmentBox->currentText() : *pendingName_;
        text = QString("%1%2: %3 voxels, %4 mL")
                   .arg(name)
                   .arg(value_ > 0 ? QString(" (label %1)").arg(value_) : QString(" (new)"))
                   .arg(st.voxels)
                   .arg(st.volumeMl, 0, 'f', st.volumeMl < 10 ? 2 : 1);
        if (tool_ == Tool::Islands && st.voxels > 0) {
            const std::vector<seg::Island> found = seg::islands(mask());
            islandInfo->setText(QString("%1 island%2; the largest %3 mL")
                                    .arg(found.size())
                                    .arg(found.size() == 1 ? "" : "s")
                                    .arg(found.front().volumeMl, 0, 'f', 2));
        }
    }
    segmentInfo->setText(text);
    showFocusButton->setEnabled(value_ > 0);
    showContextButton->setEnabled(value_ > 0);
}

void SegmentEditor::showAs(bool focus) {
    const Study* study = window_->study().get();
    const Segment* s =
        value_ > 0 ? window_->layersPanel()->segmentList()->segment(value_) : nullptr;
    if (!study || !s) {
        say("Make the segment first: its first edit makes it.", true);
        return;
    }
    Viewport* view = window_->viewport();
    render::ViewSettings settings = view->settings();
    auto it =
        std::find_if(settings.layers.begin(), settings.layers.end(), [&](const render::Layer& l) {
            return l.source == render::LayerSource::Segment &&
                   l.segments == std::vector<int>{value_};
        });
    if (focus && it == settings.layers.end()) {
        // As ticking it in the Segments dock does (the iso-surface focus makes way).
        window_->layersPanel()->addSegmentLayer(value_);
        settings = view->settings();
    } else if (it != settings.layers.end()) {
        it->role = focus ? render::LayerRole::Focus : render::LayerRole::Context;
        it->visible = true;
    } else {
        render::Layer l = focusSegmentLayer(*s, render::SurfaceShader::Diffuse);
        l.role = render::LayerRole::Context;
        settings.layers.insert(settings.layers.begin(), l);  // the context lies in front
    }
    if (focus && distanceImportance->isChecked())
        settings.importance = render::ImportanceMode::Distance;
    view->setSettings(settings);
    window_->layersPanel()->setLayers(view->settings().layers);
    say(QString("%1 is shown as %2%3")
            .arg(QString::fromStdString(s->name), focus ? "the focus" : "a context layer",
                 focus && distanceImportance->isChecked() ? " with distance importance" : ""));
}

}  // namespace clearview::app
