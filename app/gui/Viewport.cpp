#include "app/gui/Viewport.h"

#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>
#include <QtConcurrent/QtConcurrent>

#include <algorithm>
#include <cmath>

#include "app/common/StudyDefaults.h"
#include "app/common/Annotations.h"
#include "app/common/LayerData.h"
#include "app/common/SettingsRanges.h"
#include "io/data/Error.h"
#include "render/Camera.h"
#include "segmentation/SmoothedIndicator.h"

namespace cv::app {

Viewport::Viewport(QWidget* parent) : QOpenGLWidget(parent) {
    setMouseTracking(true);
    setMinimumSize(320, 240);
    setFocusPolicy(Qt::StrongFocus);
    settle_.setSingleShot(true);
    settle_.setInterval(kSettleMs);
    connect(&settle_, &QTimer::timeout, this, [this] {
        moving_ = false;
        update();
    });
    connect(&prepWatcher_, &QFutureWatcher<PreparedFields>::finished, this, &Viewport::onSegmentsPrepared);
    proximityTimer_.setSingleShot(true);
    proximityTimer_.setInterval(150);  // once the hotspot rests
    connect(&proximityTimer_, &QTimer::timeout, this, &Viewport::startHotspotProximity);
    connect(&proximityWatcher_, &QFutureWatcher<ProximityResult>::finished, this, [this] {
        ProximityResult r = proximityWatcher_.result();
        if (r.study != study_.get()) return;
        exteriors_ = std::move(r.exteriors);
        emit hotspotProximity(r.closest ? QString("closest in hotspot: %1 %2 mm")
                                              .arg(QString::fromStdString(r.closest->focus))
                                              .arg(r.closest->mm, 0, 'f', 1)
                                        : QString());
        if (settings_.focusPoint != proximityAt_) proximityTimer_.start();  // it moved meanwhile
    });
}

void Viewport::startHotspotProximity() {
    if (!study_ || !settings_.hasFocusPoint || proximityWatcher_.isRunning()) {
        if (proximityWatcher_.isRunning()) proximityTimer_.start();
        return;
    }
    std::vector<std::pair<std::string, std::shared_ptr<const seg::SignedDistanceField>>> fields;
    for (const render::Layer& l : settings_.layers) {
        const auto it = distances_.find(l.dataKey());
        if (l.role == render::LayerRole::Focus && it != distances_.end()) fields.emplace_back(l.name, it->second);
    }
    if (fields.empty()) {
        emit hotspotProximity({});
        return;
    }
    proximityAt_ = settings_.focusPoint;
    proximityWatcher_.setFuture(QtConcurrent::run([study = study_, s = settings_, fields, cache = exteriors_]() mutable {
        ProximityResult r;
        r.study = study.get();
        std::vector<std::pair<std::string, const seg::SignedDistanceField*>> refs;
        for (const auto& [name, f] : fields) refs.emplace_back(name, f.get());
        r.closest = closestFocusInHotspot(*study, s, refs, &cache);
        r.exteriors = std::move(cache);
        return r;
    }));
}

Viewport::~Viewport() {
    prepWatcher_.waitForFinished();
    proximityWatcher_.waitForFinished();
    // GL objects must die with their context current.
    makeCurrent();
    renderer_.reset();
    doneCurrent();
}

void Viewport::setStudy(std::shared_ptr<const Study> study) {
    study_ = std::move(study);
    ready_.clear();  // made from the previous study
    distances_.clear();
    exteriors_.clear();
    rulerPoints_.clear();
    closest_.reset();
    volumeDirty_ = true;
    renderedVolume_ = false;
    update();
}

void Viewport::setSettings(const render::ViewSettings& s) {
    const bool hotspotChanged = s.focusPoint != settings_.focusPoint || s.radiusMm != settings_.radiusMm ||
                                s.layers != settings_.layers || s.hasFocusPoint != settings_.hasFocusPoint;
    settings_ = s;
    if (hotspotChanged) proximityTimer_.start();
    emit settingsChanged(settings_);
    if (renderer_ && study_ && !volumeDirty_) {
        try {
            prepareMissingSegments();  // at once, not at the next frame
        } catch (const std::exception&) {
            // reported by the next frame's applySettings()
        }
    }
    update();
}

render::PassCounts Viewport::passCounts() const {
    return renderer_ ? renderer_->passCounts() : render::PassCounts{};
}

void Viewport::initializeGL() {
    try {
        renderer_ = std::make_unique<render::Renderer>();
        volumeLimits_.maxTextureSize = render::Renderer::maxVolumeTextureSize();
    } catch (const std::exception& e) {
        graphicsError_ = QString::fromStdString(e.what());
        emit graphicsFailed(graphicsError_);
    }
}

void Viewport::resizeGL(int, int) { update(); }

bool Viewport::applySettings() {
    const double scale = moving_ ? 0.5 : 1.0;  // progressive: fewer rays while the camera moves
    renderer_->setViewport(std::max(1, int(width() * devicePixelRatioF() * scale)),
                           std::max(1, int(height() * devicePixelRatioF() * scale)));
    try {
        for (auto& [key, field] : ready_) renderer_->setField(key, field);
        ready_.clear();
        render::ViewSettings shown = settings_;
        std::erase_if(shown.layers, [](const render::Layer& l) { return !l.visible; });
        // A drag's reduced frames leave out the costly smooth normals of coarse CT; the settled
        // frame (extracted again at full resolution anyway) has them.
        shown.smoothThickSlices = settings_.smoothThickSlices && !moving_;
        if (study_) {
            prepareMissingSegments();
            // Segment layers still being prepared are left out of this frame.
            std::erase_if(shown.layers, [this](const render::Layer& l) {
                return l.source == render::LayerSource::Segment && !renderer_->hasField(l.dataKey());
            });
            if (shown.debugLayer >= int(shown.layers.size())) shown.debugLayer = 0;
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
    if (prepWatcher_.isRunning()) return;  // what is still missing starts when it is done
    std::vector<std::pair<std::string, std::vector<int>>> missing;
    QStringList names;
    for (const render::Layer& l : settings_.layers) {
        if (l.source != render::LayerSource::Segment || renderer_->hasField(l.dataKey())) continue;
        if (std::any_of(missing.begin(), missing.end(), [&](const auto& m) { return m.first == l.dataKey(); })) continue;
        missing.emplace_back(l.dataKey(), l.segments);
        names << QString::fromStdString(l.name);
    }
    if (missing.empty()) return;
    if (!study_->labels) throw InputError("segment layers need a label map (--labels FILE)");
    for (const auto& m : missing) preparing_.insert(m.first);
    emit preparingSegments(names.join(", "));
    std::shared_ptr<const Study> study = study_;  // alive until the worker is done
    prepWatcher_.setFuture(QtConcurrent::run([study, missing]() {
        PreparedFields out;
        out.study = study.get();
        for (const auto& [key, labels] : missing) {
            try {
                out.fields.emplace_back(key, seg::smoothedIndicator(*study->labels, labels));
                out.distances.emplace_back(key, std::make_shared<const seg::SignedDistanceField>(
                                                    seg::signedDistance(*study->labels, labels)));
            } catch (const std::exception& e) {
                out.failedKeys.push_back(key);
                out.error = QString::fromStdString(e.what());
            }
        }
        return out;
    }));
}

void Viewport::onSegmentsPrepared() {
    PreparedFields result = prepWatcher_.result();
    preparing_.clear();
    if (result.study != study_.get()) {  // the study changed meanwhile: prepare again if needed
        update();
        return;
    }
    for (auto& f : result.fields) ready_.push_back(std::move(f));
    for (auto& [key, field] : result.distances) distances_[key] = field;
    proximityTimer_.start();  // the new fields may give a proximity
    if (!result.failedKeys.empty()) {
        std::erase_if(settings_.layers, [&](const render::Layer& l) {
            return std::find(result.failedKeys.begin(), result.failedKeys.end(), l.dataKey()) != result.failedKeys.end();
        });
        emit settingsRefused(result.error);
        emit settingsChanged(settings_);
    }
    update();
    emit segmentsPrepared();
}

void Viewport::paintGL() {
    if (!renderer_) return;
    try {
        if (volumeDirty_ && study_) {
            renderer_->setVolume(study_->volume);
            volumeDirty_ = false;
        }
        applySettings();
        const int w = int(width() * devicePixelRatioF()), h = int(height() * devicePixelRatioF());
        renderer_->render(defaultFramebufferObject(), w, h);
        lastRenderSize_ = QSize(renderer_->width(), renderer_->height());
        renderedVolume_ = renderer_->hasVolume();
        if (renderedVolume_ && measureDistanceScale_ && !moving_) {
            // The distance scale of a newly opened study, from its first full frame; the next
            // frame shows it (only the shading and compositing run again).
            measureDistanceScale_ = false;
            const double before = settings_.distanceScaleMm;
            const double mm = measuredDistanceScaleMm(*renderer_, before);
            if (mm != before)
                QTimer::singleShot(0, this, [this, before, mm] {
                    if (settings_.distanceScaleMm != before) return;  // the user set one meanwhile
                    render::ViewSettings s = settings_;  // as it is then, not as it was
                    s.distanceScaleMm = mm;
                    setSettings(s);  // tells the panels
                });
        }
        if (renderedVolume_) drawOverlay();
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
    rulerMode_ = on;
    rulerPoints_.clear();
    setCursor(on ? Qt::CrossCursor : Qt::ArrowCursor);
    update();
}

void Viewport::addRulerPoint(QPoint widgetPos) {
    if (!renderer_ || !renderer_->hasVolume() || moving_) return;
    makeCurrent();
    const QPoint px = toPixels(widgetPos);
    std::optional<Vec3> hit;
    try {
        const render::PixelProbe probe = renderer_->probe(px.x(), px.y());
        const Vec3 eye = renderer_->camera().eye;
        for (const auto& l : probe.layers)  // the nearest surface the ray meets
            if (l.hit && (!hit || length(l.lps - eye) < length(*hit - eye))) hit = l.lps;
    } catch (const std::exception&) {
    }
    doneCurrent();
    if (!hit) return;  // off every surface
    if (rulerPoints_.size() == 2) rulerPoints_.clear();
    rulerPoints_.push_back(*hit);
    if (rulerPoints_.size() == 2) emit rulerMeasured(length(rulerPoints_[1] - rulerPoints_[0]));
    update();
}

void Viewport::drawOverlay() {
    const int w = int(width() * devicePixelRatioF()), h = int(height() * devicePixelRatioF());
    const render::CameraFrame cam = render::makeCamera(settings_.camera, renderer_->grid(), w, h);
    QPainter painter(this);
    painter.setRenderHint(QPainter::Antialiasing);
    // The patient's directions at the edges of the view.
    QFont bold = painter.font();
    bold.setBold(true);
    painter.setFont(bold);
    painter.setPen(QColor(255, 220, 0));
    const auto letters = edgeLetters(cam);
    const QRect r = rect().adjusted(6, 4, -6, -4);
    painter.drawText(r, Qt::AlignLeft | Qt::AlignVCenter, QString::fromStdString(letters[0]));
    painter.drawText(r, Qt::AlignRight | Qt::AlignVCenter, QString::fromStdString(letters[1]));
    painter.drawText(r, Qt::AlignHCenter | Qt::AlignTop, QString::fromStdString(letters[2]));
    painter.drawText(r, Qt::AlignHCenter | Qt::AlignBottom, QString::fromStdString(letters[3]));
    // Bottom left: whether the hotspot follows the cursor or stays where it was pinned.
    if (settings_.hasFocusPoint) {
        const QString state = pinned_ ? "Hotspot pinned (click or Space to follow)" : "Hotspot follows the cursor";
        painter.setPen(Qt::black);
        painter.drawText(r.translated(1, 1), Qt::AlignLeft | Qt::AlignBottom, state);
        painter.setPen(pinned_ ? QColor(255, 160, 60) : QColor(160, 220, 255));
        painter.drawText(r, Qt::AlignLeft | Qt::AlignBottom, state);
    }
    // Beside the cursor: how close the focus is (the same figures as the status bar).
    if (!cursorNote_.isEmpty() && rect().contains(cursorAt_)) {
        const QPoint at = cursorAt_ + QPoint(16, 20);
        painter.setPen(Qt::black);
        painter.drawText(at + QPoint(1, 1), cursorNote_);
        painter.setPen(QColor(255, 255, 255));
        painter.drawText(at, cursorNote_);
    }
    // The closest approach, while the hotspot stays where it put it.
    if (closest_ && settings_.hasFocusPoint && settings_.focusPoint == closest_->hotspotLps) {
        const auto a = cam.project(closest_->lpsA, w, h), b = cam.project(closest_->lpsB, w, h);
        if (a && b) {
            const double dpr = devicePixelRatioF();
            const QPointF pa((*a)[0] / dpr, (*a)[1] / dpr), pb((*b)[0] / dpr, (*b)[1] / dpr);
            const QColor cyan(0, 230, 255);
            painter.setPen(QPen(cyan, 2));
            painter.drawLine(pa, pb);
            painter.drawEllipse(pa, 4, 4);
            painter.drawEllipse(pb, 4, 4);
            const QString text = QString("%1 to %2: %3 mm")
                                     .arg(QString::fromStdString(closest_->nameA), QString::fromStdString(closest_->nameB))
                                     .arg(closest_->distanceMm, 0, 'f', 1);
            const QPointF at = (pa + pb) / 2 + QPointF(10, -10);
            painter.setPen(Qt::black);
            painter.drawText(at + QPointF(1, 1), text);
            painter.setPen(cyan);
            painter.drawText(at, text);
        }
    }
    if (rulerPoints_.empty()) return;
    std::vector<QPointF> ends;
    for (const Vec3& p : rulerPoints_)
        if (const auto px = cam.project(p, w, h)) ends.emplace_back((*px)[0] / devicePixelRatioF(), (*px)[1] / devicePixelRatioF());
    painter.setPen(QPen(QColor(255, 220, 0), 2));
    for (const QPointF& e : ends) painter.drawEllipse(e, 4, 4);
    if (ends.size() == 2) {
        painter.drawLine(ends[0], ends[1]);
        const QString text = QString("%1 mm").arg(length(rulerPoints_[1] - rulerPoints_[0]), 0, 'f', 1);
        const QPointF at = (ends[0] + ends[1]) / 2 + QPointF(8, -8);
        painter.setPen(Qt::black);
        painter.drawText(at + QPointF(1, 1), text);
        painter.setPen(QColor(255, 220, 0));
        painter.drawText(at, text);
    }
}

QPoint Viewport::toPixels(QPoint p) const {
    const double dpr = devicePixelRatioF();
    return {int(p.x() * dpr), int(p.y() * dpr)};
}

render::RgbaImage Viewport::renderImage(int w, int h, bool transparent) {
    if (!renderer_ || !study_) throw Error("nothing is shown yet");
    makeCurrent();
    struct Restore {  // the window's own size and settings come back whatever happens
        Viewport* v;
        ~Restore() {
            v->doneCurrent();
            v->update();
        }
    } restore{this};
    render::ViewSettings s = settings_;
    s.transparentBackground = transparent;
    renderer_->setViewport(w, h);
    provideLayerData(*renderer_, s, *study_);
    renderer_->setSettings(s);
    render::RgbaImage image = renderer_->renderImage();
    renderer_->setSettings(settings_);
    return image;
}

bool Viewport::moveHotspotTo(QPoint widgetPos) {
    if (!renderer_ || !renderer_->hasVolume() || moving_) return false;
    makeCurrent();
    const QPoint px = toPixels(widgetPos);
    std::optional<Vec3> hit;
    try {
        if (applySettings()) hit = renderer_->hotspotAt(px.x(), px.y());
    } catch (const std::exception& e) {
        graphicsError_ = QString::fromStdString(e.what());
    }
    doneCurrent();
    if (!hit) return false;  // off the focus surface the hotspot stays where it was
    settings_.hasFocusPoint = true;
    settings_.focusPoint = *hit;
    proximityTimer_.start();
    emit settingsChanged(settings_);
    update();
    return true;
}

void Viewport::reportCursor(QPoint widgetPos) {
    if (!renderer_ || !renderer_->hasVolume() || !study_ || moving_) return;
    makeCurrent();
    const QPoint px = toPixels(widgetPos);
    render::PixelProbe probe;
    try {
        probe = renderer_->probe(px.x(), px.y());
    } catch (const std::exception&) {
    }
    doneCurrent();
    QString text;
    QString note;  // beside the cursor: the first focus segment's distance, else the normal distance
    const auto& shown = renderer_->settings().layers;  // the probe's layers (some may be preparing)
    for (std::size_t i = 0; i < probe.layers.size() && i < shown.size(); ++i) {
        if (!probe.layers[i].hit) continue;
        const Vec3 p = probe.layers[i].lps;
        double hu = 0;
        const Volume& v = study_->volume;
        const bool inside = sampleTrilinear(v.grid, v.voxels, v.grid.lpsToIndex(p), hu);
        text = QString("%1 surface at L %2  P %3  S %4 mm%5")
                   .arg(shown[i].role == render::LayerRole::Focus ? "focus" : "context")
                   .arg(p.x, 0, 'f', 1).arg(p.y, 0, 'f', 1).arg(p.z, 0, 'f', 1)
                   .arg(inside ? QString(", %1 HU").arg(std::lround(hu)) : QString());
        // From a context surface: the exact distance to each focus segment, in any direction.
        if (shown[i].role == render::LayerRole::Context)
            for (const render::Layer& l : shown) {
                const auto it = distances_.find(l.dataKey());
                if (l.role != render::LayerRole::Focus || it == distances_.end()) continue;
                if (const auto d = it->second->at(p)) {
                    const QString figure =
                        QString("nearest %1 %2 mm").arg(QString::fromStdString(l.name)).arg(*d, 0, 'f', 1);
                    text += "   " + figure;
                    if (note.isEmpty()) note = figure;
                }
            }
        break;
    }
    if (probe.normalDistanceMm)
        text += QString("   focus %1 mm beneath (along the normal)").arg(*probe.normalDistanceMm, 0, 'f', 1);
    if (probe.viewDistanceMm)
        text += QString("   %1 mm behind along the view").arg(*probe.viewDistanceMm, 0, 'f', 1);
    if (note.isEmpty() && probe.normalDistanceMm)
        note = QString("%1 mm to the focus").arg(*probe.normalDistanceMm, 0, 'f', 1);
    if (note != cursorNote_ || cursorAt_ != widgetPos) {
        cursorNote_ = note;
        cursorAt_ = widgetPos;
        update();
    }
    emit cursorInfo(text);
}

void Viewport::mousePressEvent(QMouseEvent* e) {
    if (e->button() == Qt::LeftButton || e->button() == Qt::MiddleButton) {
        dragStart_ = e->position().toPoint();
        pressAt_ = dragStart_;
        dragCamera_ = settings_.camera;
    }
}

void Viewport::mouseReleaseEvent(QMouseEvent* e) {
    if (e->button() == Qt::MiddleButton) {  // the end of a pan
        pressAt_.reset();
        dragStart_.reset();
        return;
    }
    if (e->button() != Qt::LeftButton) return;
    // A click without a drag pins the hotspot there, or releases it (with the ruler on: puts an end).
    if (pressAt_ && (e->position().toPoint() - *pressAt_).manhattanLength() < 3) {
        if (rulerMode_) {
            addRulerPoint(e->position().toPoint());
        } else {
            if (!pinned_) moveHotspotTo(e->position().toPoint());
            pinned_ = !pinned_;
            update();
        }
    }
    pressAt_.reset();
    dragStart_.reset();
}

void Viewport::mouseMoveEvent(QMouseEvent* e) {
    const QPoint pos = e->position().toPoint();
    if (dragStart_ && (e->buttons() & (Qt::LeftButton | Qt::MiddleButton)) && (pos - *dragStart_).manhattanLength() >= 3) {
        const QPoint d = pos - *dragStart_;
        render::ViewSettings s = settings_;
        s.camera = dragCamera_;
        if ((e->buttons() & Qt::MiddleButton) || (e->modifiers() & Qt::ShiftModifier)) {
            // Pan: the image follows the mouse at the depth of the orbit centre.
            if (renderer_ && renderer_->hasVolume()) {
                const render::CameraFrame cam = render::makeCamera(dragCamera_, renderer_->grid(), width(), height());
                const double mmPerPixel = cam.mmPerPixelAt(cam.target, height());
                // Within the range a session keeps (app/common/SettingsRanges.h).
                const SettingRange& pan = settingRange(Setting::PanMm);
                s.camera.panRightMm = std::clamp(dragCamera_.panRightMm - d.x() * mmPerPixel, pan.min, pan.max);
                s.camera.panUpMm = std::clamp(dragCamera_.panUpMm + d.y() * mmPerPixel, pan.min, pan.max);
            }
        } else {
            s.camera.azimuthDeg -= d.x() * 0.4;
            s.camera.elevationDeg = std::clamp(dragCamera_.elevationDeg + d.y() * 0.4, -89.0, 89.0);
        }
        moving_ = true;
        settle_.start();
        setSettings(s);
        return;
    }
    if (dragStart_) return;  // a press that has not moved far enough to rotate
    if (!pinned_) moveHotspotTo(pos);
    reportCursor(pos);
}

void Viewport::wheelEvent(QWheelEvent* e) {
    const double steps = e->angleDelta().y() / 120.0;
    render::ViewSettings s = settings_;
    if (e->modifiers() & Qt::ControlModifier)
        s.radiusMm = std::clamp(s.radiusMm * std::pow(1.1, steps), 1.0, 1000.0);
    else {
        s.camera.zoom = std::clamp(s.camera.zoom * std::pow(1.1, steps), 0.2, 20.0);
        moving_ = true;
        settle_.start();
    }
    setSettings(s);
}

}  // namespace cv::app
