// The main window's slice views (SliceDock holds them, their tools and their measurements): the
// View menu's Layout (the layouts and their keys), Slice Tools, Reset Slice Zoom and Pan and the
// oblique view's Follow 3D; the Measurements dock (the slice dock's list, its Export CSV asking
// where); and what is written of them: File > Export Slice View (the view as PNG with its
// measurements drawn, their CSV beside it) and the measurements as CSV. It owns the Measurements
// dock. Nothing is written over what the window protects (WindowContext::protectedInputs).
#pragma once

#include <QObject>
#include <QString>

class QDockWidget;
class QMenu;

namespace clearview::app {

class SliceView;
class WindowContext;

class SliceViewsController : public QObject {
    Q_OBJECT
  public:
    explicit SliceViewsController(WindowContext& window);

    // View > Layout, View > Slice Tools, Reset Slice Zoom and Pan and the oblique view's Follow
    // 3D, added to `view` in that order.
    void addViewActions(QMenu* view);
    // The Measurements dock, on the window's left (SegmentsController puts the segment list
    // above it).
    void buildMeasurementDock();
    QDockWidget* measurementDock() const { return measurementDock_; }

    // File > Export Slice View...: where, then exportSliceView of the current view.
    void exportSliceViewDialog();
    // As MainWindow's functions of the same names (MainWindow.h says what each does).
    bool exportSliceView(const QString& path, SliceView* view);
    bool exportMeasurements(const QString& path);

  private:
    WindowContext& window_;
    QDockWidget* measurementDock_ = nullptr;
};

}  // namespace clearview::app
