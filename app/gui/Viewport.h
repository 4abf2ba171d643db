// The ClearView viewport: the 3D view's widget. It draws through a GL window of its own that it
// hosts (app/gui/ViewSurface.h): each frame is rendered into the viewport's frame buffer, the
// overlay painted over it, and the frame copied to that window. The hotspot follows the mouse
// (compositing only); left-drag rotates, the wheel zooms, Ctrl+wheel changes the focus radius.
#pragma once

#include <QElapsedTimer>
#include <QImage>
#include <QTimer>
#include <QWidget>

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "app/common/ClosestApproach.h"
#include "app/common/MovingResolution.h"
#include "app/common/Presets.h"
#include "app/common/Study.h"
#include "app/gui/ProximityReadout.h"
#include "app/gui/RulerTool.h"
#include "app/gui/SegmentPreparer.h"
#include "render/PngImage.h"
#include "render/Renderer.h"
#include "render/ViewSettings.h"

class QOpenGLFramebufferObject;
class QPainter;
class QWindow;

namespace clearview::app {

class Viewport;
class ViewSurface;

// An editing tool's hold on the left button and its drawing over the 3D view (the Segment
// Editor's sphere brush, seeds and scissors: app/gui/SegmentEditorInput.h). While one is set it
// sees the left button first; returning false leaves the event to the view (orbit, pin).
class ViewportInput {
  public:
    virtual ~ViewportInput() = default;
    virtual bool viewPress(Viewport& view, QPoint pos, Qt::KeyboardModifiers modifiers) = 0;
    virtual bool viewMove(Viewport& view, QPoint pos, bool held) = 0;
    virtual bool viewRelease(Viewport& view, QPoint pos) = 0;
    virtual void viewPaint(const Viewport& view, QPainter& painter) const = 0;
};

// The ray the 3D view shows under a widget position: from the eye, LPS mm.
struct ViewRay {
    Vec3 eye;
    Vec3 direction;  // unit
    Vec3 forward;    // the camera's, unit
};

class Viewport : public QWidget {
    Q_OBJECT
  public:
    explicit Viewport(QWidget* parent = nullptr);
    ~Viewport() override;

    // Shows a new study; takes effect at the next frame (the GL context may not exist yet).
    void setStudy(std::shared_ptr<const Study> study);
    std::shared_ptr<const Study> study() const { return study_; }
    void setSettings(const render::ViewSettings& settings);
    const render::ViewSettings& settings() const { return settings_; }
    // Places the hotspot on the focus surface under a widget position (logical pixels).
    bool moveHotspotTo(QPoint widgetPos);
    // The current view rendered offscreen at width x height pixels (any size up to the GPU's
    // texture limit), top row first, straight alpha, tile by tile (app/common/Export.h):
    // `progress` (the fraction done; false cancels, clearview::Cancelled is thrown) may run the
    // event loop between tiles. `view`: other settings than the shown ones (a movie's frame).
    // Throws clearview::Error on failure.
    render::RgbaImage renderImage(int width, int height, bool transparent,
                                  const std::function<bool(double)>& progress = {},
                                  const render::ViewSettings* view = nullptr);
    // Click to pin the hotspot where it is; click again to let it follow the mouse.
    bool hotspotPinned() const { return pinned_; }
    void setHotspotPinned(bool pinned) {
        pinned_ = pinned;
        requestFrame();  // the overlay says which
    }
    // Measures the distance scale on the next full frame (app/common/StudyDefaults.h) and takes it.
    void measureDistanceScaleOnNextFrame() { measureDistanceScale_ = true; }
    // How many passes of each kind have run (for tests and the status bar).
    render::PassCounts passCounts() const;
    // A full-resolution frame of the study has been drawn (a newly opened study's first frame is
    // a preview at half resolution, showsPreview(), drawn while the full one is made).
    bool hasRenderedVolume() const { return renderedVolume_; }
    bool showsPreview() const { return previewShown_; }
    // While the camera moves, frames are extracted at the resolution (and step) that holds the
    // target frame rate (app/common/MovingResolution.h); full resolution returns
    // kSettleMs after the last move, or at once when the button is released.
    bool isMovingCamera() const { return moving_; }
    QSize lastRenderSize() const { return lastRenderSize_; }
    static constexpr int kSettleMs = 200;
    // The frame rate a moving camera is held at (the session's "target_fps").
    void setTargetFps(double fps) { movingResolution_.setTargetFps(fps); }
    double targetFps() const { return 1000.0 / movingResolution_.targetMs(); }
    // The scale and step factor the next frame of a moving camera is rendered at, and how long
    // the last frame took to render (ms, the window's copy included).
    double movingScale() const { return movingResolution_.scale(); }
    double movingStepFactor() const { return movingResolution_.stepFactor(); }
    double lastFrameMs() const { return lastFrameMs_; }
    QString graphicsError() const { return graphicsError_; }
    // The view's size in device pixels: its full-resolution frame's.
    QSize framePixels() const;
    // The GL renderer the view draws with (GL_RENDERER), once its window has a context.
    QString graphicsName() const { return graphicsName_; }
    // The frame as the window shows it (the overlay included), device pixels, made first where the
    // view changed since the last one; null before the GL window exists.
    QImage grabFramebuffer();
    // A new frame of the view, drawn at the next turn of the event loop.
    void requestFrame();
    // The GL window the view draws in (ViewSurface): its update requests and exposes are its
    // paints (for the window benchmark).
    QWindow* surface() const;
    // The ruler: while on, clicks put its two ends on the nearest surface under the cursor (a third
    // click starts a new one); the line and its length in mm are drawn over the view.
    void setRulerMode(bool on);
    bool rulerMode() const { return ruler_.on(); }
    const std::vector<Vec3>& rulerPoints() const { return ruler_.points(); }
    // Closest approach: pins the hotspot at closest.hotspotLps; while it stays there the two points
    // are drawn over the view, joined by a line labelled with the distance.
    void showClosestApproach(const ClosestApproach& closest);
    const std::optional<ClosestApproach>& closestApproach() const { return closest_; }
    // Segment layers whose surfaces are still being prepared on a worker thread: until they are
    // ready the frame leaves them out and everything else stays interactive.
    bool isPreparingSegments() const { return segments_.busy(); }
    // What a volume must fit to be shown here (known once the GL context exists).
    seg::VolumeLimits volumeLimits() const { return volumeLimits_; }

    // The Segment Editor's hooks (app/gui/ViewportEditing.cpp). Its input (null: none).
    void setEditInput(ViewportInput* input);
    // The nearest surface under a widget position, LPS mm (GL context made current here).
    std::optional<Vec3> surfaceAt(QPoint widgetPos);
    // Empty before the study's first frame.
    std::optional<ViewRay> viewRay(QPointF widgetPos) const;
    // The same study with these segments changed (made or edited): their surfaces and distance
    // fields are made again on the worker thread (the old ones shown meanwhile); the CT stays.
    void setStudySegments(std::shared_ptr<const Study> study, const std::vector<int>& changed);
    // A surface drawn in the frame beyond the settings' layers (what a tool would make), from its
    // smoothed indicator (seg::smoothedIndicator's form); null: none. Never part of the settings.
    void setPreviewSurface(const render::Layer& layer, std::shared_ptr<const Volume> field);
    void clearPreviewSurface();
    bool showsPreviewSurface() const { return bool(previewLayer_); }

  signals:
    void settingsChanged(const clearview::render::ViewSettings& settings);
    // Under the cursor: the LPS point on the nearest surface and the HU there; empty off the data.
    void cursorInfo(const QString& text);
    void frameRendered();
    // The frame drawn last is on screen (its window swapped).
    void frameSwapped();
    void graphicsFailed(const QString& message);
    // Settings the renderer could not take (a layer's data cannot be prepared, too many layers):
    // the previous settings stay in force.
    void settingsRefused(const QString& message);
    // Segment surfaces finished preparing (and are shown from the next frame).
    void segmentsPrepared();
    void preparingSegments(const QString& names);
    // Within the hotspot, the closest the context surface comes to a focus segment ("" when none),
    // worked out on a worker thread once the hotspot rests.
    void hotspotProximity(const QString& text);
    // The ruler's length between its two ends, LPS mm.
    void rulerMeasured(double mm);

  protected:
    void resizeEvent(QResizeEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;

  private:
    // The GL window's hooks (ViewSurface::Hooks): the renderer made; a frame shown, rendered
    // first unless frame_ holds the current one.
    void initializeGraphics();
    void paintSurface();
    // Renders the view and its overlay into frame_ (the window's context current).
    void drawFrame();
    void makeCurrent();
    void doneCurrent();
    QPoint toPixels(QPoint widgetPos) const;
    // Hands size, layer data and settings to the renderer (GL context current). False if refused.
    bool applySettings();
    void reportCursor(QPoint widgetPos);
    // Starts smoothing the segment layers' indicators that the renderer lacks, off the UI thread.
    void prepareMissingSegments();
    void onSegmentsPrepared(const std::vector<render::DataKey>& failedKeys, const QString& error);
    void addRulerPoint(QPoint widgetPos);
    // Over the frame: orientation letters, the distance beside the cursor, the ruler.
    void drawOverlay();

    ViewSurface* surface_;  // owned by container_, a child of this
    QWidget* container_;
    std::unique_ptr<QOpenGLFramebufferObject> frame_;  // the last frame and its overlay
    bool frameCurrent_ = false;  // frame_ shows the view as it is: an expose copies it again
    std::unique_ptr<render::Renderer> renderer_;
    std::shared_ptr<const Study> study_;
    bool volumeDirty_ = false;
    bool renderedVolume_ = false;
    render::ViewSettings settings_ = skinBonePreset();
    render::ViewSettings accepted_ = settings_;  // the last settings the renderer took
    std::optional<QPoint> dragStart_;
    render::CameraSettings dragCamera_;
    QString graphicsError_;
    QString graphicsName_;
    seg::VolumeLimits volumeLimits_{0, defaultVolumeBudgetBytes()};
    bool moving_ = false;
    bool pinned_ = false;
    bool measureDistanceScale_ = false;
    bool preview_ = false;       // the next frame of a new study is the half-resolution preview
    bool previewShown_ = false;  // the last frame drawn was that preview
    std::optional<QPoint> pressAt_;
    QTimer settle_;
    QSize lastRenderSize_;
    MovingResolution movingResolution_;
    double lastFrameMs_ = 0;
    QElapsedTimer sinceRender_;  // a moving frame's render end, until its swap (frameSwapped)
    bool awaitingSwap_ = false;
    void clearCursorReadout();  // the readout and the note beside the cursor, until it moves
    QString cursorNote_;
    QPoint cursorAt_;
    RulerTool ruler_;
    std::optional<ClosestApproach> closest_;
    SegmentPreparer segments_;
    ProximityReadout proximity_;
    ViewportInput* editInput_ = nullptr;
    std::optional<render::Layer> previewLayer_;
    std::shared_ptr<const Volume> previewField_;  // to upload at the next frame
    void addPreviewSurface(render::ViewSettings& shown);
};

}  // namespace clearview::app
