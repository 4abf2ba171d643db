// One 2D slice view (axial, coronal or sagittal) through the 3D focus point: the CT in a window
// and level, the label map as a translucent overlay, a crosshair at the focus point and the
// orientation letters at the edges. Left click sets the focus point there; the wheel steps the
// plane along its normal; right-drag changes window (horizontal) and level (vertical).
#pragma once

#include <QImage>
#include <QWidget>

#include <memory>
#include <vector>

#include "app/common/SlicePlane.h"
#include "app/common/Study.h"

namespace cv::app {

class SliceView : public QWidget {
    Q_OBJECT
  public:
    SliceView(SliceOrientation orientation, QWidget* parent = nullptr);

    void setStudy(std::shared_ptr<const Study> study);
    void setFocusPoint(Vec3 lps);  // the plane passes through it; the crosshair marks it
    void setWindowLevel(double window, double level);
    double window() const { return window_; }
    double level() const { return level_; }
    SlicePlane plane() const;
    const QImage& image() const { return image_; }  // the last slice drawn (for tests)

  signals:
    void focusPicked(const cv::Vec3& lps);
    void windowLevelChanged(double window, double level);

  protected:
    void paintEvent(QPaintEvent*) override;
    void resizeEvent(QResizeEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;

  private:
    void rebuild();

    SliceOrientation orientation_;
    std::shared_ptr<const Study> study_;
    std::vector<const Segment*> segmentOf_;  // by label value, from the study's segment table
    Vec3 focus_;
    bool hasFocus_ = false;
    double window_ = 400, level_ = 40;
    QImage image_;
    QPoint dragFrom_;
    double dragWindow_ = 0, dragLevel_ = 0;
};

}  // namespace cv::app
