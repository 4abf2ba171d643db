#include "app/gui/SliceView.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

#include "app/common/SettingsSchema.h"
#include "app/common/SliceImage.h"
#include "app/gui/MeasurementStore.h"
#include "core/NoData.h"

namespace clearview::app {

namespace {

constexpr double kHandlePx = 6;  // how near a handle the mouse must be to take it

const char* viewTitle(SliceOrientation o) {
    static const char* names[] = {"Axial", "Coronal", "Sagittal", "Oblique"};
    return names[int(o)];
}

double distanceToSegment(QPointF p, QPointF a, QPointF b) {
    const QPointF ab = b - a;
    const double len2 = QPointF::dotProduct(ab, ab);
    const double t = len2 > 0 ? std::clamp(QPointF::dotProduct(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    const QPointF d = p - (a + ab * t);
    return std::hypot(d.x(), d.y());
}

// The size of a label's box for text of one or more lines.
QSizeF labelSize(const QFontMetrics& fm, const QString& text) {
    const QRect r = fm.boundingRect(QRect(0, 0, 10000, 10000), Qt::AlignLeft | Qt::AlignTop, text);
    return {r.width() + 6.0, r.height() + 2.0};
}

// Text on a dark box, legible over any part of the image.
void drawLabel(QPainter& painter, QPointF at, const QString& text, QColor colour) {
    const QRectF box(at, labelSize(painter.fontMetrics(), text));
    painter.fillRect(box, QColor(0, 0, 0, 170));
    painter.setPen(colour);
    painter.drawText(box.adjusted(3, 1, -3, -1), Qt::AlignLeft | Qt::AlignVCenter, text);
}

// The point moved onto the plane of m (along its normal through its first point).
Vec3 ontoPlane(const Measurement& m, Vec3 p) {
    return m.points.empty() ? p : p - m.normal * dot(p - m.points[0], m.normal);
}

}  // namespace

SliceView::SliceView(SliceOrientation orientation, QWidget* parent)
    : QWidget(parent), orientation_(orientation) {
    setObjectName(QString("slice-%1").arg(orientationName(orientation)));
    setMinimumSize(120, 120);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
    setMouseTracking(true);  // the readout under the cursor
    setFocusPolicy(Qt::ClickFocus);
}

void SliceView::setStudy(std::shared_ptr<const Study> study) {
    study_ = std::move(study);
    edit_.reset();
    cursor_.reset();
    if (study_) {
        focus_ = study_->volume.grid.centerLps();
        hasFocus_ = true;
    }
    setSegmentStyles(study_ && study_->labels ? study_->labels->segments : std::vector<Segment>{});
}

void SliceView::setStudySegments(std::shared_ptr<const Study> study) {
    study_ = std::move(study);
    rebuild();
}

void SliceView::setInput(SliceInput* input) {
    input_ = input;
    update();
}

void SliceView::setMaskOverlay(const SliceMaskOverlay& overlay) {
    maskOverlay_ = overlay;
    rebuild();
}

void SliceView::setSegmentStyles(const std::vector<Segment>& segments) {
    segments_ = segments;
    rebuild();
}

void SliceView::setFocusPoint(Vec3 lps) {
    focus_ = lps;
    hasFocus_ = true;
    rebuild();
}

void SliceView::setObliqueAxes(Vec3 normal, Vec3 right, Vec3 down) {
    if (normal == obliqueNormal_ && right == obliqueRight_ && down == obliqueDown_)
        return;
    obliqueNormal_ = normal;
    obliqueRight_ = right;
    obliqueDown_ = down;
    if (orientation_ == SliceOrientation::Oblique && !free_)
        rebuild();
}

void SliceView::setFreeOblique(const std::optional<ObliqueAxes>& axes) {
    if (axes == free_)
        return;
    const bool was = free_.has_value();
    free_ = axes;
    if (orientation_ == SliceOrientation::Oblique)
        rebuild();
    if (was != free_.has_value())
        emit obliqueFreeChanged(free_.has_value());
}

SlicePlane SliceView::obliqueFitted(const Grid& grid, int w, int h) const {
    if (free_)
        return makeObliquePlane(focus_, free_->normal, free_->right, free_->down(), grid, w, h);
    return makeObliquePlane(focus_, obliqueNormal_, obliqueRight_, obliqueDown_, grid, w, h);
}

std::array<QPointF, 4> SliceView::obliqueHandles() const {
    const auto c = plane().pixelOf(focus_);
    const double r = 0.3 * std::min(width(), height()), edge = kHandlePx + 2;
    // On the crosshair's lines, kept inside the view when the focus point lies outside it.
    const double x = std::clamp(c[0] + 0.5, edge, std::max(edge, width() - edge));
    const double y = std::clamp(c[1] + 0.5, edge, std::max(edge, height() - edge));
    return {QPointF(width() / 2.0 - r, y), QPointF(width() / 2.0 + r, y),
            QPointF(x, height() / 2.0 - r), QPointF(x, height() / 2.0 + r)};
}

int SliceView::obliqueHandleAt(QPointF pos) const {
    if (orientation_ != SliceOrientation::Oblique || !hasFocus_ || !study_)
        return -1;
    const auto handles = obliqueHandles();
    for (int i = 0; i < 4; ++i) {
        const QPointF d = pos - handles[std::size_t(i)];
        if (std::hypot(d.x(), d.y()) <= kHandlePx + 2)
            return i;
    }
    return -1;
}

void SliceView::drawObliqueHandles(QPainter& painter) const {
    painter.save();
    painter.setRenderHint(QPainter::Antialiasing);
    painter.setPen(QPen(QColor(0, 0, 0, 200), 1.5));
    painter.setBrush(free_ ? QColor(255, 150, 40) : QColor(80, 220, 80));
    for (const QPointF& h : obliqueHandles())
        painter.drawEllipse(h, 5.0, 5.0);
    painter.restore();
}

void SliceView::setWindowLevel(double window, double level) {
    // Within the ranges a session keeps (app/common/SettingsSchema.h), so a saved view reopens.
    const SettingRange& w = settingRange(Setting::SliceWindow);
    const SettingRange& l = settingRange(Setting::SliceLevel);
    window_ = std::clamp(window, w.min, w.max);
    level_ = std::clamp(level, l.min, l.max);
    rebuild();
}

void SliceView::setSlab(const Slab& slab) {
    const Slab s{std::clamp(slab.thicknessMm, 0.0, kMaxSlabMm), slab.mode};
    if (s == slab_)
        return;
    slab_ = s;
    rebuild();
}

void SliceView::setOverlay(double opacity, bool outline) {
    overlayOpacity_ = std::clamp(opacity, 0.0, 1.0);
    overlayOutline_ = outline;
    rebuild();
}

void SliceView::setMeasurements(MeasurementStore* store) {
    store_ = store;
    connect(store_, &MeasurementStore::changed, this, qOverload<>(&QWidget::update));
}

void SliceView::setTool(SliceTool tool) {
    tool_ = tool;
    edit_.reset();
    setCursor(tool == SliceTool::Navigate ? Qt::ArrowCursor : Qt::CrossCursor);
    update();
}

void SliceView::setZoomPan(double zoom, double panRightMm, double panDownMm) {
    zoom_ = std::clamp(zoom, kSliceZoomMin, kSliceZoomMax);
    panRightMm_ = panRightMm;
    panDownMm_ = panDownMm;
    rebuild();
    emit zoomPanChanged();
}

void SliceView::zoomAbout(QPointF pixel, double factor) {
    const Vec3 before = lpsAtMouse(pixel);
    zoom_ = std::clamp(zoom_ * factor, kSliceZoomMin, kSliceZoomMax);
    const Vec3 after = lpsAtMouse(pixel);  // at the new zoom, the old pan
    const SlicePlane p = plane();
    setZoomPan(zoom_, panRightMm_ + dot(before - after, p.right),
               panDownMm_ + dot(before - after, p.down));
}

SlicePlane SliceView::plane() const {
    const Grid g = study_ ? study_->volume.grid : Grid{};
    const SlicePlane fitted = orientation_ == SliceOrientation::Oblique
                                  ? obliqueFitted(g, width(), height())
                                  : makeSlicePlane(orientation_, focus_, g, width(), height());
    const SlicePlane p = zoomedPlane(fitted, zoom_, panRightMm_, panDownMm_);
    return study_ ? snappedToSlice(p, g) : p;
}

Vec3 SliceView::lpsAtMouse(QPointF pos) const {
    return plane().lpsAt(pos.x() - 0.5, pos.y() - 0.5);  // lpsAt takes pixel indices
}

QPointF SliceView::pixelOf(const SlicePlane& p, Vec3 lps) const {
    const auto c = p.pixelOf(lps);
    return {c[0] + 0.5, c[1] + 0.5};
}

double SliceView::sliceTilt() const {
    return orientation_ == SliceOrientation::Oblique ? kOnSliceTiltDeg : kSliceNumberTiltDeg;
}

SliceReadout SliceView::readoutAt(QPointF pos) const {
    SliceReadout r;
    if (!study_)
        return r;
    const Grid& g = study_->volume.grid;
    const SlicePlane p = plane();
    r.lps = p.lpsAt(pos.x() - 0.5, pos.y() - 0.5);
    r.slice = sliceIndexOf(p, g, sliceTilt());
    const Vec3 idx = g.lpsToIndex(r.lps);
    r.inside = true;
    for (int a = 0; a < 3; ++a) {
        r.voxel[std::size_t(a)] = int(std::lround(idx[a]));
        r.inside = r.inside && r.voxel[std::size_t(a)] >= 0 && r.voxel[std::size_t(a)] < g.dims[a];
    }
    r.noData = r.inside && inNoData(noDataSlabs(study_->volume), r.lps);
    if (r.inside && !r.noData)
        r.hu = study_->volume.at(r.voxel[0], r.voxel[1], r.voxel[2]);
    if (r.inside && r.slice.axis >= 0)  // on a tilted grid the slice under the cursor
        r.slice.index = r.voxel[std::size_t(r.slice.axis)];
    return r;
}

QString SliceView::readoutText(const SliceReadout& r) const {
    const QString lps = QString("LPS %1, %2, %3 mm")
                            .arg(r.lps.x, 0, 'f', 1)
                            .arg(r.lps.y, 0, 'f', 1)
                            .arg(r.lps.z, 0, 'f', 1);
    const QString slice = r.slice.axis >= 0
                              ? QString("slice %1/%2").arg(r.slice.index + 1).arg(r.slice.count)
                              : QString("oblique");
    const bool ct = !study_ || showsHounsfield(study_->volume);
    if (!r.inside)
        return QString("%1: outside the volume  %2").arg(viewTitle(orientation_), lps);
    if (r.noData)
        return QString("%1: no data (no slices here)  %2").arg(viewTitle(orientation_), lps);
    return QString("%1: %2 %3  %4  voxel %5, %6, %7  %8")
        .arg(viewTitle(orientation_))
        .arg(ct ? "HU" : "value")
        .arg(r.hu)
        .arg(lps)
        .arg(r.voxel[0])
        .arg(r.voxel[1])
        .arg(r.voxel[2])
        .arg(slice);
}

QString SliceView::headerText() const {
    const SliceIndex s =
        study_ ? sliceIndexOf(plane(), study_->volume.grid, sliceTilt()) : SliceIndex{};
    QString title = viewTitle(orientation_);
    if (free_ && orientation_ == SliceOrientation::Oblique)
        title += " (free)";
    if (s.axis >= 0)
        title += QString("  %1/%2").arg(s.index + 1).arg(s.count);
    if (slab_.thick())
        title += "  " + QString::fromStdString(slabText(slab_));
    title += QString("  W %1 L %2").arg(window_, 0, 'f', 0).arg(level_, 0, 'f', 0);
    if (std::abs(zoom_ - 1) > 1e-9)
        title += QString("  %1x").arg(zoom_, 0, 'f', 2);
    return title;
}

void SliceView::rebuild() {
    if (!isVisible()) {  // drawn when shown: hidden views of other layouts cost nothing
        dirty_ = true;
        return;
    }
    dirty_ = false;
    image_ = QImage();
    noDataRect_ = QRectF();
    if (!study_ || width() < 2 || height() < 2) {
        update();
        return;
    }
    // In physical pixels (sharp on HiDPI screens); the same region as plane() in logical ones.
    const double dpr = devicePixelRatioF();
    const Grid& grid = study_->volume.grid;
    const int w = int(width() * dpr), h = int(height() * dpr);
    const SlicePlane fitted = orientation_ == SliceOrientation::Oblique
                                  ? obliqueFitted(grid, w, h)
                                  : makeSlicePlane(orientation_, focus_, grid, w, h);
    const SlicePlane p = snappedToSlice(zoomedPlane(fitted, zoom_, panRightMm_, panDownMm_), grid);
    const LabelMap* labels = study_->labels ? &*study_->labels : nullptr;
    const seg::BitMask* mask =
        maskOverlay_.mask && maskOverlay_.mask->dims() == grid.dims ? maskOverlay_.mask : nullptr;
    // The reslicing is the CLI's too (app/common/SliceImage.h): the same pixels in both.
    const SliceSamples samples = sampleSlice(study_->volume, p, slab_);
    render::RgbaImage rgba = sliceGreyImage(samples, window_, level_, std::max(int(6 * dpr), 1));
    if (samples.noDataX1 >= samples.noDataX0)
        noDataRect_ = QRectF(samples.noDataX0 / dpr, samples.noDataY0 / dpr,
                             (samples.noDataX1 - samples.noDataX0 + 1) / dpr,
                             (samples.noDataY1 - samples.noDataY0 + 1) / dpr);
    if (labels && overlayOpacity_ > 0 && !segments_.empty()) {
        // The segment the mask overlay stands for is drawn by the mask alone.
        std::vector<int> labelAt =
            sliceLabelValues(*labels, p, mask ? maskOverlay_.replacesLabel : 0);
        for (std::size_t i = 0; i < labelAt.size(); ++i)
            if (samples.kind[i] != SliceSample::Data)
                labelAt[i] = 0;  // no colour over no data or outside
        overlaySegments(rgba, labelAt, segments_, overlayOpacity_, overlayOutline_);
    }
    image_ = QImage(p.width, p.height, QImage::Format_RGB32);
    image_.setDevicePixelRatio(dpr);
    for (int y = 0; y < h; ++y) {
        QRgb* row = reinterpret_cast<QRgb*>(image_.scanLine(y));
        for (int x = 0; x < w; ++x) {
            const uint8_t* c = rgba.at(x, y);
            row[x] = qRgb(c[0], c[1], c[2]);
        }
    }
    std::vector<uint8_t> maskAt(mask ? std::size_t(w) * std::size_t(h) : 0, 0);
    if (mask) {
        const Mat3 toIndex = inverse(grid.indexToLpsMatrix());
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const std::size_t at = std::size_t(y) * std::size_t(w) + std::size_t(x);
                if (samples.kind[at] != SliceSample::Data)
                    continue;
                const Vec3 idx = toIndex * (p.lpsAt(x, y) - grid.origin);
                const long i = std::lround(idx.x), j = std::lround(idx.y), k = std::lround(idx.z);
                if (i >= 0 && j >= 0 && k >= 0 && i < grid.dims[0] && j < grid.dims[1] &&
                    k < grid.dims[2])
                    maskAt[at] = mask->get(int(i), int(j), int(k)) ? 1 : 0;
            }
    }
    if (mask) {
        // The editor's mask whatever the label overlay's opacity: filled at half, its border
        // solid, so that the voxels a tool changes are seen.
        const std::array<uint8_t, 3>& colour = maskOverlay_.color;
        for (int y = 0; y < h; ++y) {
            QRgb* row = reinterpret_cast<QRgb*>(image_.scanLine(y));
            for (int x = 0; x < w; ++x) {
                if (!maskAt[std::size_t(y) * std::size_t(w) + std::size_t(x)])
                    continue;
                auto out = [&](int xx, int yy) {
                    return xx < 0 || yy < 0 || xx >= w || yy >= h ||
                           !maskAt[std::size_t(yy) * std::size_t(w) + std::size_t(xx)];
                };
                const bool border =
                    out(x - 1, y) || out(x + 1, y) || out(x, y - 1) || out(x, y + 1);
                const double t = border ? 0.9 : 0.45;
                const QRgb c = row[x];
                row[x] = qRgb(int((1 - t) * qRed(c) + t * colour[0]),
                              int((1 - t) * qGreen(c) + t * colour[1]),
                              int((1 - t) * qBlue(c) + t * colour[2]));
            }
        }
    }
    update();
}

void SliceView::drawMeasurement(QPainter& painter, const SlicePlane& p, const Measurement& m,
                                bool selected) const {
    const QColor colour = selected ? QColor(0, 230, 255) : QColor(255, 210, 0);
    painter.setPen(QPen(colour, selected ? 2 : 1.5));
    painter.setBrush(Qt::NoBrush);
    std::vector<QPointF> px;
    for (const Vec3& q : m.points)
        px.push_back(pixelOf(p, q));
    QPointF labelAt = px.empty() ? QPointF() : px[0];
    switch (m.kind) {
        case MeasurementKind::Length:
            if (px.size() == 2) {
                painter.drawLine(px[0], px[1]);
                labelAt = (px[0] + px[1]) / 2 + QPointF(8, 4);
            }
            break;
        case MeasurementKind::Angle:
            for (std::size_t i = 1; i < px.size(); ++i)
                painter.drawLine(px[i - 1], px[i]);
            if (px.size() >= 2)
                labelAt = px[1] + QPointF(10, 6);
            break;
        case MeasurementKind::Ellipse:
            if (px.size() == 3) {
                const QPointF a = px[1] - px[0], b = px[2] - px[0];
                painter.save();
                painter.translate(px[0]);
                painter.rotate(std::atan2(a.y(), a.x()) * 180 / M_PI);
                painter.drawEllipse(QPointF(0, 0), std::hypot(a.x(), a.y()),
                                    std::hypot(b.x(), b.y()));
                painter.restore();
                labelAt = px[0] + QPointF(-std::abs(a.x()) - std::abs(b.x()),
                                          std::abs(a.y()) + std::abs(b.y()) + 4);
            }
            break;
        case MeasurementKind::Polygon: {
            QPolygonF poly;
            for (const QPointF& q : px)
                poly << q;
            painter.drawPolygon(poly);
            const QRectF box = poly.boundingRect();
            labelAt = QPointF(box.left(), box.bottom() + 4);
            break;
        }
    }
    for (const QPointF& q : px)  // the handles
        painter.fillRect(QRectF(q.x() - 2.5, q.y() - 2.5, 5, 5), colour);
    if (study_ && m.points.size() >= (m.kind == MeasurementKind::Length ? 2u : 3u)) {
        // A ROI's figures on two lines (mean and SD; min, max and area), to fit small views.
        const QString text =
            QString::fromStdString(figuresText(m, study_->volume)).replace("  min", "\nmin");
        const QSizeF room = labelSize(painter.fontMetrics(), text);
        labelAt.setX(std::clamp(labelAt.x(), 2.0, std::max(2.0, width() - room.width() - 2.0)));
        labelAt.setY(std::clamp(labelAt.y(), 2.0, std::max(2.0, height() - room.height() - 2.0)));
        drawLabel(painter, labelAt, text, colour);
    }
}

void SliceView::paintEvent(QPaintEvent*) {
    QPainter painter(this);
    painter.fillRect(rect(), Qt::black);
    if (image_.isNull())
        return;
    painter.drawImage(0, 0, image_);
    const SlicePlane p = plane();
    if (hasFocus_) {  // the crosshair at the focus point
        const auto c = p.pixelOf(focus_);
        painter.setPen(QPen(QColor(80, 220, 80, 160), 1));
        painter.drawLine(QPointF(0, c[1] + 0.5), QPointF(width(), c[1] + 0.5));
        painter.drawLine(QPointF(c[0] + 0.5, 0), QPointF(c[0] + 0.5, height()));
    }
    if (orientation_ == SliceOrientation::Oblique && hasFocus_)
        drawObliqueHandles(painter);
    painter.setRenderHint(QPainter::Antialiasing);
    if (store_ && study_) {
        const auto& list = store_->list();
        for (std::size_t i = 0; i < list.size(); ++i) {
            if (edit_ && edit_->index == int(i))
                continue;  // drawn as it is being moved, below
            if (liesOn(list[i], p, study_->volume.grid))
                drawMeasurement(painter, p, list[i], int(i) == store_->selected());
        }
    }
    if (edit_)
        drawMeasurement(painter, p, edit_->m, true);
    if (input_)
        input_->slicePaint(*this, painter);
    painter.setRenderHint(QPainter::Antialiasing, false);
    for (const SliceText& t : overlayTexts())
        drawOutlined(painter, t);
}

QStringList SliceView::readoutLines() const {
    QStringList lines;
    if (!cursor_ || !study_)
        return lines;
    const SliceReadout& r = *cursor_;
    if (r.inside && r.noData) {
        lines << QString("no data (no slices here)");
    } else if (r.inside) {
        lines << QString("%1 %2").arg(showsHounsfield(study_->volume) ? "HU" : "Value").arg(r.hu)
              << QString("voxel %1, %2, %3").arg(r.voxel[0]).arg(r.voxel[1]).arg(r.voxel[2]);
    }
    lines << QString("LPS %1, %2, %3 mm")
                 .arg(r.lps.x, 0, 'f', 1)
                 .arg(r.lps.y, 0, 'f', 1)
                 .arg(r.lps.z, 0, 'f', 1);
    return lines;
}

std::vector<SliceView::SliceText> SliceView::overlayTexts() const {
    std::vector<SliceText> placed;
    if (image_.isNull())
        return placed;
    QFont plain = font(), bold = font();
    plain.setBold(false);
    bold.setBold(true);
    const QRectF view = rect();
    const double m = 6;
    // Each text is fixed where it belongs unless it would cover one placed before it; then it
    // moves (down from the top, up from the bottom) past what it would cover, and a text that
    // then leaves the view is not drawn: texts never cover one another, whatever the view's size.
    auto place = [&](SliceText t, double step) {
        const QFontMetricsF fm(t.font);
        const QStringList lines = t.text.split('\n');
        double w = 0;
        for (const QString& line : lines)
            w = std::max(w, fm.horizontalAdvance(line));
        const QSizeF size(w + 2 * kOutlinePx, lines.size() * fm.height() + 2 * kOutlinePx);
        QPointF at = t.rect.topLeft();
        if (t.align & Qt::AlignHCenter)
            at.setX(t.rect.center().x() - size.width() / 2);
        else if (t.align & Qt::AlignRight)
            at.setX(t.rect.right() - size.width());
        if (t.align & Qt::AlignVCenter)
            at.setY(t.rect.center().y() - size.height() / 2);
        else if (t.align & Qt::AlignBottom)
            at.setY(t.rect.bottom() - size.height());
        t.rect = QRectF(at, size);
        for (int tries = 0; tries < 16; ++tries) {
            const auto covered =
                std::find_if(placed.begin(), placed.end(), [&](const SliceText& o) {
                    return o.rect.adjusted(-2, -2, 2, 2).intersects(t.rect);
                });
            if (covered == placed.end())
                break;
            t.rect.moveTop(step > 0 ? covered->rect.bottom() + 3
                                    : covered->rect.top() - 3 - t.rect.height());
        }
        const bool clear = std::none_of(placed.begin(), placed.end(), [&](const SliceText& o) {
            return o.rect.intersects(t.rect);
        });
        if (clear && view.contains(t.rect))
            placed.push_back(t);
    };
    // Orientation letters only where the file said how the patient lies.
    if (!study_ || study_->volume.orientationKnown) {
        const auto letters = plane().edgeLetters();
        const QColor yellow(255, 220, 0);
        const double w = view.width(), h = view.height();
        place({QRectF(m, 0, w / 2, h), QString::fromStdString(letters[0]), yellow, bold,
               Qt::AlignLeft | Qt::AlignVCenter},
              1);
        place({QRectF(w / 2, 0, w / 2 - m, h), QString::fromStdString(letters[1]), yellow, bold,
               Qt::AlignRight | Qt::AlignVCenter},
              1);
        place({QRectF(0, m, w, 0), QString::fromStdString(letters[2]), yellow, bold,
               Qt::AlignHCenter | Qt::AlignTop},
              1);
        place({QRectF(0, 0, w, h - m), QString::fromStdString(letters[3]), yellow, bold,
               Qt::AlignHCenter | Qt::AlignBottom},
              -1);
    }
    const double room = view.width() - 2 * m - 2 * kOutlinePx;
    const QFontMetricsF fm(plain);
    // A header too wide for the view goes on two lines (the view and slice; window, level and
    // zoom) before anything of it is cut.
    QString header = headerText();
    if (fm.horizontalAdvance(header) > room)
        header.replace("  W ", "\nW ");
    QStringList headerLines = header.split('\n');
    for (QString& line : headerLines)
        line = fm.elidedText(line, Qt::ElideRight, room);
    place({QRectF(m, m, 0, 0), headerLines.join('\n'), QColor(235, 235, 235), plain,
           Qt::AlignLeft | Qt::AlignTop},
          1);
    QStringList lines = readoutLines();
    for (QString& line : lines)
        line = fm.elidedText(line, Qt::ElideRight, room);
    if (!lines.isEmpty())
        place({QRectF(m, 0, 0, view.height() - m), lines.join('\n'), QColor(140, 230, 255), plain,
               Qt::AlignLeft | Qt::AlignBottom},
              -1);
    if (!noDataRect_.isEmpty())  // the hatched stretch says what it is
        place({noDataRect_, "no data", QColor(255, 170, 150), plain, Qt::AlignCenter}, 1);
    return placed;
}

std::vector<QRectF> SliceView::textRects() const {
    std::vector<QRectF> rects;
    for (const SliceText& t : overlayTexts())
        rects.push_back(t.rect);
    return rects;
}

void SliceView::drawOutlined(QPainter& painter, const SliceText& t) const {
    // A dark outline round every glyph: legible on a bright lung field as on air.
    const QFontMetricsF fm(t.font);
    QPainterPath path;
    double y = t.rect.top() + kOutlinePx + fm.ascent();
    for (const QString& line : t.text.split('\n')) {
        double x = t.rect.left() + kOutlinePx;
        if (t.align & Qt::AlignHCenter)
            x = t.rect.center().x() - fm.horizontalAdvance(line) / 2;
        else if (t.align & Qt::AlignRight)
            x = t.rect.right() - kOutlinePx - fm.horizontalAdvance(line);
        path.addText(QPointF(x, y), t.font, line);
        y += fm.height();
    }
    painter.save();
    painter.setRenderHint(QPainter::Antialiasing);
    painter.strokePath(path, QPen(QColor(0, 0, 0, 220), 2 * kOutlinePx, Qt::SolidLine, Qt::RoundCap,
                                  Qt::RoundJoin));
    painter.fillPath(path, t.colour);
    painter.restore();
}

void SliceView::resizeEvent(QResizeEvent*) {
    rebuild();
}

void SliceView::showEvent(QShowEvent*) {
    if (dirty_)
        rebuild();
}

std::optional<std::pair<int, int>> SliceView::hit(QPointF pos) const {
    if (!store_ || !study_)
        return std::nullopt;
    const SlicePlane p = plane();
    const auto& list = store_->list();
    // Handles first, then (with Navigate, so that a tool can draw over another measurement)
    // bodies.
    for (int pass = 0; pass < (tool_ == SliceTool::Navigate ? 2 : 1); ++pass)
        for (int i = int(list.size()) - 1; i >= 0; --i) {
            const Measurement& m = list[std::size_t(i)];
            if (!liesOn(m, p, study_->volume.grid))
                continue;
            std::vector<QPointF> px;
            for (const Vec3& q : m.points)
                px.push_back(pixelOf(p, q));
            if (pass == 0) {
                for (std::size_t k = 0; k < px.size(); ++k)
                    if (std::hypot(px[k].x() - pos.x(), px[k].y() - pos.y()) <= kHandlePx)
                        return std::pair{i, int(k)};
                continue;
            }
            bool on = false;
            if (m.kind == MeasurementKind::Length || m.kind == MeasurementKind::Angle) {
                for (std::size_t k = 1; k < px.size(); ++k)
                    on = on || distanceToSegment(pos, px[k - 1], px[k]) <= kHandlePx;
            } else {
                on = roiContains(m, lpsAtMouse(pos));
            }
            if (on)
                return std::pair{i, -1};
        }
    return std::nullopt;
}

Measurement SliceView::newMeasurement(MeasurementKind kind, Vec3 at) const {
    Measurement m;
    m.kind = kind;
    m.view = orientation_;
    m.normal = plane().normal;
    m.points = {at, at};
    if (kind == MeasurementKind::Ellipse)
        m.points.push_back(at);
    return m;
}

void SliceView::dragEdit(Vec3 lps) {
    Edit& e = *edit_;
    Measurement& m = e.m;
    const Vec3 at = ontoPlane(m, lps);
    if (e.index >= 0) {  // moving a stored one
        if (e.point < 0 || (m.kind == MeasurementKind::Ellipse && e.point == 0)) {
            const Vec3 d = at - ontoPlane(m, e.grabbedAt);
            for (std::size_t k = 0; k < m.points.size(); ++k)
                m.points[k] = e.start.points[k] + d;
        } else if (m.kind == MeasurementKind::Ellipse) {
            // One semi-axis follows the mouse; the other keeps its length, perpendicular to it.
            const std::size_t moved = std::size_t(e.point), kept = 3 - moved;
            const Vec3 c = m.points[0], axis = at - c;
            if (length(axis) < 1e-6)
                return;
            const Vec3 old = e.start.points[kept] - c;
            Vec3 perp = normalize(cross(m.normal, axis));
            if (dot(perp, old) < 0)
                perp = -perp;
            m.points[moved] = at;
            m.points[kept] = c + perp * length(old);
        } else {
            m.points[std::size_t(e.point)] = at;
        }
        if (store_)
            store_->replace(e.index, m);
        return;
    }
    if (m.kind == MeasurementKind::Ellipse) {  // a new one: drawn corner to corner
        const SlicePlane p = plane();
        const Vec3 d = at - e.grabbedAt;
        const Vec3 c = e.grabbedAt + d * 0.5;
        m.points = {c, c + p.right * (dot(d, p.right) / 2), c + p.down * (dot(d, p.down) / 2)};
    } else {
        m.points.back() = at;
    }
}

void SliceView::finishEdit() {
    if (!edit_)
        return;
    Edit e = *std::exchange(edit_, std::nullopt);
    if (e.index >= 0 || !store_) {
        update();
        return;
    }
    Measurement& m = e.m;
    const double mm = plane().mmPerPixel;
    bool ok = true;
    if (m.kind == MeasurementKind::Length)
        ok = lengthMm(m) >= 2 * mm;
    else if (m.kind == MeasurementKind::Ellipse)
        ok = length(m.points[1] - m.points[0]) >= 1.5 * mm &&
             length(m.points[2] - m.points[0]) >= 1.5 * mm;
    else if (m.kind == MeasurementKind::Angle)
        ok = m.points.size() == 3;
    else if (m.kind == MeasurementKind::Polygon) {
        m.points.pop_back();  // the point that followed the mouse
        ok = m.points.size() >= 3 && areaMm2(m) > mm * mm;
    }
    if (ok)
        store_->add(m);
    update();
}

void SliceView::mousePressEvent(QMouseEvent* e) {
    if (!study_)
        return;
    const QPointF pos = e->position();
    if (e->button() == Qt::LeftButton) {
        if (const int h = obliqueHandleAt(pos); h >= 0) {
            const SlicePlane p = plane();
            const auto c = p.pixelOf(focus_);
            const bool inPlane = e->modifiers() & Qt::ShiftModifier;
            turning_ =
                Turning{h, pos, QPointF(c[0] + 0.5, c[1] + 0.5), {p.normal, p.right}, inPlane};
            return;
        }
    }
    if (e->button() == Qt::MiddleButton ||
        (e->button() == Qt::LeftButton && (e->modifiers() & Qt::ShiftModifier))) {
        panning_ = true;
        dragFrom_ = pos.toPoint();
        return;
    }
    if (e->button() == Qt::RightButton) {
        dragFrom_ = pos.toPoint();
        dragWindow_ = window_;
        dragLevel_ = level_;
        return;
    }
    if (e->button() != Qt::LeftButton)
        return;
    if (input_ && input_->slicePress(*this, pos)) {
        update();
        return;
    }
    const Vec3 lps = lpsAtMouse(pos);
    // An angle or polygon being placed: this click fixes its point.
    if (edit_ && edit_->index < 0 &&
        (edit_->m.kind == MeasurementKind::Angle || edit_->m.kind == MeasurementKind::Polygon)) {
        Measurement& m = edit_->m;
        const QPointF first = pixelOf(plane(), m.points.front());
        if (m.kind == MeasurementKind::Polygon && m.points.size() >= 4 &&
            std::hypot(first.x() - pos.x(), first.y() - pos.y()) <= kHandlePx) {
            finishEdit();  // back at its first point: closed
            return;
        }
        m.points.back() = ontoPlane(m, lps);
        if (m.kind == MeasurementKind::Angle && m.points.size() == 3) {
            finishEdit();
            return;
        }
        m.points.push_back(m.points.back());
        update();
        return;
    }
    if (const auto h = hit(pos)) {
        store_->select(h->first);
        const Measurement& m = store_->list()[std::size_t(h->first)];
        edit_ = Edit{m, h->first, h->second, lps, m};
        update();
        return;
    }
    if (store_)
        store_->select(-1);
    switch (tool_) {
        case SliceTool::Navigate:
            setFocusPoint(lps);
            emit focusPicked(lps);
            break;
        case SliceTool::Length:
            edit_ = Edit{newMeasurement(MeasurementKind::Length, lps), -1, -1, lps, {}};
            break;
        case SliceTool::Angle:
            edit_ = Edit{newMeasurement(MeasurementKind::Angle, lps), -1, -1, lps, {}};
            break;
        case SliceTool::Ellipse:
            edit_ = Edit{newMeasurement(MeasurementKind::Ellipse, lps), -1, -1, lps, {}};
            break;
        case SliceTool::Polygon:
            edit_ = Edit{newMeasurement(MeasurementKind::Polygon, lps), -1, -1, lps, {}};
            break;
    }
    update();
}

void SliceView::mouseMoveEvent(QMouseEvent* e) {
    if (!study_)
        return;
    const QPointF pos = e->position();
    if (turning_) {
        const Turning& t = *turning_;
        const QPointF d = pos - t.from;
        constexpr double kRadPerDeg = 3.14159265358979323846 / 180;
        if (d.isNull()) {
            // a press on a handle alone leaves the plane as it is
        } else if (t.inPlane) {
            // The anatomy under the handle follows the mouse round the focus point: the axes turn
            // the other way.
            const QPointF a = t.from - t.centre, b = pos - t.centre;
            setFreeOblique(turned(t.start, ObliqueTurn::InPlane,
                                  -(std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x()))));
        } else if (t.handle < 2) {  // the horizontal line's handles: about the vertical axis
            setFreeOblique(
                turned(t.start, ObliqueTurn::AboutDown, -d.x() * kTiltDegPerPx * kRadPerDeg));
        } else {
            setFreeOblique(
                turned(t.start, ObliqueTurn::AboutRight, -d.y() * kTiltDegPerPx * kRadPerDeg));
        }
    } else if (panning_) {
        const QPoint d = pos.toPoint() - dragFrom_;
        dragFrom_ = pos.toPoint();
        const double mm = plane().mmPerPixel;  // the content follows the mouse
        setZoomPan(zoom_, panRightMm_ - d.x() * mm, panDownMm_ - d.y() * mm);
    } else if (e->buttons() & Qt::RightButton) {
        const QPoint d = pos.toPoint() - dragFrom_;
        setWindowLevel(dragWindow_ + 4.0 * d.x(), dragLevel_ - 2.0 * d.y());
        emit windowLevelChanged(window_, level_);
    } else if (input_ && input_->sliceMove(*this, pos, e->buttons() & Qt::LeftButton)) {
        // the editor's stroke
    } else if (edit_) {
        dragEdit(lpsAtMouse(pos));
    }
    cursor_ = readoutAt(pos);
    emit cursorText(readoutText(*cursor_));
    update();
}

void SliceView::mouseReleaseEvent(QMouseEvent* e) {
    if (e->button() == Qt::LeftButton && turning_) {
        turning_.reset();
        return;
    }
    if (e->button() == Qt::MiddleButton || (e->button() == Qt::LeftButton && panning_)) {
        panning_ = false;
        return;
    }
    if (e->button() == Qt::LeftButton && input_ && input_->sliceRelease(*this, e->position())) {
        update();
        return;
    }
    if (e->button() != Qt::LeftButton || !edit_)
        return;
    if (edit_->index >= 0 || edit_->m.kind == MeasurementKind::Length ||
        edit_->m.kind == MeasurementKind::Ellipse)
        finishEdit();  // a drag ends with the button; angles and polygons go by clicks
}

void SliceView::mouseDoubleClickEvent(QMouseEvent* e) {
    if (e->button() != Qt::LeftButton)
        return;
    if (obliqueHandleAt(e->position()) >= 0) {  // back to facing the 3D view
        turning_.reset();
        followCamera();
        return;
    }
    if (input_ && !(e->modifiers() & Qt::ShiftModifier) && input_->slicePress(*this, e->position()))
        return;  // a second dab or seed, not a zoom reset
    if (edit_ && edit_->index < 0 && edit_->m.kind == MeasurementKind::Polygon) {
        // The press before it placed a point at the same place: that one ends the polygon.
        edit_->m.points.pop_back();
        edit_->m.points.push_back(edit_->m.points.back());
        finishEdit();
        return;
    }
    if (!edit_)
        resetZoomPan();
}

void SliceView::stepSlices(int steps) {
    if (!study_)
        return;
    const SlicePlane p = plane();
    const Vec3 moved = focus_ + p.normal * (steps * sliceStepMm(study_->volume.grid, p.normal));
    setFocusPoint(moved);
    emit focusPicked(moved);
}

void SliceView::advanceSlice() {
    if (!study_)
        return;
    const SlicePlane p = plane();
    const double step = sliceStepMm(study_->volume.grid, p.normal);
    const auto [first, last] = extentAlong(study_->volume.grid, p.normal);
    const double at = dot(p.centre, p.normal);
    // Past the last slice: the first again.
    const double to = at + step > last + step / 2 ? first : at + step;
    const Vec3 moved = focus_ + p.normal * (to - dot(focus_, p.normal));
    setFocusPoint(moved);
    emit focusPicked(moved);
}

void SliceView::wheelEvent(QWheelEvent* e) {
    if (!study_ || e->angleDelta().y() == 0)
        return;
    if (e->modifiers() & Qt::ControlModifier)
        zoomAbout(e->position(), std::pow(1.2, e->angleDelta().y() / 120.0));
    else
        stepSlices(e->angleDelta().y() > 0 ? 1 : -1);
}

void SliceView::keyPressEvent(QKeyEvent* e) {
    switch (e->key()) {
        case Qt::Key_Up:
        case Qt::Key_PageUp:
            stepSlices(1);
            return;
        case Qt::Key_Down:
        case Qt::Key_PageDown:
            stepSlices(-1);
            return;
        case Qt::Key_Delete:
        case Qt::Key_Backspace:
            if (store_ && store_->selected() >= 0) {
                edit_.reset();
                store_->remove(store_->selected());
            }
            return;
        case Qt::Key_Escape:
            edit_.reset();
            update();
            return;
        case Qt::Key_Return:
        case Qt::Key_Enter:
            if (edit_ && edit_->index < 0 && edit_->m.kind == MeasurementKind::Polygon)
                finishEdit();
            return;
        default:
            QWidget::keyPressEvent(e);
    }
}

void SliceView::leaveEvent(QEvent*) {
    if (input_)
        input_->sliceLeave(*this);
    cursor_.reset();
    update();
}

}  // namespace clearview::app
