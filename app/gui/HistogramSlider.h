// An HU slider drawn over the volume's histogram (log counts), so that the iso-value of a surface
// can be put where the tissue it should follow lies: air, fat, soft tissue, contrast, bone.
#pragma once

#include <QWidget>

#include <vector>

#include "core/Volume.h"

namespace clearview::app {

class HistogramSlider : public QWidget {
    Q_OBJECT
  public:
    explicit HistogramSlider(QWidget* parent = nullptr);

    void setVolume(const Volume* volume);  // null: an empty histogram
    void setValue(double hu);
    double value() const { return value_; }
    double minimum() const { return lo_; }
    double maximum() const { return hi_; }
    // The HU under a horizontal widget position, and back.
    double huAt(double x) const;
    double xOf(double hu) const;

  signals:
    void valueChanged(double hu);

  protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    QSize sizeHint() const override { return {220, 48}; }

  private:
    std::vector<double> bins_;  // log(1 + count) per bin over [lo_, hi_]
    double lo_ = -1024, hi_ = 3071, value_ = 0;
};

}  // namespace clearview::app
