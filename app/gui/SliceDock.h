// The reading area, the window's centre: the 3D view and the axial, coronal, sagittal and oblique
// slice views through the 3D focus point in one of the layouts (the 3D view over the three
// slices; the four slices two by two; the three slices in a row; the 3D view alone; one slice
// alone), each view resizable by its splitters.
// Above them: the window/level shared by the slices (a preset list, or right-drag in any of
// them), the label overlay's opacity and outline mode, the thick slab (thickness and mode), and
// the measuring tools, cine (play through the slices). The measurements (MeasurementStore) are
// listed by measurementList().
#pragma once

#include <QWidget>

#include <memory>
#include <optional>
#include <vector>

#include "app/common/Session.h"
#include "app/common/Study.h"
#include "app/gui/SliceView.h"
#include "render/ViewSettings.h"

class QAction;
class QActionGroup;
class QSplitter;
class QTableWidget;
class QTimer;

namespace clearview::app {

class MeasurementStore;

class SliceDock : public QWidget {
    Q_OBJECT
  public:
    // threeD: the 3D view, placed in the layouts that show it (never moved out of its splitter).
    explicit SliceDock(QWidget* threeD, QWidget* parent = nullptr);

    // Measurements stay when the same series is shown again; another study starts without them
    // (unless a session's state is pending: setPendingState).
    void setStudy(const std::shared_ptr<const Study>& study);
    // Every view's label overlay in the segment list's colours and opacities.
    void setSegmentStyles(const std::vector<Segment>& segments);
    // The same study with other segments (the Segment Editor's): planes, tools, measurements stay.
    void setStudySegments(const std::shared_ptr<const Study>& study);
    // The Segment Editor's input and mask in every view (SliceView::setInput, setMaskOverlay).
    void setSliceInput(SliceInput* input);
    void setMaskOverlay(const SliceMaskOverlay& overlay);
    void refreshMaskOverlay();
    // The planes pass through it (only a point that moved redraws them).
    void setFocusPoint(const Vec3& lps);
    // The oblique view's plane: across the 3D camera's direction of view (`grid` is the study's),
    // unless its handles made it free; the tool bar's "Follow 3D View" makes it follow again.
    void setCamera(const render::CameraSettings& camera);
    // Every view at this window/level, and the list above them showing it (a preset's name, or
    // "Custom W/L" for values no preset has, as a right-drag leaves them).
    void setWindowLevel(double window, double level);
    // The i-th preset of windowLevelPresets(), as the list above the views chooses it.
    void choosePreset(int i);
    double window() const;
    double level() const;

    // single: the view of the Single layout.
    void setSliceLayout(SliceLayout layout, SliceOrientation single = SliceOrientation::Axial);
    SliceLayout sliceLayout() const { return layout_; }
    SliceOrientation singleView() const { return single_; }
    void setOverlay(double opacity, bool outline);
    // Every view's thick slab (MIP, MinIP or mean; 0 mm: the slices alone), the controls above
    // them showing it.
    void setSlab(const Slab& slab);
    const Slab& slab() const { return slab_; }
    void setTool(SliceTool tool);
    void resetZoomPan();
    // Cine: the current view (currentView()) plays through its slices at fps frames a second
    // (1 to 30), from the last back to the first, until stopped; the controls above the views
    // show it.
    void setCine(bool on);
    bool cineRunning() const;
    void setCineFps(double fps);
    double cineFps() const { return cineFps_; }

    // The layout, overlay and measurements as a session keeps them, and back.
    SliceViewState state() const;
    void setState(const SliceViewState& s);
    // Applied with the next study shown (a session being opened); dropped if that fails.
    void setPendingState(const SliceViewState& s) { pending_ = s; }
    void dropPendingState() { pending_.reset(); }

    // Axial, coronal, sagittal, oblique.
    const std::vector<SliceView*>& views() const { return views_; }
    SliceView* view(SliceOrientation o) const { return views_[std::size_t(o)]; }
    // The slice view clicked or hovered last (the one File > Export Slice View writes).
    SliceView* currentView() const { return current_; }
    MeasurementStore* measurements() const { return store_; }
    // The list of measurements with their figures, Delete and Export buttons (for a dock).
    QWidget* measurementList() const { return list_; }
    // The tools as actions (View > Slice Tools and the buttons above the views).
    const std::vector<QAction*>& toolActions() const { return toolActions_; }

  signals:
    // A click in a slice: the 3D focus point goes there.
    void focusPicked(const clearview::Vec3& lps);
    void cursorText(const QString& text);  // the readout under the cursor in a slice view
    void exportMeasurementsRequested();    // the list's Export button

  private:
    void showInBox(double window, double level);
    void applySizes();
    void fillList();

    QWidget* threeD_;
    std::vector<SliceView*> views_;
    SliceView* current_ = nullptr;
    QSplitter* outer_ = nullptr;
    QSplitter* top_ = nullptr;
    QSplitter* bottom_ = nullptr;
    SliceLayout layout_ = SliceLayout::ThreeDAndSlices;
    SliceOrientation single_ = SliceOrientation::Axial;
    double overlayOpacity_ = 0.4;
    bool overlayOutline_ = false;
    Slab slab_;
    QTimer* cine_ = nullptr;
    double cineFps_ = 8;
    MeasurementStore* store_ = nullptr;
    QTableWidget* table_ = nullptr;
    QWidget* list_ = nullptr;
    std::vector<QAction*> toolActions_;
    std::shared_ptr<const Study> study_;
    std::optional<SliceViewState> pending_;
    std::optional<Vec3> shownAt_;
    std::optional<render::CameraSettings> camera_;
    // The splitter sizes of a session (savedSizes_'s sizes), until the layout has taken them.
    bool restoredSizes_ = false;
    SliceViewState savedSizes_;
};

}  // namespace clearview::app
