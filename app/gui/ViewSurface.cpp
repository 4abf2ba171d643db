#include "app/gui/ViewSurface.h"

#include <QCoreApplication>
#include <QMouseEvent>
#include <QWheelEvent>
#include <QWidget>

namespace clearview::app {

ViewSurface::ViewSurface(QWidget& host, Hooks hooks) : host_(host), hooks_(std::move(hooks)) {
    // A click gives the focus to the host (event() below), never to this window: the main
    // window's shortcuts and the panels' keyboard keep working as with any other widget.
    setFlag(Qt::WindowDoesNotAcceptFocus);
}

void ViewSurface::paintSoon() {
    if (!isExposed()) {
        update();  // painted when it is shown
    } else if (!paintPosted_) {
        paintPosted_ = true;
        // At the widgets' own priority for repaints: layouts and the other posted events of
        // this turn go first, as they do before a widget's paint.
        QCoreApplication::postEvent(this, new QEvent(QEvent::UpdateRequest), Qt::LowEventPriority);
    }
}

void ViewSurface::initializeGL() {
    hooks_.initialize();
}

void ViewSurface::paintGL() {
    hooks_.paint();
}

void ViewSurface::exposeEvent(QExposeEvent* e) {
    QOpenGLWindow::exposeEvent(e);  // makes the context and paints where it can
    if (!failed_ && isExposed() && !isValid()) {
        failed_ = true;
        hooks_.failed(QStringLiteral("no OpenGL context could be made for the 3D view"));
    }
}

bool ViewSurface::event(QEvent* e) {
    // The window fills its host from the host's origin: a position here is the same position
    // there.
    switch (e->type()) {
        case QEvent::UpdateRequest:  // ours or the window system's: paints what is marked
            paintPosted_ = false;
            return QOpenGLWindow::event(e);
        case QEvent::MouseButtonPress:
        case QEvent::MouseButtonRelease:
        case QEvent::MouseButtonDblClick:
        case QEvent::MouseMove: {
            const auto* m = static_cast<QMouseEvent*>(e);
            if (e->type() == QEvent::MouseButtonPress && (host_.focusPolicy() & Qt::ClickFocus))
                host_.setFocus(Qt::MouseFocusReason);
            QMouseEvent copy(m->type(), m->position(), m->globalPosition(), m->button(),
                             m->buttons(), m->modifiers(), m->pointingDevice());
            QCoreApplication::sendEvent(&host_, &copy);
            return true;
        }
        case QEvent::Wheel: {
            const auto* w = static_cast<QWheelEvent*>(e);
            QWheelEvent copy(w->position(), w->globalPosition(), w->pixelDelta(), w->angleDelta(),
                             w->buttons(), w->modifiers(), w->phase(), w->inverted(), w->source(),
                             w->pointingDevice());
            QCoreApplication::sendEvent(&host_, &copy);
            return true;
        }
        default:
            return QOpenGLWindow::event(e);
    }
}

}  // namespace clearview::app
