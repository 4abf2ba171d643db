#include "app/gui/HistogramSlider.h"

#include <QMouseEvent>
#include <QPainter>

#include <algorithm>
#include <cmath>

namespace clearview::app {

HistogramSlider::HistogramSlider(QWidget* parent) : QWidget(parent) {
    setMinimumHeight(40);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    setToolTip(
        "The volume's histogram (HU, counts on a log scale): click or drag to set the iso-value");
}

void HistogramSlider::setVolume(const Volume* v) {
    bins_.assign(256, 0);
    lo_ = -1024;
    hi_ = 3071;
    if (v && !v->voxels.empty()) {
        const auto [mn, mx] = std::minmax_element(v->voxels.begin(), v->voxels.end());
        lo_ = std::max(-1024.0, double(*mn));
        hi_ = std::min(3071.0, std::max(double(*mx), lo_ + 1));
        std::vector<std::size_t> counts(bins_.size(), 0);
        const double scale = double(bins_.size()) / (hi_ - lo_);
        for (std::size_t i = 0; i < v->voxels.size(); i += 7) {  // a sample is enough for the shape
            const double b = (v->voxels[i] - lo_) * scale;
            if (b >= 0 && b < double(bins_.size()))
                ++counts[std::size_t(b)];
        }
        for (std::size_t i = 0; i < bins_.size(); ++i)
            bins_[i] = std::log1p(double(counts[i]));
    }
    update();
}

void HistogramSlider::setValue(double hu) {
    value_ = hu;
    update();
}

double HistogramSlider::huAt(double x) const {
    const double t = std::clamp(x / std::max(1, width() - 1), 0.0, 1.0);
    return std::round(lo_ + t * (hi_ - lo_));
}

double HistogramSlider::xOf(double hu) const {
    return (hu - lo_) / (hi_ - lo_) * (width() - 1);
}

void HistogramSlider::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(30, 30, 34));
    const double peak =
        bins_.empty() ? 1 : std::max(1e-9, *std::max_element(bins_.begin(), bins_.end()));
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(120, 150, 190));
    const double bw = double(width()) / std::max<std::size_t>(1, bins_.size());
    for (std::size_t i = 0; i < bins_.size(); ++i) {
        const double h = bins_[i] / peak * (height() - 4);
        p.drawRect(QRectF(i * bw, height() - h, bw + 0.5, h));
    }
    const double x = xOf(value_);
    p.setPen(QPen(QColor(255, 200, 0), 2));
    p.drawLine(QPointF(x, 0), QPointF(x, height()));
    p.setPen(QColor(220, 220, 220));
    p.drawText(rect().adjusted(4, 2, -4, -2), Qt::AlignLeft | Qt::AlignTop, QString::number(lo_));
    p.drawText(rect().adjusted(4, 2, -4, -2), Qt::AlignRight | Qt::AlignTop, QString::number(hi_));
}

void HistogramSlider::mousePressEvent(QMouseEvent* e) {
    if (!isEnabled() || e->button() != Qt::LeftButton)
        return;
    value_ = huAt(e->position().x());
    update();
    emit valueChanged(value_);
}

void HistogramSlider::mouseMoveEvent(QMouseEvent* e) {
    if (!isEnabled() || !(e->buttons() & Qt::LeftButton))
        return;
    value_ = huAt(e->position().x());
    update();
    emit valueChanged(value_);
}

}  // namespace clearview::app
