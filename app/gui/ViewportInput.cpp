// The viewport's mouse: a click pins or releases the hotspot (or, with the ruler on, puts one of
// its ends; with a Segment Editor tool on, the left button is the tool's: ViewportInput); a drag
// orbits or pans; the wheel zooms, Ctrl+wheel changes the focus radius
// (app/gui/CameraControl.h); a move without buttons moves the hotspot and the cursor readout.
#include <QMouseEvent>
#include <QWheelEvent>

#include "app/gui/CameraControl.h"
#include "app/gui/Viewport.h"
#include "render/Camera.h"

namespace clearview::app {

void Viewport::mousePressEvent(QMouseEvent* e) {
    if (e->button() == Qt::LeftButton && editInput_ &&
        editInput_->viewPress(*this, e->position().toPoint(), e->modifiers()))
        return;  // a Segment Editor tool's stroke, seed or cut
    if (e->button() == Qt::LeftButton || e->button() == Qt::MiddleButton) {
        dragStart_ = e->position().toPoint();
        pressAt_ = dragStart_;
        dragCamera_ = settings_.camera;
    }
}

void Viewport::mouseReleaseEvent(QMouseEvent* e) {
    if (e->button() == Qt::MiddleButton) {  // the end of a pan
        if (moving_)
            settle_.start(0);
        pressAt_.reset();
        dragStart_.reset();
        return;
    }
    if (e->button() != Qt::LeftButton)
        return;
    if (moving_)
        settle_.start(0);  // the full-resolution frame at once, not kSettleMs later
    if (editInput_ && editInput_->viewRelease(*this, e->position().toPoint())) {
        pressAt_.reset();
        dragStart_.reset();
        requestFrame();
        return;
    }
    // A click without a drag pins the hotspot there, or releases it (with the ruler on: puts an
    // end).
    if (pressAt_ && (e->position().toPoint() - *pressAt_).manhattanLength() < 3) {
        if (ruler_.on()) {
            addRulerPoint(e->position().toPoint());
        } else {
            if (!pinned_)
                moveHotspotTo(e->position().toPoint());
            pinned_ = !pinned_;
            requestFrame();
        }
    }
    pressAt_.reset();
    dragStart_.reset();
}

void Viewport::mouseMoveEvent(QMouseEvent* e) {
    const QPoint pos = e->position().toPoint();
    if (editInput_ && editInput_->viewMove(*this, pos, e->buttons() & Qt::LeftButton)) {
        requestFrame();
        return;
    }
    if (dragStart_ && (e->buttons() & (Qt::LeftButton | Qt::MiddleButton)) &&
        (pos - *dragStart_).manhattanLength() >= 3) {
        const QPoint d = pos - *dragStart_;
        render::ViewSettings s = settings_;
        s.camera = dragCamera_;
        if ((e->buttons() & Qt::MiddleButton) || (e->modifiers() & Qt::ShiftModifier)) {
            // Pan: the image follows the mouse at the depth of the orbit centre.
            if (renderer_ && renderer_->hasVolume()) {
                const render::CameraFrame cam =
                    render::makeCamera(dragCamera_, renderer_->grid(), width(), height());
                s.camera = panned(dragCamera_, d, cam.mmPerPixelAt(cam.target, height()));
            }
        } else {
            s.camera = orbited(dragCamera_, d);
        }
        moving_ = true;
        settle_.start(kSettleMs);
        setSettings(s);
        return;
    }
    if (dragStart_)
        return;  // a press that has not moved far enough to rotate
    if (!pinned_)
        moveHotspotTo(pos);
    reportCursor(pos);
}

void Viewport::wheelEvent(QWheelEvent* e) {
    const double steps = e->angleDelta().y() / 120.0;
    render::ViewSettings s = settings_;
    if (e->modifiers() & Qt::ControlModifier) {
        s.radiusMm = wheelRadiusMm(s.radiusMm, steps);
    } else {
        s.camera.zoom = wheelZoom(s.camera.zoom, steps);
        moving_ = true;
        settle_.start(kSettleMs);
    }
    setSettings(s);
}

}  // namespace clearview::app
