// Edit > Undo and Redo of view and layer changes: the camera, the hotspot (while pinned), the
// layers (added, removed, edited), the segments' colours and opacities, the slices' window/level.
// Each step is a snapshot of that state (a few kB: settings, not data); a burst of changes (a
// drag, a spin box held down) becomes one step once the state has rested kSettleMs. A new study
// starts a new history. Steps made elsewhere join the same history in the order they were made:
// the Segment Editor's strokes (app/gui/SegmentEditor.h), which keep their voxels themselves.
#pragma once

#include <QObject>
#include <QTimer>
#include <QUndoStack>

#include <functional>
#include <vector>

#include "core/LabelMap.h"
#include "render/ViewSettings.h"

namespace clearview::app {

struct ViewState {
    render::ViewSettings view;
    std::vector<Segment> segments;  // names, colours, opacities
    double sliceWindow = 400, sliceLevel = 40;
    bool hotspotPinned = false;
    bool operator==(const ViewState&) const = default;
};

class UndoHistory : public QObject {
    Q_OBJECT
  public:
    static constexpr int kSettleMs = 400;
    using Capture = std::function<ViewState()>;
    using Restore = std::function<void(const ViewState&)>;
    UndoHistory(Capture capture, Restore restore, QObject* parent = nullptr);

    // Forgets every step; the state now is where the history starts.
    void reset();
    // Something may have changed: a step is recorded once the state rests.
    void noteChange();
    // Records the state now as a step if it differs from the last one (a pending change first).
    void settle();
    void undo();
    void redo();
    // A step made elsewhere, already done: `undo` and `redo` revert and repeat it. Call settle()
    // before making the change, so that a view change still resting is a step of its own before
    // it; what the step changes in the captured state (the segment list) is part of it, no view
    // step.
    void pushStep(const QString& text, std::function<void()> undo, std::function<void()> redo);
    bool canUndo() const { return stack_.canUndo(); }
    bool canRedo() const { return stack_.canRedo(); }
    QUndoStack* stack() { return &stack_; }
    // Whether two states differ in what the history keeps (the hotspot only while pinned: one
    // that follows the mouse is no step).
    static bool differs(const ViewState& a, const ViewState& b);

  signals:
    void changed();  // a step was recorded, undone or redone

  private:
    class Step;
    class OtherStep;
    void apply(const ViewState& s);
    void run(const std::function<void()>& change);

    Capture capture_;
    Restore restore_;
    QUndoStack stack_;
    QTimer timer_;
    ViewState last_;
    bool restoring_ = false;
};

}  // namespace clearview::app
