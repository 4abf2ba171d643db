// The Segment Editor's mouse in the slice views and the 3D view (app/gui/SegmentEditor.h): with
// Paint or Erase a left drag is one stroke of brush dabs (a disc in the slice's plane, or a
// sphere; a sphere on the nearest surface in 3D), dabs filled in between the mouse's positions so
// that a fast drag leaves no gaps; with Grow a click puts a seed; with Islands (keep the clicked
// one) a click keeps that island; with Scissors a left drag draws a shape, cut along the view on
// release (the slice's normal; the 3D camera's rays from the eye). Ctrl+left still orbits the 3D
// view and Shift+left still pans a slice. The brush's outline and the shape being drawn are drawn
// over the views.
#pragma once

#include <QPointF>

#include <optional>
#include <vector>

#include "app/gui/SliceView.h"
#include "app/gui/Viewport.h"

namespace clearview::app {

class SegmentEditor;

class SegmentEditorInput : public SliceInput, public ViewportInput {
  public:
    explicit SegmentEditorInput(SegmentEditor& editor) : editor_(editor) {}

    bool slicePress(SliceView& view, QPointF pos) override;
    bool sliceMove(SliceView& view, QPointF pos, bool held) override;
    bool sliceRelease(SliceView& view, QPointF pos) override;
    void slicePaint(const SliceView& view, QPainter& painter) const override;
    void sliceLeave(SliceView& view) override;

    bool viewPress(Viewport& view, QPoint pos, Qt::KeyboardModifiers modifiers) override;
    bool viewMove(Viewport& view, QPoint pos, bool held) override;
    bool viewRelease(Viewport& view, QPoint pos) override;
    void viewPaint(const Viewport& view, QPainter& painter) const override;

    // A shape being drawn is dropped (the tool changed).
    void reset();

  private:
    // Where a drag started: a slice view or the 3D view.
    enum class Drag { None, SliceStroke, ViewStroke, SliceShape, ViewShape, ViewClick };
    void dabAlong(Vec3 from, Vec3 to, const std::optional<Vec3>& discNormal);
    void finishShape(bool inSlice);

    SegmentEditor& editor_;
    Drag drag_ = Drag::None;
    const SliceView* dragView_ = nullptr;
    std::optional<Vec3> lastDab_;
    std::vector<QPointF> shape_;        // the shape's points (widget pixels)
    std::vector<Vec3> shapeLps_;        // on the slice's plane, or the 3D rays' plane 1 mm ahead
    std::optional<ViewRay> shapeEye_;   // the 3D view's eye for the shape
    Vec3 shapeNormal_;                  // a slice's normal for the shape
    const SliceView* hover_ = nullptr;  // the slice view the cursor is in
    QPointF hoverAt_;
};

}  // namespace clearview::app
