#include "app/gui/Viewport.h"

#include <QElapsedTimer>
#include <QOpenGLContext>
#include <QOpenGLFramebufferObject>
#include <QOpenGLFunctions>
#include <QOpenGLPaintDevice>
#include <QPainter>

#include <algorithm>

#include "app/common/Export.h"
#include "app/common/LayerData.h"
#include "app/common/SettingsSchema.h"
#include "app/common/StudyDefaults.h"
#include "app/gui/CursorReadout.h"
#include "app/gui/ViewSurface.h"
#include "app/gui/ViewportOverlay.h"
#include "core/Error.h"
#include "render/Camera.h"

namespace clearview::app {

Viewport::Viewport(QWidget* parent)
    : QWidget(parent),
      surface_(new ViewSurface(*this, {.initialize = [this] { initializeGraphics(); },
                                       .paint = [this] { paintSurface(); },
                                       .failed =
                                           [this](const QString& message) {
                                               graphicsError_ = message;
                                               emit graphicsFailed(graphicsError_);
                                           }})),
      container_(QWidget::createWindowContainer(surface_, this)),
      segments_(
          this,
          {.started = [this](const QString& names) { emit preparingSegments(names); },
           .finished = [this](const std::vector<render::DataKey>& failedKeys,
                              const QString& error) { onSegmentsPrepared(failedKeys, error); }}),
      proximity_(
          this, [this] { return study_; },
          [this]() -> const render::ViewSettings& { return settings_; },
          [this]() -> const DistanceFields& { return segments_.distances(); },
          [this](const QString& text) { emit hotspotProximity(text); }) {
    setMouseTracking(true);
    setMinimumSize(320, 240);
    setFocusPolicy(Qt::StrongFocus);
    container_->setFocusPolicy(Qt::NoFocus);  // the focus is this widget's (ViewSurface.h)
    settle_.setSingleShot(true);
    settle_.setInterval(kSettleMs);
    connect(&settle_, &QTimer::timeout, this, [this] {
        moving_ = false;
        requestFrame();
    });
    // What a moving frame costs beyond its render: the copy to the window and its swap.
    connect(surface_, &QOpenGLWindow::frameSwapped, this, [this] {
        if (awaitingSwap_)
            movingResolution_.measuredBeyondRender(double(sinceRender_.nsecsElapsed()) * 1e-6);
        awaitingSwap_ = false;
        emit frameSwapped();
    });
}

Viewport::~Viewport() {
    // GL objects must die with their context current.
    makeCurrent();
    renderer_.reset();
    frame_.reset();
    doneCurrent();
}

void Viewport::makeCurrent() {
    surface_->makeCurrent();
}

void Viewport::doneCurrent() {
    surface_->doneCurrent();
}

void Viewport::requestFrame() {
    frameCurrent_ = false;
    surface_->paintSoon();
}

QWindow* Viewport::surface() const {
    return surface_;
}

void Viewport::resizeEvent(QResizeEvent*) {
    container_->setGeometry(rect());
    requestFrame();
}

void Viewport::setStudy(std::shared_ptr<const Study> study) {
    study_ = std::move(study);
    segments_.setStudy(study_);  // what was made from the previous study is dropped
    proximity_.reset();
    ruler_.clear();
    closest_.reset();
    clearCursorReadout();
    volumeDirty_ = true;
    renderedVolume_ = false;
    preview_ = true;  // something on screen soon, the full frame right after
    movingResolution_.reset();
    requestFrame();
}

void Viewport::setSettings(const render::ViewSettings& s) {
    const bool hotspotChanged = s.focusPoint != settings_.focusPoint ||
                                s.radiusMm != settings_.radiusMm || s.layers != settings_.layers ||
                                s.hasFocusPoint != settings_.hasFocusPoint;
    // What the cursor readout said belongs to the view it was read from: a rotation, a layer
    // removed, a click in a slice view make it stale, and it goes until the mouse moves again.
    if (!(s == settings_))
        clearCursorReadout();
    settings_ = s;
    if (hotspotChanged)
        proximity_.changed();
    emit settingsChanged(settings_);
    if (renderer_ && study_ && !volumeDirty_) {
        try {
            prepareMissingSegments();  // at once, not at the next frame
        } catch (const std::exception&) {
            // reported by the next frame's applySettings()
        }
    }
    requestFrame();
}

render::PassCounts Viewport::passCounts() const {
    return renderer_ ? renderer_->passCounts() : render::PassCounts{};
}

void Viewport::initializeGraphics() {
    const GLubyte* name = surface_->context()->functions()->glGetString(GL_RENDERER);
    graphicsName_ = name ? QString::fromLatin1(reinterpret_cast<const char*>(name)) : QString();
    try {
        renderer_ = std::make_unique<render::Renderer>();
        volumeLimits_.maxTextureSize = render::Renderer::maxVolumeTextureSize();
        volumeLimits_.textureInMainMemory = render::Renderer::texturesInMainMemory();
    } catch (const std::exception& e) {
        graphicsError_ = QString::fromStdString(e.what());
        emit graphicsFailed(graphicsError_);
    }
}

bool Viewport::applySettings() {
    // Progressive: fewer rays while the camera moves (as many as hold the frame rate), and for a
    // new study's first frame.
    const bool reduced = moving_ || preview_;
    const double scale = moving_ ? movingResolution_.scale() : preview_ ? 0.5 : 1.0;
    renderer_->setViewport(std::max(1, int(width() * devicePixelRatioF() * scale)),
                           std::max(1, int(height() * devicePixelRatioF() * scale)));
    try {
        for (auto& [key, field] : segments_.takeReady())
            renderer_->setField(key, field);
        render::ViewSettings shown = settings_;
        std::erase_if(shown.layers, [](const render::Layer& l) { return !l.visible; });
        addPreviewSurface(shown);  // the Segment Editor's preview (ViewportEditing.cpp)
        // A drag's reduced frames leave out the costly smooth normals of coarse CT; the settled
        // frame (extracted again at full resolution anyway) has them.
        shown.smoothThickSlices = settings_.smoothThickSlices && !reduced;
        if (moving_)
            shown.stepVoxels = std::min(settings_.stepVoxels * movingResolution_.stepFactor(),
                                        settingRange(Setting::StepVoxels).max);
        if (study_) {
            prepareMissingSegments();
            // Segment layers still being prepared are left out of this frame.
            std::erase_if(shown.layers, [this](const render::Layer& l) {
                return l.source == render::LayerSource::Segment && !renderer_->hasField(l.key());
            });
            if (shown.debugLayer >= int(shown.layers.size()))
                shown.debugLayer = 0;
            provideLayerData(*renderer_, shown, *study_);
        }
        renderer_->setSettings(shown);
        accepted_ = settings_;
        return true;
    } catch (const GraphicsError&) {
        throw;
    } catch (const std::exception& e) {
        settings_ = accepted_;  // the last settings that applied (hidden layers and all)
        emit settingsRefused(QString::fromStdString(e.what()));
        emit settingsChanged(settings_);
        return false;
    }
}

void Viewport::prepareMissingSegments() {
    segments_.prepare(settings_,
                      [this](const render::DataKey& key) { return renderer_->hasField(key); });
}

void Viewport::onSegmentsPrepared(const std::vector<render::DataKey>& failedKeys,
                                  const QString& error) {
    proximity_.changed();  // the new fields may give a proximity
    if (!failedKeys.empty()) {
        std::erase_if(settings_.layers, [&](const render::Layer& l) {
            return std::find(failedKeys.begin(), failedKeys.end(), l.key()) != failedKeys.end();
        });
    }
    if (!error.isEmpty()) {
        emit settingsRefused(error);
        emit settingsChanged(settings_);
    }
    requestFrame();
    emit segmentsPrepared();
}

void Viewport::paintSurface() {
    const QSize size = framePixels();
    // An expose of an unchanged view (a dialog moved away) copies the frame again.
    if (!frameCurrent_ || !frame_ || frame_->size() != size)
        drawFrame();
    if (frame_ && frame_->size() == size) {
        const QRect all(QPoint(0, 0), size);
        QOpenGLFramebufferObject::blitFramebuffer(nullptr, all, frame_.get(), all);
    } else {  // no frame (no renderer: the graphics failed)
        QOpenGLFunctions* gl = surface_->context()->functions();
        gl->glClearColor(0, 0, 0, 1);
        gl->glClear(GL_COLOR_BUFFER_BIT);
    }
}

QImage Viewport::grabFramebuffer() {
    if (!surface_->isValid())
        return {};
    makeCurrent();
    if (!frameCurrent_)
        drawFrame();
    QImage image;
    if (frame_) {
        image = frame_->toImage().convertToFormat(QImage::Format_RGB32);
        image.setDevicePixelRatio(devicePixelRatioF());
    }
    doneCurrent();
    return image;
}

void Viewport::drawFrame() {
    if (!renderer_)
        return;
    try {
        if (volumeDirty_ && study_) {
            renderer_->setVolume(study_->volume);
            volumeDirty_ = false;
        }
        QElapsedTimer clock;
        clock.start();
        applySettings();
        const QSize size = framePixels();
        if (!frame_ || frame_->size() != size)  // depth and stencil for the overlay's paths
            frame_ = std::make_unique<QOpenGLFramebufferObject>(
                size, QOpenGLFramebufferObject::CombinedDepthStencil);
        const int extractions = renderer_->passCounts().extraction;
        renderer_->render(frame_->handle(), size.width(), size.height());
        render::Renderer::finish();  // the frame's time, not the time to queue it
        lastFrameMs_ = double(clock.nsecsElapsed()) * 1e-6;
        // A moving camera's frame that cast its rays again tells what the next one may cost; a
        // settled one what the first move's may.
        if (renderer_->passCounts().extraction > extractions) {
            if (moving_)
                movingResolution_.measured(lastFrameMs_);
            else if (!preview_)
                movingResolution_.settled(lastFrameMs_);
            awaitingSwap_ = moving_;
            sinceRender_.start();
        }
        lastRenderSize_ = QSize(renderer_->width(), renderer_->height());
        previewShown_ = preview_ && renderer_->hasVolume();
        if (previewShown_) {
            // Shown once this returns; the full frame is made at the next turn of the event loop.
            preview_ = false;
            QTimer::singleShot(0, this, [this] { requestFrame(); });
        }
        renderedVolume_ = renderer_->hasVolume() && !previewShown_;
        if (renderedVolume_ && measureDistanceScale_ && !moving_) {
            // The distance scale of a newly opened study, from its first full frame; the next
            // frame shows it (only the shading and compositing run again).
            measureDistanceScale_ = false;
            const double before = settings_.distanceScaleMm;
            const double mm = measuredDistanceScaleMm(*renderer_, before);
            if (mm != before)
                QTimer::singleShot(0, this, [this, before, mm] {
                    if (settings_.distanceScaleMm != before)
                        return;                          // the user set one meanwhile
                    render::ViewSettings s = settings_;  // as it is then, not as it was
                    s.distanceScaleMm = mm;
                    setSettings(s);  // tells the panels
                });
        }
        if (renderer_->hasVolume())
            drawOverlay();
        frameCurrent_ = true;
        emit frameRendered();
    } catch (const std::exception& e) {
        graphicsError_ = QString::fromStdString(e.what());
        emit graphicsFailed(graphicsError_);
    }
}

void Viewport::showClosestApproach(const ClosestApproach& closest) {
    closest_ = closest;
    pinned_ = true;
    render::ViewSettings s = settings_;
    s.hasFocusPoint = true;
    s.focusPoint = closest.hotspotLps;
    setSettings(s);
}

void Viewport::setRulerMode(bool on) {
    ruler_.setOn(on);
    setCursor(on ? Qt::CrossCursor : Qt::ArrowCursor);
    surface_->setCursor(cursor());  // the pointer over the GL window is that window's
    requestFrame();
}

std::optional<Vec3> Viewport::surfaceAt(QPoint widgetPos) {
    if (!renderer_ || !renderer_->hasVolume() || moving_)
        return std::nullopt;
    makeCurrent();
    const QPoint px = toPixels(widgetPos);
    std::optional<Vec3> hit;
    try {
        const render::PixelProbe probe = renderer_->probe(px.x(), px.y());
        const Vec3 eye = renderer_->camera().eye;
        for (const auto& l : probe.layers)  // the nearest surface the ray meets
            if (l.hit && (!hit || length(l.lps - eye) < length(*hit - eye)))
                hit = l.lps;
    } catch (const std::exception&) {
    }
    doneCurrent();
    return hit;
}

void Viewport::addRulerPoint(QPoint widgetPos) {
    const std::optional<Vec3> hit = surfaceAt(widgetPos);
    if (!hit)
        return;  // off every surface
    if (const std::optional<double> mm = ruler_.add(*hit))
        emit rulerMeasured(*mm);
    requestFrame();
}

void Viewport::drawOverlay() {
    OverlayContent c;
    c.width = framePixels().width();
    c.height = framePixels().height();
    c.camera = render::makeCamera(settings_.camera, renderer_->grid(), c.width, c.height);
    c.devicePixelRatio = devicePixelRatioF();
    c.rect = rect();
    c.orientationKnown = !study_ || study_->volume.orientationKnown;
    c.hotspotShown = settings_.hasFocusPoint;
    c.pinned = pinned_;
    c.cursorNote = cursorNote_;
    c.cursorAt = cursorAt_;
    if (closest_ && settings_.hasFocusPoint && settings_.focusPoint == closest_->hotspotLps)
        c.closest = closest_;
    c.ruler = ruler_.points();
    c.distanceStepMm = distanceStepMm(renderer_->grid());
    frame_->bind();
    QOpenGLPaintDevice device(c.width, c.height);
    device.setDevicePixelRatio(c.devicePixelRatio);
    {
        QPainter painter(&device);
        paintOverlay(painter, c);
        if (editInput_)
            editInput_->viewPaint(*this, painter);
    }
    frame_->release();
}

QSize Viewport::framePixels() const {
    return {int(width() * devicePixelRatioF()), int(height() * devicePixelRatioF())};
}

QPoint Viewport::toPixels(QPoint p) const {
    const double dpr = devicePixelRatioF();
    return {int(p.x() * dpr), int(p.y() * dpr)};
}

render::RgbaImage Viewport::renderImage(int w, int h, bool transparent,
                                        const std::function<bool(double)>& progress,
                                        const render::ViewSettings* view) {
    if (!renderer_ || !study_)
        throw Error("nothing is shown yet");
    makeCurrent();
    struct Restore {  // the window's own size and settings come back whatever happens
        Viewport* v;
        ~Restore() {
            v->doneCurrent();
            v->requestFrame();
        }
    } restore{this};
    render::ViewSettings s = view ? *view : settings_;
    s.transparentBackground = transparent;
    renderer_->setViewport(w, h);
    provideLayerData(*renderer_, s, *study_);
    renderer_->setSettings(s);
    // Between tiles the event loop may repaint the window with its own size and settings: this
    // context is current again and the export's settings back before each tile.
    render::RgbaImage image = renderTiled(*renderer_, w, h, [&](double fraction) {
        if (progress) {
            doneCurrent();
            const bool goOn = progress(fraction);
            makeCurrent();
            if (!goOn)
                return false;
        }
        renderer_->setSettings(s);
        return true;
    });
    renderer_->setSettings(settings_);
    return image;
}

bool Viewport::moveHotspotTo(QPoint widgetPos) {
    if (!renderer_ || !renderer_->hasVolume() || moving_)
        return false;
    makeCurrent();
    const QPoint px = toPixels(widgetPos);
    std::optional<Vec3> hit;
    try {
        if (applySettings())
            hit = renderer_->hotspotAt(px.x(), px.y());
    } catch (const std::exception& e) {
        graphicsError_ = QString::fromStdString(e.what());
    }
    doneCurrent();
    if (!hit)
        return false;  // off the focus surface the hotspot stays where it was
    settings_.hasFocusPoint = true;
    settings_.focusPoint = *hit;
    proximity_.changed();
    emit settingsChanged(settings_);
    requestFrame();
    return true;
}

void Viewport::clearCursorReadout() {
    if (!cursorNote_.isEmpty()) {
        cursorNote_.clear();
        requestFrame();
    }
    emit cursorInfo(QString());
}

void Viewport::reportCursor(QPoint widgetPos) {
    if (!renderer_ || !renderer_->hasVolume() || !study_ || moving_)
        return;
    makeCurrent();
    const QPoint px = toPixels(widgetPos);
    render::PixelProbe probe;
    try {
        probe = renderer_->probe(px.x(), px.y());
    } catch (const std::exception&) {
    }
    doneCurrent();
    // The probe's layers are the frame's (some may be preparing).
    const CursorReadout r =
        describeProbe(probe, renderer_->settings(), study_->volume, segments_.distances());
    if (r.note != cursorNote_ || cursorAt_ != widgetPos) {
        cursorNote_ = r.note;
        cursorAt_ = widgetPos;
        requestFrame();
    }
    emit cursorInfo(r.text);
}

}  // namespace clearview::app
