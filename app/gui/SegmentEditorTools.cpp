// The Segment Editor's edits (app/gui/SegmentEditor.h): every tool runs one of the core's rules
// (segmentation/SegmentEditing.h) on the working segment's voxels, through the masking
// (seg::applyEdit), and becomes one step of the window's Edit > Undo holding the voxels it flipped
// (seg::EditHistory). The study shown then holds the new voxels
// (SegmentsController::changeSegments): the Segments dock counts them, the 3D view makes the
// surface again, the slices draw them.
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QLineEdit>
#include <QSlider>

#include <algorithm>

#include "app/common/LayerData.h"
#include "app/common/MadeSegments.h"
#include "app/gui/SegmentEditor.h"
#include "app/gui/SegmentEditorPreview.h"
#include "app/gui/SegmentsController.h"
#include "app/gui/SliceDock.h"
#include "app/gui/UndoHistory.h"
#include "app/gui/Viewport.h"
#include "app/gui/WindowContext.h"
#include "core/Error.h"

namespace clearview::app {

namespace {

// The core's messages speak to the command line ("--segment-add: the name ..."): the dock says
// the same without the option.
QString dockText(const std::string& what) {
    QString s = QString::fromStdString(what);
    if (s.startsWith("--segment-add: "))
        s.remove(0, int(std::string("--segment-add: ").size()));
    return s;
}

// A wait cursor while a whole-volume rule runs on this thread.
struct Busy {
    Busy() { QApplication::setOverrideCursor(Qt::WaitCursor); }
    ~Busy() { QApplication::restoreOverrideCursor(); }
};

}  // namespace

QString SegmentEditor::valueText(double v) const {
    const Study* study = window_->study().get();
    return QString::number(v, 'f', 0) +
           (study && !showsHounsfield(study->volume) ? " (the volume's own value, not HU)" : " HU");
}

QString SegmentEditor::pointText(Vec3 lps) const {
    return QString("L %1 P %2 S %3 mm")
        .arg(lps.x, 0, 'f', 1)
        .arg(lps.y, 0, 'f', 1)
        .arg(lps.z, 0, 'f', 1);
}

// ---- The working segment

void SegmentEditor::startNewSegment() {
    const Study* study = window_->study().get();
    const QString name = nameEdit->text().trimmed();
    if (!study) {
        say("Open a study first: segments are made on its grid.", true);
        return;
    }
    try {
        checkSegmentName(name.toStdString());
    } catch (const std::exception& e) {
        say(dockText(e.what()), true);
        return;
    }
    for (const LabelMap* map : {study->labels ? &*study->labels : nullptr,
                                study->labelsAsStored ? &*study->labelsAsStored : nullptr}) {
        if (!map)
            continue;
        try {
            findSegment(*map, name.toStdString());
        } catch (const InputError&) {
            continue;  // not taken
        }
        say(QString("The study has a segment named \"%1\" already: choose another name, or "
                    "choose it above to edit it if it was made here.")
                .arg(name),
            true);
        return;
    }
    clearPreview();
    pendingName_ = name;
    pendingMask_ = seg::BitMask(study->volume.grid);
    value_ = 0;
    clearSeeds();
    fillSegmentBox();
    fillLogicalBox();
    showOverlay();
    showSegmentInfo();
    say(QString("New segment \"%1\": its first edit makes it.").arg(name));
}

void SegmentEditor::chooseSegment(int value) {
    const Study* study = window_->study().get();
    clearPreview();
    if (value > 0 && study) {
        value_ = value;
        pendingName_.reset();
        pendingMask_ = seg::BitMask();
        maskOf(value);
    } else if (value < 0) {
        value_ = 0;
    }
    clearSeeds();
    fillLogicalBox();
    showOverlay();
    showSegmentInfo();
}

seg::BitMask& SegmentEditor::maskOf(int value) {
    auto it = masks_.find(value);
    if (it == masks_.end())
        it = masks_.emplace(value, studySegmentMask(*window_->study(), value)).first;
    return it->second;
}

seg::BitMask& SegmentEditor::target() {
    if (value_ > 0)
        return maskOf(value_);
    const Study* study = window_->study().get();
    if (study && pendingMask_.dims() != study->volume.grid.dims)
        pendingMask_ = seg::BitMask(study->volume.grid);
    return pendingMask_;
}

const seg::BitMask& SegmentEditor::mask() const {
    if (value_ > 0)
        if (const auto it = masks_.find(value_); it != masks_.end())
            return it->second;
    return pendingMask_;
}

const seg::BitMask* SegmentEditor::shownMask() const {
    return preview_ ? &*preview_ : &mask();
}

// ---- Masking

seg::EditMask SegmentEditor::editMask() {
    const Study& study = *window_->study();
    seg::EditMask m;
    const auto mode = MaskMode(maskMode->currentIndex());
    if (mode != MaskMode::Everywhere) {
        const std::string names = maskSegments->text().trimmed().toStdString();
        if (names.empty())
            throw InputError(
                "masking: name the segments to edit inside or outside of (e.g. liver+spleen), "
                "or edit everywhere");
        if (!maskInside_) {
            seg::BitMask in = studySegmentMask(study, names);
            if (mode == MaskMode::Outside)
                seg::invert(in);
            maskInside_ = std::move(in);
        }
        m.inside = &*maskInside_;
    }
    if (maskRange->isChecked()) {
        if (maskLo->value() > maskHi->value())
            throw InputError("masking: the range's low end lies above its high end");
        m.volume = &study.volume;
        m.values = seg::ValueRange{maskLo->value(), maskHi->value()};
    }
    return m;
}

// ---- Steps

bool SegmentEditor::edit(const QString& what,
                         const std::function<seg::BitMask(const seg::BitMask&)>& make) {
    if (!window_->study()) {
        say("Open a study first.", true);
        return false;
    }
    if (!hasSegment()) {
        say("Choose a segment to edit, or name a new one and press New.", true);
        return false;
    }
    segments_->undoHistory()->settle();  // a view change still resting is a step before this one
    const Busy busy;
    try {
        const seg::EditMask editable = editMask();
        seg::BitMask& t = target();
        const seg::BitMask before = t;
        seg::BitMask after = before;
        seg::applyEdit(after, make(before), editable);
        if (after == before) {
            say(what + " changes nothing" +
                    (editable.everywhere() ? QString() : QString(" within the masking")),
                true);
            return false;
        }
        if (!after.any()) {
            say(what + " leaves no voxel: the segment stays as it was.", true);
            return false;
        }
        t = std::move(after);
        return record(what, before);
    } catch (const std::exception& e) {
        say(what + ": " + dockText(e.what()), true);
        return false;
    }
}

bool SegmentEditor::record(const QString& what, const seg::BitMask& before) {
    const seg::MaskDiff diff = seg::MaskDiff::between(before, target());
    if (diff.empty())
        return false;
    if (value_ == 0) {
        // The first edit makes the segment: a made segment of the study, in its own colour.
        int made = 0;
        const std::string name = pendingName_->toStdString();
        try {
            segments_->changeSegments(
                [&](Study& s) { made = addMadeSegment(s, name, pendingMask_); }, {});
        } catch (const std::exception& e) {
            pendingMask_ = before;
            say(dockText(e.what()), true);
            return false;
        }
        value_ = made;
        masks_[made] = std::exchange(pendingMask_, seg::BitMask());
        pendingName_.reset();
        fillSegmentBox();
        fillLogicalBox();
        say(QString("Segment \"%1\" made (label %2); tick it in the Segments dock or press "
                    "Show as focus.")
                .arg(QString::fromStdString(name))
                .arg(made));
    } else {
        try {
            commit({value_});
        } catch (const std::exception& e) {
            target() = before;
            say(what + ": " + dockText(e.what()), true);
            return false;
        }
        say({});
    }
    history_.record(seg::EditStep{what.toStdString(), {{value_, diff}}});
    segments_->undoHistory()->pushStep(
        what, [this] { undoStep(); }, [this] { redoStep(); });
    showOverlay();
    showSegmentInfo();
    emit edited();
    return true;
}

void SegmentEditor::commit(const std::vector<int>& values) {
    segments_->changeSegments(
        [&](Study& s) {
            for (int v : values)
                setMadeSegmentVoxels(s, v, maskOf(v));
        },
        values);
}

void SegmentEditor::undoStep() {
    QElapsedTimer timer;
    timer.start();
    clearPreview();
    const std::vector<int> changed =
        history_.undo([this](int id) -> seg::BitMask& { return maskOf(id); });
    if (changed.empty()) {
        say("That step is no longer kept (the oldest steps go when the undo history's memory "
            "is full).",
            true);
        return;
    }
    commit(changed);
    undoMs_ = double(timer.nsecsElapsed()) / 1e6;
    if (std::find(changed.begin(), changed.end(), value_) == changed.end())
        chooseSegment(changed.front());  // the segment the step changed, to be seen
    fillSegmentBox();
    showOverlay();
    showSegmentInfo();
    emit edited();
}

void SegmentEditor::redoStep() {
    QElapsedTimer timer;
    timer.start();
    clearPreview();
    const std::vector<int> changed =
        history_.redo([this](int id) -> seg::BitMask& { return maskOf(id); });
    if (changed.empty())
        return;
    commit(changed);
    undoMs_ = double(timer.nsecsElapsed()) / 1e6;
    if (std::find(changed.begin(), changed.end(), value_) == changed.end())
        chooseSegment(changed.front());
    fillSegmentBox();
    showOverlay();
    showSegmentInfo();
    emit edited();
}

// ---- Brush strokes

void SegmentEditor::beginStroke() {
    strokeBefore_.reset();
    if (!window_->study())
        return;
    if (!hasSegment()) {
        say("Choose a segment to paint, or name a new one and press New.", true);
        return;
    }
    segments_->undoHistory()->settle();
    try {
        strokeMask_ = editMask();
    } catch (const std::exception& e) {
        say(dockText(e.what()), true);
        return;
    }
    strokeBefore_ = target();
}

void SegmentEditor::dab(const seg::Brush& brush) {
    if (!strokeBefore_)
        return;
    seg::paintBrush(target(), brush, tool_ == Tool::Erase, *strokeMask_);
    window_->sliceDock()->refreshMaskOverlay();
}

void SegmentEditor::endStroke() {
    if (!strokeBefore_)
        return;
    const seg::BitMask before = *std::exchange(strokeBefore_, std::nullopt);
    strokeMask_.reset();
    const QString what = tool_ == Tool::Erase ? "Erase" : "Paint";
    if (target() == before) {
        say(what + " changed nothing" +
                (maskMode->currentIndex() != int(MaskMode::Everywhere) || maskRange->isChecked()
                     ? QString(" within the masking")
                     : QString()),
            true);
        return;
    }
    if (value_ == 0 && !target().any())
        return;
    record(what, before);
}

// ---- Previews: threshold and grow

std::optional<seg::ValueRange> SegmentEditor::thresholdRange() const {
    const double lo = thresholdLoBox->value(), hi = thresholdHiBox->value();
    if (lo > hi)
        return std::nullopt;
    return seg::ValueRange{lo, hi};
}

seg::ValueRange SegmentEditor::growRange() const {
    return {growLo->value(), growHi->value()};
}

void SegmentEditor::updatePreview() {
    const Study* study = window_->study().get();
    if (!study || !hasSegment() || (tool_ != Tool::Threshold && tool_ != Tool::Grow)) {
        clearPreview();
        return;
    }
    QElapsedTimer timer;
    timer.start();
    try {
        const seg::EditMask editable = editMask();
        seg::BitMask shown = target();
        if (tool_ == Tool::Threshold) {
            const std::optional<seg::ValueRange> range = thresholdRange();
            if (!range) {
                say("The threshold's low end lies above its high end.", true);
                return;
            }
            seg::thresholdInto(study->volume, *range, thresholdScratch_);
            seg::applyEdit(shown, thresholdScratch_, editable);
        } else {
            if (seedVoxels_.empty()) {
                clearPreview();
                return;
            }
            const seg::ValueRange range = growRange();
            seg::thresholdInto(study->volume, range, thresholdScratch_);
            seg::restrictToEditable(thresholdScratch_, editable);
            std::vector<std::array<int, 3>> in;
            for (const auto& v : seedVoxels_)
                if (thresholdScratch_.get(v[0], v[1], v[2]))
                    in.push_back(v);
            if (in.empty()) {
                say("No seed lies within the range and the masking: nothing grows.", true);
                preview_.reset();
                showOverlay();
                surface_->clear();
                return;
            }
            seg::unite(shown, seg::keepConnected(thresholdScratch_, in));
        }
        preview_ = std::move(shown);
    } catch (const std::exception& e) {
        say(dockText(e.what()), true);
        return;
    }
    showOverlay();  // the slice views redraw at once
    previewMs_ = double(timer.nsecsElapsed()) / 1e6;
    const QString name = value_ > 0 ? segmentBox->currentText() : pendingName_.value_or("");
    surface_->show(*preview_, segmentColor(), name);
    emit previewChanged();
}

void SegmentEditor::clearPreview() {
    if (!preview_ && !surface_->busy() && !window_->viewport()->showsPreviewSurface())
        return;
    preview_.reset();
    surface_->clear();
    showOverlay();
}

void SegmentEditor::addSeed(Vec3 lps) {
    const Study* study = window_->study().get();
    if (!study)
        return;
    if (!hasSegment()) {
        say("Choose a segment to grow into, or name a new one and press New.", true);
        return;
    }
    const std::optional<std::array<int, 3>> v = seg::voxelAt(study->volume.grid, lps);
    if (!v) {
        say("The seed at " + pointText(lps) + " lies outside the volume: not added.", true);
        return;
    }
    const int value = study->volume.at((*v)[0], (*v)[1], (*v)[2]);
    const seg::ValueRange range = growRange();
    if (!range.contains(value)) {
        say(QString("The seed at %1 lies at %2, outside the range %3 to %4: not added.")
                .arg(pointText(lps), valueText(value), valueText(range.lo), valueText(range.hi)),
            true);
        return;
    }
    try {
        const seg::EditMask editable = editMask();
        if ((editable.inside && !editable.inside->get((*v)[0], (*v)[1], (*v)[2])) ||
            (editable.values && !editable.values->contains(value))) {
            say("The seed at " + pointText(lps) + " lies outside the masking: not added.", true);
            return;
        }
    } catch (const std::exception& e) {
        say(dockText(e.what()), true);
        return;
    }
    seedPoints_.push_back(lps);
    seedVoxels_.push_back(*v);
    seedInfo->setText(
        QString("%1 seed%2").arg(seedVoxels_.size()).arg(seedVoxels_.size() == 1 ? "" : "s"));
    say(QString("Seed at %1 (%2)").arg(pointText(lps), valueText(value)));
    updatePreview();
}

void SegmentEditor::clearSeeds() {
    seedPoints_.clear();
    seedVoxels_.clear();
    if (seedInfo)
        seedInfo->setText("No seeds");
    if (tool_ == Tool::Grow)
        clearPreview();
    window_->sliceDock()->refreshMaskOverlay();
}

// ---- The other tools

void SegmentEditor::keepIslandAt(Vec3 lps) {
    const Study* study = window_->study().get();
    if (!study || !hasSegment())
        return;
    const std::optional<std::array<int, 3>> v = seg::voxelAt(study->volume.grid, lps);
    if (!v || !mask().get((*v)[0], (*v)[1], (*v)[2])) {
        say("No island of the segment lies under the click (" + pointText(lps) + ").", true);
        return;
    }
    const std::array<int, 3> seed = *v;
    edit("Keep the island clicked",
         [seed](const seg::BitMask& m) { return seg::keepConnected(m, seed); });
}

void SegmentEditor::cut(const seg::ScissorsShape& shape) {
    const Study* study = window_->study().get();
    if (!study)
        return;
    const auto mode = ScissorsMode(scissorsMode->currentIndex());
    const Grid grid = study->volume.grid;
    edit("Scissors", [&](const seg::BitMask& m) {
        seg::BitMask region = seg::scissorsRegion(grid, shape);
        seg::BitMask out = m;
        switch (mode) {
            case ScissorsMode::EraseInside:
                seg::subtract(out, region);
                break;
            case ScissorsMode::EraseOutside:
                seg::intersect(out, region);
                break;
            case ScissorsMode::FillInside:
                seg::unite(out, region);
                break;
        }
        return out;
    });
}

void SegmentEditor::apply() {
    const Study* study = window_->study().get();
    if (!study)
        return;
    switch (tool_) {
        case Tool::Threshold: {
            const std::optional<seg::ValueRange> range = thresholdRange();
            if (!range) {
                say("The threshold's low end lies above its high end.", true);
                return;
            }
            const seg::ValueRange r = *range;
            const QString what = QString("Threshold %1 to %2")
                                     .arg(thresholdLoBox->value())
                                     .arg(thresholdHiBox->value());
            if (edit(what, [&](const seg::BitMask&) { return seg::threshold(study->volume, r); }))
                updatePreview();  // the preview goes on from the segment made
            break;
        }
        case Tool::Grow: {
            if (seedVoxels_.empty()) {
                say("Click a seed in a slice or on a 3D surface first.", true);
                return;
            }
            const seg::ValueRange range = growRange();
            const std::vector<std::array<int, 3>> seeds = seedVoxels_;
            const bool done = edit("Grow from seeds", [&](const seg::BitMask& m) {
                seg::BitMask region = seg::threshold(study->volume, range);
                seg::restrictToEditable(region, editMask());
                std::vector<std::array<int, 3>> in;
                for (const auto& v : seeds)
                    if (region.get(v[0], v[1], v[2]))
                        in.push_back(v);
                if (in.empty())
                    throw InputError("no seed lies within the range and the masking");
                seg::BitMask out = m;
                seg::unite(out, seg::keepConnected(region, in));
                return out;
            });
            if (done) {
                clearSeeds();
                clearPreview();
            }
            break;
        }
        case Tool::Islands:
            if (islandMode->currentIndex() == int(IslandMode::Largest)) {
                edit("Keep the largest island",
                     [](const seg::BitMask& m) { return seg::keepLargestIsland(m); });
            } else if (islandMode->currentIndex() == int(IslandMode::Small)) {
                const double ml = islandMinMl->value();
                edit(QString("Remove islands under %1 mL").arg(ml),
                     [ml](const seg::BitMask& m) { return seg::removeSmallIslands(m, ml); });
            }
            break;
        case Tool::Logical: {
            const int other = logicalSegment->currentData().toInt();
            if (other <= 0) {
                say("The study has no other segment to combine with.", true);
                return;
            }
            const int op = logicalOperation->currentIndex();
            const QString what = QString("%1 %2").arg(logicalOperation->currentText(),
                                                      logicalSegment->currentText());
            edit(what, [&](const seg::BitMask& m) {
                const seg::BitMask b = studySegmentMask(*study, other);
                seg::BitMask out = m;
                if (op == 0)
                    seg::unite(out, b);
                else if (op == 1)
                    seg::subtract(out, b);
                else
                    seg::intersect(out, b);
                return out;
            });
            break;
        }
        case Tool::Margin: {
            const double mm = marginMm->value();
            if (mm == 0) {
                say("A margin of 0 mm changes nothing: give one to grow (or a negative one to "
                    "shrink).",
                    true);
                return;
            }
            edit(QString("Margin %1 mm").arg(mm),
                 [mm](const seg::BitMask& m) { return seg::margin(m, mm); });
            break;
        }
        case Tool::Hollow: {
            const double mm = hollowMm->value();
            const auto side = seg::ShellSide(hollowSide->currentIndex());
            edit(QString("Hollow %1 mm").arg(mm),
                 [mm, side](const seg::BitMask& m) { return seg::hollow(m, mm, side); });
            break;
        }
        case Tool::Smooth: {
            const double mm = smoothMm->value();
            const auto kind = seg::Smoothing(smoothKind->currentIndex());
            edit(QString("Smooth (%1) %2 mm")
                     .arg(smoothKind->currentText().section(' ', 0, 0))
                     .arg(mm),
                 [mm, kind](const seg::BitMask& m) { return seg::smooth(m, kind, mm); });
            break;
        }
        case Tool::FillHoles:
            edit("Fill holes", [](const seg::BitMask& m) { return seg::fillHoles(m); });
            break;
        default:
            break;
    }
}

}  // namespace clearview::app
