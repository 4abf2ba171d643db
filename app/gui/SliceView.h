// One 2D slice view (axial, coronal, sagittal, or oblique across the 3D view) through the 3D
// focus point: the CT in a window and level (thin, or a thick slab's MIP, MinIP or mean), the
// label map as an overlay (translucent, or only the segments' borders), a crosshair at the focus
// point, the orientation letters at the edges, the slice number, slab and zoom in a corner, the
// readout under the cursor (HU of the voxel there, LPS mm, voxel index) in another, and the
// measurements drawn on this plane with their figures.
//
// Mouse, as Slicer and Horos users expect it: left click sets the focus point (or places a
// measurement's points when a measuring tool is on; dragging a measurement or its handles moves
// them); wheel or Up/Down, Page Up/Page Down: the next slice; Ctrl+wheel: zoom about the cursor;
// middle drag or Shift+left drag: pan; right drag: window (horizontal) and level (vertical);
// double click: zoom and pan reset (or a polygon closed); Delete: the selected measurement.
// The oblique view has four round handles on its crosshair: dragging one along its line tilts the
// plane about the in-plane axis across that line (kTiltDegPerPx), Shift+drag turns the plane
// within itself; the plane is then free ("Oblique (free)") and no longer faces the 3D view until
// followCamera() (a double click on a handle).
#pragma once

#include <QFont>
#include <QImage>
#include <QWidget>

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "app/common/Measurement.h"
#include "app/common/SlicePlane.h"
#include "app/common/Study.h"
#include "segmentation/BitMask.h"

class QPainter;

namespace clearview::app {

class MeasurementStore;
class SliceView;

// An editing tool's hold on the left button and its drawing over the slice (the Segment Editor's
// brush, seeds and scissors: app/gui/SegmentEditorInput.h). While one is set it sees the left
// button first (Shift+left still pans); returning false leaves the event to the view.
class SliceInput {
  public:
    virtual ~SliceInput() = default;
    virtual bool slicePress(SliceView& view, QPointF pos) = 0;
    // `held`: the left button is down.
    virtual bool sliceMove(SliceView& view, QPointF pos, bool held) = 0;
    virtual bool sliceRelease(SliceView& view, QPointF pos) = 0;
    virtual void slicePaint(const SliceView& view, QPainter& painter) const = 0;
    virtual void sliceLeave(SliceView& view) = 0;  // the cursor left the view
};

// A mask drawn over the slice in place of one segment's label colours: the segment being edited,
// or what a tool would make of it (a preview).
struct SliceMaskOverlay {
    const seg::BitMask* mask = nullptr;  // on the volume's grid; the caller keeps it alive
    std::array<uint8_t, 3> color{255, 255, 0};
    int replacesLabel = 0;  // that label's own colours are not drawn (0: none)
};

// What a left click does in a slice view.
enum class SliceTool { Navigate, Length, Angle, Ellipse, Polygon };

// What lies under a point of a slice view.
struct SliceReadout {
    bool inside = false;                // within the volume
    Vec3 lps;                           // LPS mm of the point on the plane
    std::array<int, 3> voxel{0, 0, 0};  // the voxel whose centre is nearest (i, j, k from 0)
    int hu = 0;                         // that voxel's own value (HU for CT), not the display's
    bool noData = false;                // in a stretch of the series without slices (core/NoData.h)
    SliceIndex slice;                   // the slice shown (axis -1: oblique)
};

class SliceView : public QWidget {
    Q_OBJECT
  public:
    SliceView(SliceOrientation orientation, QWidget* parent = nullptr);

    void setStudy(std::shared_ptr<const Study> study);
    // The label overlay's colours and opacities as the segment list has them now (a study's own
    // until then).
    void setSegmentStyles(const std::vector<Segment>& segments);
    void setFocusPoint(Vec3 lps);  // the plane passes through it; the crosshair marks it
    // The oblique view's plane: unit normal and screen axes (LPS), the 3D camera's. A free plane
    // keeps its own axes (it takes these again with followCamera()).
    void setObliqueAxes(Vec3 normal, Vec3 right, Vec3 down);
    // The oblique plane as the reader tilted it (none: facing the 3D view, as set above).
    void setFreeOblique(const std::optional<ObliqueAxes>& axes);
    const std::optional<ObliqueAxes>& freeOblique() const { return free_; }
    void followCamera() { setFreeOblique(std::nullopt); }
    // The oblique view's handles in widget pixels: left and right on the crosshair's horizontal
    // line, top and bottom on its vertical one, 0.3 of the view's shorter side from its centre.
    std::array<QPointF, 4> obliqueHandles() const;
    // Degrees a handle's drag along its line tilts the plane, per pixel.
    static constexpr double kTiltDegPerPx = 0.5;
    void setWindowLevel(double window, double level);
    // A thick slab about the plane (MIP, MinIP or mean; 0 mm: the plane alone), up to
    // kMaxSlabMm; the header says it ("MIP 20 mm").
    void setSlab(const Slab& slab);
    const Slab& slab() const { return slab_; }
    // The label overlay: the label colours' share (0 to 1); outline: only the segments' borders.
    void setOverlay(double opacity, bool outline);
    void setMeasurements(MeasurementStore* store);
    void setTool(SliceTool tool);
    SliceTool tool() const { return tool_; }
    // The Segment Editor's hooks: its input (null: none) and its mask over the slice.
    void setInput(SliceInput* input);
    void setMaskOverlay(const SliceMaskOverlay& overlay);
    // The overlay's mask changed in place: drawn again.
    void refreshMaskOverlay() { rebuild(); }
    // The same study with other segments (made or edited): the plane and the tools stay.
    void setStudySegments(std::shared_ptr<const Study> study);

    // Zoom (1: the volume fits the view) and pan (mm along the plane's right and down).
    void setZoomPan(double zoom, double panRightMm, double panDownMm);
    // Zoom times factor, the point under `pixel` (widget coordinates) staying where it is.
    void zoomAbout(QPointF pixel, double factor);
    void resetZoomPan() { setZoomPan(1, 0, 0); }
    double zoom() const { return zoom_; }
    double panRightMm() const { return panRightMm_; }
    double panDownMm() const { return panDownMm_; }

    SliceOrientation orientation() const { return orientation_; }
    double window() const { return window_; }
    double level() const { return level_; }
    // One slice on along the normal, from the last slice back to the first (cine); the 3D focus
    // point follows.
    void advanceSlice();
    // In widget pixels: what is shown, zoomed, panned and on the nearest slice.
    SlicePlane plane() const;
    // The point under a widget position (mouse coordinates, not pixel indices).
    Vec3 lpsAtMouse(QPointF pos) const;
    SliceReadout readoutAt(QPointF pos) const;
    // "HU 45  LPS -12.3, 40.1, 100.0 mm  voxel 250, 200, 12  slice 13/20".
    QString readoutText(const SliceReadout& r) const;
    const QImage& image() const { return image_; }  // the last slice drawn (for tests)
    // The header at the top left: "Axial  58/112  MIP 20 mm  W 400 L 40  2.00x".
    QString headerText() const;
    // Where the orientation letters, the header, the readout under the cursor and the no-data
    // note are painted now (widget pixels), as paintEvent places them; they never intersect.
    std::vector<QRectF> textRects() const;

  signals:
    void focusPicked(const clearview::Vec3& lps);
    void windowLevelChanged(double window, double level);
    void cursorText(const QString& text);  // the readout under the cursor, for the status bar
    void zoomPanChanged();
    void obliqueFreeChanged(bool free);  // the oblique plane became free, or faces the 3D view

  protected:
    void paintEvent(QPaintEvent*) override;
    void resizeEvent(QResizeEvent*) override;
    void showEvent(QShowEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void mouseDoubleClickEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;
    void keyPressEvent(QKeyEvent* e) override;
    void leaveEvent(QEvent*) override;

  private:
    // A measurement under construction, or one being moved.
    struct Edit {
        Measurement m;
        int index = -1;     // the stored one being moved; -1 for a new one
        int point = -1;     // its point being dragged; -1: the whole of it
        Vec3 grabbedAt;     // where a whole-measurement drag started (LPS)
        Measurement start;  // as it was when the drag started
    };

    // A text over the slice: its box (with the outline), lines, colour, font and alignment.
    struct SliceText {
        QRectF rect;
        QString text;
        QColor colour;
        QFont font;
        Qt::Alignment align;
    };
    static constexpr double kOutlinePx = 1.5;  // the dark outline round the overlay's glyphs
    std::vector<SliceText> overlayTexts() const;
    void drawOutlined(QPainter& painter, const SliceText& t) const;
    QStringList readoutLines() const;

    void rebuild();
    // The oblique plane fitted to w x h pixels: the free axes, else the 3D camera's.
    SlicePlane obliqueFitted(const Grid& grid, int w, int h) const;
    int obliqueHandleAt(QPointF pos) const;  // 0 to 3 (as obliqueHandles()), -1: none
    void drawObliqueHandles(QPainter& painter) const;
    double sliceTilt() const;  // how far off a voxel axis its slices are still numbered
    void stepSlices(int steps);
    void drawMeasurement(QPainter& painter, const SlicePlane& p, const Measurement& m,
                         bool selected) const;
    QPointF pixelOf(const SlicePlane& p, Vec3 lps) const;
    // The stored measurement (and point, -1 for its body) within a few pixels of pos on this
    // plane; nullopt when none.
    std::optional<std::pair<int, int>> hit(QPointF pos) const;
    Measurement newMeasurement(MeasurementKind kind, Vec3 at) const;
    void finishEdit();
    void dragEdit(Vec3 lps);

    SliceOrientation orientation_;
    std::shared_ptr<const Study> study_;
    std::vector<Segment> segments_;  // the overlay's colours and opacities
    Slab slab_;
    Vec3 focus_;
    bool hasFocus_ = false;
    Vec3 obliqueNormal_{0, 1, 0}, obliqueRight_{1, 0, 0}, obliqueDown_{0, 0, -1};
    std::optional<ObliqueAxes> free_;
    // A handle being dragged: which, where the press was and the focus point's pixel then, the
    // axes then, Shift held.
    struct Turning {
        int handle = 0;
        QPointF from, centre;
        ObliqueAxes start;
        bool inPlane = false;
    };
    std::optional<Turning> turning_;
    double window_ = 400, level_ = 40;
    double overlayOpacity_ = 0.4;
    bool overlayOutline_ = false;
    double zoom_ = 1, panRightMm_ = 0, panDownMm_ = 0;
    MeasurementStore* store_ = nullptr;
    SliceTool tool_ = SliceTool::Navigate;
    SliceInput* input_ = nullptr;
    SliceMaskOverlay maskOverlay_;
    std::optional<Edit> edit_;
    bool dirty_ = true;  // the image is out of date (rebuilt when shown)
    QImage image_;
    // Where image_ shows no data (hatched), in logical pixels; empty where it shows none.
    QRectF noDataRect_;
    QPoint dragFrom_;
    double dragWindow_ = 0, dragLevel_ = 0;
    bool panning_ = false;
    std::optional<SliceReadout> cursor_;
};

}  // namespace clearview::app
