// The Cropping panel: a crop box in LPS mm (six limits, ranged to the study's extent), a cut in
// front of the hotspot, clip planes through the hotspot facing the view, the grey values shown on
// cut faces, and table removal (a study option: the window reloads the study with it).
#pragma once

#include <QWidget>

#include <array>
#include <functional>
#include <optional>

#include "app/common/Study.h"
#include "render/ViewSettings.h"

class QCheckBox;
class QDoubleSpinBox;
class QListWidget;
class QPushButton;
class QSlider;

namespace clearview::app {

class CropPanel : public QWidget {
    Q_OBJECT
  public:
    explicit CropPanel(QWidget* parent = nullptr);

    // The study whose extent ranges the limits (null: the panel is disabled); the limits start
    // at the whole volume. removeTable, fillGaps: whether it was loaded with the table removed,
    // with its stretches without slices interpolated. Does not emit.
    void setStudy(const Study* study, bool removeTable, bool fillGaps);
    // Shows these settings (does not emit).
    void setSettings(const render::ViewSettings& s);

    // The extent of the study's voxel centres, LPS mm; empty without a study.
    std::optional<render::CropBox> bounds() const { return bounds_; }

  signals:
    // A change the window applies to its view settings.
    void settingsEdited(const std::function<void(clearview::render::ViewSettings&)>& change);
    // The user ticked or unticked "Remove table": the study is to be reloaded with it.
    void removeTableRequested(bool on);
    // The user ticked or unticked "Interpolate across missing slices": likewise reloaded.
    void fillGapsRequested(bool on);

  private:
    void emitCrop();
    void showLimits(const render::CropBox& box);

    std::optional<render::CropBox> bounds_;
    std::optional<Grid> grid_;
    render::ViewSettings shown_;
    bool syncing_ = false;

    QCheckBox* crop_ = nullptr;
    std::array<QSlider*, 6> sliders_{};  // x min, x max, y min, y max, z min, z max (whole mm)
    std::array<QDoubleSpinBox*, 6> limits_{};
    QCheckBox* atHotspot_ = nullptr;
    QListWidget* planes_ = nullptr;
    QPushButton* addPlane_ = nullptr;
    QPushButton* removePlane_ = nullptr;
    QDoubleSpinBox* cutWindow_ = nullptr;
    QDoubleSpinBox* cutLevel_ = nullptr;
    QCheckBox* removeTable_ = nullptr;
    QCheckBox* fillGaps_ = nullptr;
};

}  // namespace clearview::app
