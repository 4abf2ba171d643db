// The Slices dock: axial, coronal and sagittal views through the 3D focus point, sharing one
// window/level (a preset list above them, or right-drag in any of them).
#pragma once

#include <QWidget>

#include <memory>
#include <optional>
#include <vector>

#include "app/common/Study.h"

namespace cv::app {

class SliceView;

class SliceDock : public QWidget {
    Q_OBJECT
  public:
    explicit SliceDock(QWidget* parent = nullptr);

    void setStudy(const std::shared_ptr<const Study>& study);
    // The planes pass through it (only a point that moved redraws them).
    void setFocusPoint(const Vec3& lps);
    // Every view at this window/level, and the list above them showing it (a preset's name, or
    // "Custom W/L" for values no preset has, as a right-drag leaves them).
    void setWindowLevel(double window, double level);
    // The i-th preset of windowLevelPresets(), as the list above the views chooses it.
    void choosePreset(int i);
    double window() const;
    double level() const;
    const std::vector<SliceView*>& views() const { return views_; }

  signals:
    // A click in a slice: the 3D focus point goes there.
    void focusPicked(const cv::Vec3& lps);

  private:
    void showInBox(double window, double level);

    std::vector<SliceView*> views_;
    std::optional<Vec3> shownAt_;
};

}  // namespace cv::app
