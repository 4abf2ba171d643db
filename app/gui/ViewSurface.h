// The 3D view's drawing surface: a native child window (a QOpenGLWindow in a window container)
// that is drawn and swapped on its own, so that a frame of the 3D view does not compose the whole
// main window again (docs/ARCHITECTURE.md, "The 3D view's window"). It holds the GL context; the
// widget that hosts it (app/gui/Viewport.h) draws through the hooks. Its mouse and wheel events go
// to that widget, which handles them as its own; the keyboard focus stays with the widgets.
#pragma once

#include <QOpenGLWindow>

#include <functional>

class QWidget;

namespace clearview::app {

class ViewSurface : public QOpenGLWindow {
    Q_OBJECT
  public:
    struct Hooks {
        std::function<void()> initialize;  // the context is new and current
        std::function<void()> paint;       // current, the window's framebuffer bound
        // No GL context could be made for the window: nothing will be drawn.
        std::function<void(const QString& message)> failed;
    };
    ViewSurface(QWidget& host, Hooks hooks);
    // Paints at the next turn of the event loop, as a widget's update() does; QWindow's own
    // update waits for the window system's next frame (a 5 ms timer without vsync), which a
    // drag's mouse events then delay further.
    void paintSoon();

  protected:
    void initializeGL() override;
    void paintGL() override;
    void exposeEvent(QExposeEvent* e) override;
    bool event(QEvent* e) override;

  private:
    QWidget& host_;
    Hooks hooks_;
    bool failed_ = false;
    bool paintPosted_ = false;
};

}  // namespace clearview::app
