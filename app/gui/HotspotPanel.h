// The Hotspot panel: the focus radius, context weight, importance, distance scale, shape, focus
// depth (or the paper's rule), proximity reach, border and the inner context. Each control's range
// comes from the shared settings table (app/gui/SettingWidgets.h).
#pragma once

#include <QWidget>

#include <functional>

#include "render/ViewSettings.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QSlider;

namespace clearview::app {

class HotspotPanel : public QWidget {
    Q_OBJECT
  public:
    explicit HotspotPanel(QWidget* parent = nullptr);

    // Shows these settings (does not emit).
    void setSettings(const render::ViewSettings& s);

  signals:
    // A change the window applies to its view settings.
    void settingsEdited(const std::function<void(clearview::render::ViewSettings&)>& change);

  private:
    void edit(const std::function<void(render::ViewSettings&)>& change);

    bool syncing_ = false;
    QSlider* radius_ = nullptr;
    QLabel* radiusLabel_ = nullptr;
    QSlider* weight_ = nullptr;
    QLabel* weightLabel_ = nullptr;
    QComboBox* importance_ = nullptr;
    QSlider* distanceScale_ = nullptr;
    QLabel* distanceScaleLabel_ = nullptr;
    QComboBox* shape_ = nullptr;
    QSlider* focusDepth_ = nullptr;
    QCheckBox* focusDepthOff_ = nullptr;
    QLabel* focusDepthLabel_ = nullptr;
    QSlider* maxProximity_ = nullptr;
    QLabel* maxProximityLabel_ = nullptr;
    QSlider* border_ = nullptr;
    QSlider* innerContext_ = nullptr;  // its opacity
    QLabel* innerContextLabel_ = nullptr;
    QCheckBox* innerContextOn_ = nullptr;
};

}  // namespace clearview::app
