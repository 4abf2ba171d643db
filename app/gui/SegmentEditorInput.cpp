#include "app/gui/SegmentEditorInput.h"

#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

#include "app/gui/SegmentEditor.h"

namespace clearview::app {

namespace {

using Tool = SegmentEditor::Tool;

bool isBrush(Tool t) {
    return t == Tool::Paint || t == Tool::Erase;
}

// A shape's points closer than this (widget pixels) add nothing.
constexpr double kShapeStepPx = 3;

}  // namespace

void SegmentEditorInput::reset() {
    drag_ = Drag::None;
    dragView_ = nullptr;
    lastDab_.reset();
    shape_.clear();
    shapeLps_.clear();
    shapeEye_.reset();
}

void SegmentEditorInput::dabAlong(Vec3 from, Vec3 to, const std::optional<Vec3>& discNormal) {
    // Dabs a third of the radius apart: a drag faster than the mouse's events leaves no gaps.
    const double r = editor_.brushRadiusMm();
    const double step = std::max(r / 3, 0.1);
    const int n = std::max(1, int(std::ceil(length(to - from) / step)));
    for (int i = 1; i <= n; ++i)
        editor_.dab(seg::Brush{from + (to - from) * (double(i) / n), r, discNormal});
}

// ---- Slice views

bool SegmentEditorInput::slicePress(SliceView& view, QPointF pos) {
    const Tool t = editor_.tool();
    const Vec3 lps = view.lpsAtMouse(pos);
    if (isBrush(t)) {
        drag_ = Drag::SliceStroke;
        dragView_ = &view;
        editor_.beginStroke();
        const std::optional<Vec3> disc =
            editor_.sphereInSlices() ? std::nullopt : std::optional(view.plane().normal);
        editor_.dab(seg::Brush{lps, editor_.brushRadiusMm(), disc});
        lastDab_ = lps;
        return true;
    }
    if (t == Tool::Grow) {
        editor_.addSeed(lps);
        return true;
    }
    if (t == Tool::Islands && editor_.islandsByClick()) {
        editor_.keepIslandAt(lps);
        return true;
    }
    if (t == Tool::Scissors) {
        reset();
        drag_ = Drag::SliceShape;
        dragView_ = &view;
        shape_ = {pos};
        shapeLps_ = {lps};
        shapeNormal_ = view.plane().normal;
        return true;
    }
    return false;
}

void SegmentEditorInput::sliceLeave(SliceView& view) {
    if (hover_ == &view)
        hover_ = nullptr;
}

bool SegmentEditorInput::sliceMove(SliceView& view, QPointF pos, bool held) {
    hover_ = &view;
    hoverAt_ = pos;
    if (!held || dragView_ != &view)
        return false;
    const Vec3 lps = view.lpsAtMouse(pos);
    if (drag_ == Drag::SliceStroke) {
        const std::optional<Vec3> disc =
            editor_.sphereInSlices() ? std::nullopt : std::optional(view.plane().normal);
        dabAlong(lastDab_.value_or(lps), lps, disc);
        lastDab_ = lps;
        return true;
    }
    if (drag_ == Drag::SliceShape) {
        const QPointF d = pos - shape_.back();
        if (std::hypot(d.x(), d.y()) >= kShapeStepPx) {
            shape_.push_back(pos);
            shapeLps_.push_back(lps);
        }
        return true;
    }
    return false;
}

bool SegmentEditorInput::sliceRelease(SliceView& view, QPointF pos) {
    if (dragView_ != &view)
        return false;
    if (drag_ == Drag::SliceStroke) {
        sliceMove(view, pos, true);
        reset();
        editor_.endStroke();
        return true;
    }
    if (drag_ == Drag::SliceShape) {
        sliceMove(view, pos, true);
        finishShape(true);
        return true;
    }
    return false;
}

void SegmentEditorInput::slicePaint(const SliceView& view, QPainter& painter) const {
    painter.save();
    if (isBrush(editor_.tool()) && hover_ == &view) {
        // The brush's outline at the cursor: its radius on this plane.
        const double px = editor_.brushRadiusMm() / view.plane().mmPerPixel;
        painter.setPen(QPen(
            editor_.tool() == Tool::Erase ? QColor(255, 120, 120) : QColor(255, 255, 140), 1.2));
        painter.setBrush(Qt::NoBrush);
        painter.drawEllipse(hoverAt_, px, px);
    }
    if (drag_ == Drag::SliceShape && dragView_ == &view && shape_.size() > 1) {
        painter.setPen(QPen(QColor(255, 200, 0), 1.5, Qt::DashLine));
        painter.drawPolygon(QPolygonF(QList<QPointF>(shape_.begin(), shape_.end())));
    }
    if (editor_.tool() == Tool::Grow) {
        painter.setPen(QPen(QColor(0, 255, 120), 2));
        for (const Vec3& s : editor_.seeds()) {
            const SlicePlane p = view.plane();
            if (std::abs(dot(s - p.centre, p.normal)) > p.mmPerPixel * 2 + 1.5)
                continue;  // on another slice
            const auto c = p.pixelOf(s);
            const QPointF at(c[0] + 0.5, c[1] + 0.5);
            painter.drawLine(at - QPointF(5, 0), at + QPointF(5, 0));
            painter.drawLine(at - QPointF(0, 5), at + QPointF(0, 5));
        }
    }
    painter.restore();
}

// ---- The 3D view

bool SegmentEditorInput::viewPress(Viewport& view, QPoint pos, Qt::KeyboardModifiers modifiers) {
    if (modifiers & (Qt::ControlModifier | Qt::ShiftModifier))
        return false;  // orbit and pan as ever
    const Tool t = editor_.tool();
    if (isBrush(t)) {
        drag_ = Drag::ViewStroke;
        editor_.beginStroke();
        if (const std::optional<Vec3> hit = view.surfaceAt(pos)) {
            editor_.dab(seg::Brush{*hit, editor_.brushRadiusMm(), std::nullopt});
            lastDab_ = hit;
        }
        return true;
    }
    if (t == Tool::Grow || (t == Tool::Islands && editor_.islandsByClick())) {
        drag_ = Drag::ViewClick;
        // A point on the nearest surface; off every surface, nothing.
        if (const std::optional<Vec3> hit = view.surfaceAt(pos)) {
            if (t == Tool::Grow)
                editor_.addSeed(*hit);
            else
                editor_.keepIslandAt(*hit);
        }
        return true;
    }
    if (t == Tool::Scissors) {
        const std::optional<ViewRay> ray = view.viewRay(pos);
        if (!ray)
            return true;
        reset();
        drag_ = Drag::ViewShape;
        shapeEye_ = ray;
        shape_ = {QPointF(pos)};
        // Each point on the plane 1 mm in front of the eye (SegmentEditing.h, ScissorsShape).
        shapeLps_ = {ray->eye + ray->direction / dot(ray->direction, ray->forward)};
        return true;
    }
    return false;
}

bool SegmentEditorInput::viewMove(Viewport& view, QPoint pos, bool held) {
    hover_ = nullptr;
    if (!held)
        return false;
    if (drag_ == Drag::ViewStroke) {
        // The surfaces do not change during a stroke: the sphere follows the nearest one.
        if (const std::optional<Vec3> hit = view.surfaceAt(pos)) {
            if (lastDab_ && length(*hit - *lastDab_) < 4 * editor_.brushRadiusMm())
                dabAlong(*lastDab_, *hit, std::nullopt);
            else  // onto another surface: no trail through the space between
                editor_.dab(seg::Brush{*hit, editor_.brushRadiusMm(), std::nullopt});
            lastDab_ = hit;
        }
        return true;
    }
    if (drag_ == Drag::ViewShape) {
        const QPointF d = QPointF(pos) - shape_.back();
        if (std::hypot(d.x(), d.y()) >= kShapeStepPx) {
            if (const std::optional<ViewRay> ray = view.viewRay(pos)) {
                shape_.emplace_back(pos);
                shapeLps_.push_back(ray->eye + ray->direction / dot(ray->direction, ray->forward));
            }
        }
        return true;
    }
    return false;
}

bool SegmentEditorInput::viewRelease(Viewport& view, QPoint pos) {
    if (drag_ == Drag::ViewStroke) {
        viewMove(view, pos, true);
        reset();
        editor_.endStroke();
        return true;
    }
    if (drag_ == Drag::ViewShape) {
        viewMove(view, pos, true);
        finishShape(false);
        return true;
    }
    // A click of Grow or Islands was taken on the press.
    const bool taken = drag_ == Drag::ViewClick;
    reset();
    return taken;
}

void SegmentEditorInput::viewPaint(const Viewport&, QPainter& painter) const {
    if (drag_ != Drag::ViewShape || shape_.size() < 2)
        return;
    painter.save();
    painter.setRenderHint(QPainter::Antialiasing);
    painter.setPen(QPen(QColor(255, 200, 0), 1.5, Qt::DashLine));
    painter.drawPolygon(QPolygonF(QList<QPointF>(shape_.begin(), shape_.end())));
    painter.restore();
}

void SegmentEditorInput::finishShape(bool inSlice) {
    seg::ScissorsShape shape;
    shape.polygonLps = shapeLps_;
    if (inSlice)
        shape.direction = shapeNormal_;
    else if (shapeEye_)
        shape.eye = shapeEye_->eye;
    const bool enough = shape_.size() >= 3;
    reset();
    if (enough)
        editor_.cut(shape);
}

}  // namespace clearview::app
