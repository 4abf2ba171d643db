#include "app/gui/HotspotPanel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QSlider>

#include <optional>

#include "app/gui/SettingWidgets.h"

namespace clearview::app {

namespace {

// A slider for the setting with its value's label beside it, as one form row labelled and
// ranged by the settings schema.
QSlider* sliderRow(QWidget* panel, QFormLayout* form, Setting s, const char* name,
                   QLabel** valueLabel, QWidget* extra = nullptr) {
    auto* slider = new QSlider(Qt::Horizontal, panel);
    slider->setObjectName(name);
    rangeFromTable(slider, s);
    auto* row = new QHBoxLayout;
    row->addWidget(slider);
    if (valueLabel) {
        *valueLabel = new QLabel(panel);
        row->addWidget(*valueLabel);
    }
    if (extra)
        row->addWidget(extra);
    form->addRow(panelLabel(s), row);
    return slider;
}

QString withUnit(double v, int decimals, Setting s) {
    return QString::number(v, 'f', decimals) + unitSuffix(s);
}

}  // namespace

HotspotPanel::HotspotPanel(QWidget* parent) : QWidget(parent) {
    auto* form = new QFormLayout(this);
    // Each slider reaches what a hand uses (the schema's panel range); a session may hold more,
    // and the label shows it.
    radius_ = sliderRow(this, form, Setting::RadiusMm, "radiusSlider", &radiusLabel_);
    connect(radius_, &QSlider::valueChanged, this, [this](int v) {
        edit([v](render::ViewSettings& s) { s.radiusMm = sliderValue(Setting::RadiusMm, v); });
    });

    weight_ = sliderRow(this, form, Setting::ContextWeight, "weightSlider", &weightLabel_);
    connect(weight_, &QSlider::valueChanged, this, [this](int v) {
        edit([v](render::ViewSettings& s) {
            s.contextWeight = sliderValue(Setting::ContextWeight, v);
        });
    });

    importance_ = new QComboBox(this);
    importance_->addItems({"Curvature", "Distance to focus", "View distance"});
    form->addRow("Importance", importance_);
    connect(importance_, &QComboBox::currentIndexChanged, this, [this](int i) {
        edit([i](render::ViewSettings& s) { s.importance = render::ImportanceMode(i); });
    });

    distanceScale_ = sliderRow(this, form, Setting::DistanceScaleMm, "distanceScaleSlider",
                               &distanceScaleLabel_);
    connect(distanceScale_, &QSlider::valueChanged, this, [this](int v) {
        edit([v](render::ViewSettings& s) {
            s.distanceScaleMm = sliderValue(Setting::DistanceScaleMm, v);
        });
    });

    shape_ = new QComboBox(this);
    shape_->setObjectName("hotspotShape");
    shape_->addItems({"Sphere", "Lens (see-through tube)"});
    form->addRow("Shape", shape_);
    connect(shape_, &QComboBox::currentIndexChanged, this, [this](int i) {
        edit([i](render::ViewSettings& s) { s.hotspotShape = render::HotspotShape(i); });
    });

    // Where the hotspot goes under the cursor: at most this deep behind the skin, or (the
    // paper's rule) on the first focus surface however deep.
    focusDepthOff_ = new QCheckBox("Paper's rule", this);
    focusDepthOff_->setObjectName("focusDepthOff");
    focusDepthOff_->setToolTip(
        "The hotspot on the first focus surface under the cursor, however deep");
    focusDepth_ = sliderRow(this, form, Setting::FocusDepthMm, "focusDepthSlider",
                            &focusDepthLabel_, focusDepthOff_);
    auto applyDepth = [this] {
        const bool off = focusDepthOff_->isChecked();
        const double mm = sliderValue(Setting::FocusDepthMm, focusDepth_->value());
        edit([off, mm](render::ViewSettings& s) {
            s.focusDepthMm = off ? std::nullopt : std::optional<double>(mm);
        });
    };
    connect(focusDepth_, &QSlider::valueChanged, this, applyDepth);
    connect(focusDepthOff_, &QCheckBox::toggled, this, applyDepth);

    maxProximity_ =
        sliderRow(this, form, Setting::MaxProximityMm, "maxProximitySlider", &maxProximityLabel_);
    maxProximity_->setToolTip("How far distance importance looks for a focus surface");
    connect(maxProximity_, &QSlider::valueChanged, this, [this](int v) {
        edit([v](render::ViewSettings& s) {
            s.maxProximityMm = sliderValue(Setting::MaxProximityMm, v);
        });
    });

    border_ = sliderRow(this, form, Setting::Border, "borderSlider", nullptr);
    connect(border_, &QSlider::valueChanged, this, [this](int v) {
        edit([v](render::ViewSettings& s) { s.border = sliderValue(Setting::Border, v); });
    });

    // Where nothing of the focus lies behind the cleared context: the CT's grey values on the
    // hotspot's back, faint, to keep one's bearings (docs/RENDERING.md, 7.9).
    innerContextOn_ = new QCheckBox("On", this);
    innerContextOn_->setObjectName("innerContextOn");
    innerContextOn_->setToolTip(
        "Inside the hotspot, where no focus lies behind, the CT's grey "
        "values on the hotspot's back (at the cut faces' window)");
    innerContext_ = sliderRow(this, form, Setting::InnerContextOpacity, "innerContextSlider",
                              &innerContextLabel_, innerContextOn_);
    innerContext_->setToolTip("The inner context's opacity");
    connect(innerContext_, &QSlider::valueChanged, this, [this](int v) {
        edit([v](render::ViewSettings& s) {
            s.innerContextOpacity = sliderValue(Setting::InnerContextOpacity, v);
        });
    });
    connect(innerContextOn_, &QCheckBox::toggled, this,
            [this](bool on) { edit([on](render::ViewSettings& s) { s.innerContext = on; }); });
}

void HotspotPanel::edit(const std::function<void(render::ViewSettings&)>& change) {
    if (!syncing_)
        emit settingsEdited(change);
}

void HotspotPanel::setSettings(const render::ViewSettings& s) {
    syncing_ = true;
    radius_->setValue(sliderPosition(Setting::RadiusMm, s.radiusMm));
    radiusLabel_->setText(withUnit(s.radiusMm, 0, Setting::RadiusMm));
    weight_->setValue(sliderPosition(Setting::ContextWeight, s.contextWeight));
    weightLabel_->setText(withUnit(s.contextWeight, 2, Setting::ContextWeight));
    importance_->setCurrentIndex(int(s.importance));
    distanceScale_->setValue(sliderPosition(Setting::DistanceScaleMm, s.distanceScaleMm));
    distanceScaleLabel_->setText(withUnit(s.distanceScaleMm, 0, Setting::DistanceScaleMm));
    border_->setValue(sliderPosition(Setting::Border, s.border));
    shape_->setCurrentIndex(int(s.hotspotShape));
    focusDepthOff_->setChecked(!s.focusDepthMm);
    focusDepth_->setEnabled(bool(s.focusDepthMm));
    if (s.focusDepthMm)
        focusDepth_->setValue(sliderPosition(Setting::FocusDepthMm, *s.focusDepthMm));
    focusDepthLabel_->setText(s.focusDepthMm ? withUnit(*s.focusDepthMm, 0, Setting::FocusDepthMm)
                                             : QString("off"));
    maxProximity_->setValue(sliderPosition(Setting::MaxProximityMm, s.maxProximityMm));
    maxProximityLabel_->setText(withUnit(s.maxProximityMm, 0, Setting::MaxProximityMm));
    innerContextOn_->setChecked(s.innerContext);
    innerContext_->setEnabled(s.innerContext);
    innerContext_->setValue(sliderPosition(Setting::InnerContextOpacity, s.innerContextOpacity));
    innerContextLabel_->setText(withUnit(s.innerContextOpacity, 2, Setting::InnerContextOpacity));
    syncing_ = false;
}

}  // namespace clearview::app
