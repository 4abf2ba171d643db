#include "app/gui/SliceView.h"

#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

#include "app/common/SettingsRanges.h"

namespace cv::app {

SliceView::SliceView(SliceOrientation orientation, QWidget* parent)
    : QWidget(parent), orientation_(orientation) {
    setMinimumSize(160, 160);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
    setMouseTracking(false);
}

void SliceView::setStudy(std::shared_ptr<const Study> study) {
    study_ = std::move(study);
    segmentOf_.clear();
    if (study_) {
        focus_ = study_->volume.grid.centerLps();
        hasFocus_ = true;
        if (study_->labels) {
            segmentOf_.assign(65536, nullptr);
            for (const Segment& s : study_->labels->segments)
                if (s.value > 0 && s.value < 65536)
                    segmentOf_[std::size_t(s.value)] = &s;
        }
    }
    rebuild();
}

void SliceView::setFocusPoint(Vec3 lps) {
    focus_ = lps;
    hasFocus_ = true;
    rebuild();
}

void SliceView::setWindowLevel(double window, double level) {
    // Within the ranges a session keeps (app/common/SettingsRanges.h), so a saved view reopens.
    const SettingRange& w = settingRange(Setting::SliceWindow);
    const SettingRange& l = settingRange(Setting::SliceLevel);
    window_ = std::clamp(window, w.min, w.max);
    level_ = std::clamp(level, l.min, l.max);
    rebuild();
}

SlicePlane SliceView::plane() const {
    const Grid g = study_ ? study_->volume.grid : Grid{};
    return makeSlicePlane(orientation_, focus_, g, width(), height());
}

void SliceView::rebuild() {
    image_ = QImage();
    if (!study_ || width() < 2 || height() < 2) {
        update();
        return;
    }
    // In physical pixels (sharp on HiDPI screens); the same region as plane() in logical ones.
    const double dpr = devicePixelRatioF();
    const SlicePlane p = makeSlicePlane(orientation_, focus_, study_->volume.grid,
                                        int(width() * dpr), int(height() * dpr));
    const Volume& v = study_->volume;
    const LabelMap* labels = study_->labels ? &*study_->labels : nullptr;
    image_ = QImage(p.width, p.height, QImage::Format_RGB32);
    image_.setDevicePixelRatio(dpr);
    const Mat3 toIndex = inverse(v.grid.indexToLpsMatrix());
    const Vec3 di = toIndex * (p.right * p.mmPerPixel);
    for (int y = 0; y < p.height; ++y) {
        QRgb* row = reinterpret_cast<QRgb*>(image_.scanLine(y));
        Vec3 idx = toIndex * (p.lpsAt(0, y) - v.grid.origin);
        for (int x = 0; x < p.width; ++x, idx = idx + di) {
            double hu = 0;
            if (!sampleTrilinear(v.grid, v.voxels, idx, hu)) {
                row[x] = qRgb(0, 0, 0);
                continue;
            }
            const int g = windowed(hu, window_, level_);
            int r = g, gg = g, b = g;
            if (labels) {
                const long i = std::lround(idx.x), j = std::lround(idx.y), k = std::lround(idx.z);
                if (i >= 0 && j >= 0 && k >= 0 && i < v.grid.dims[0] && j < v.grid.dims[1] &&
                    k < v.grid.dims[2]) {
                    const std::size_t n = v.grid.linearIndex(int(i), int(j), int(k));
                    int value = labels->labels[n];
                    for (std::size_t l = 0; value == 0 && l < labels->moreLayers.size(); ++l)
                        value = labels->moreLayers[l][n];
                    if (const Segment* s = segmentOf_[std::size_t(value)]) {  // 40 % label colour
                        r = int(0.6 * r + 0.4 * s->color[0]);
                        gg = int(0.6 * gg + 0.4 * s->color[1]);
                        b = int(0.6 * b + 0.4 * s->color[2]);
                    }
                }
            }
            row[x] = qRgb(r, gg, b);
        }
    }
    update();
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
        painter.setPen(QPen(QColor(80, 220, 80, 200), 1));
        painter.drawLine(QPointF(0, c[1] + 0.5), QPointF(width(), c[1] + 0.5));
        painter.drawLine(QPointF(c[0] + 0.5, 0), QPointF(c[0] + 0.5, height()));
    }
    painter.setPen(QColor(255, 220, 0));
    QFont f = painter.font();
    f.setBold(true);
    painter.setFont(f);
    const auto letters = p.edgeLetters();
    const int m = 6, fh = painter.fontMetrics().height();
    painter.drawText(QRect(m, 0, 40, height()), Qt::AlignLeft | Qt::AlignVCenter, letters[0]);
    painter.drawText(QRect(width() - 40 - m, 0, 40, height()), Qt::AlignRight | Qt::AlignVCenter,
                     letters[1]);
    painter.drawText(QRect(0, m, width(), fh), Qt::AlignHCenter | Qt::AlignTop, letters[2]);
    painter.drawText(QRect(0, height() - fh - m, width(), fh), Qt::AlignHCenter | Qt::AlignBottom,
                     letters[3]);
    static const char* names[] = {"Axial", "Coronal", "Sagittal"};
    painter.setPen(QColor(200, 200, 200));
    painter.drawText(QRect(m, m, width(), fh), Qt::AlignLeft | Qt::AlignTop,
                     QString("%1  W %2 L %3")
                         .arg(names[int(orientation_)])
                         .arg(window_, 0, 'f', 0)
                         .arg(level_, 0, 'f', 0));
}

void SliceView::resizeEvent(QResizeEvent*) {
    rebuild();
}

void SliceView::mousePressEvent(QMouseEvent* e) {
    if (!study_)
        return;
    if (e->button() == Qt::LeftButton) {
        const SlicePlane p = plane();
        const Vec3 lps = p.lpsAt(e->position().x() - 0.5, e->position().y() - 0.5);
        setFocusPoint(lps);
        emit focusPicked(lps);
    } else if (e->button() == Qt::RightButton) {
        dragFrom_ = e->position().toPoint();
        dragWindow_ = window_;
        dragLevel_ = level_;
    }
}

void SliceView::mouseMoveEvent(QMouseEvent* e) {
    if (!(e->buttons() & Qt::RightButton))
        return;
    const QPoint d = e->position().toPoint() - dragFrom_;
    setWindowLevel(dragWindow_ + 4.0 * d.x(), dragLevel_ - 2.0 * d.y());
    emit windowLevelChanged(window_, level_);
}

void SliceView::wheelEvent(QWheelEvent* e) {
    if (!study_)
        return;
    const SlicePlane p = plane();
    // One step: the voxel spacing along the normal.
    const Mat3 toIndex = inverse(study_->volume.grid.indexToLpsMatrix());
    const double step = 1.0 / std::max(1e-6, length(toIndex * p.normal));
    const Vec3 moved = focus_ + p.normal * (e->angleDelta().y() > 0 ? step : -step);
    setFocusPoint(moved);
    emit focusPicked(moved);
}

}  // namespace cv::app
