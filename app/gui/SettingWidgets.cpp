#include "app/gui/SettingWidgets.h"

#include <QDoubleSpinBox>
#include <QSlider>
#include <QSpinBox>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace cv::app {

namespace {

// The panel range of the schema row whose numbers are kept under s.
const PanelRange& panelOf(Setting s) {
    for (const SettingRow& row : settingsSchema())
        for (const SettingRow::Part& part : row.parts)
            if (part.id == s && row.panel.step > 0)
                return row.panel;
    throw std::logic_error("no panel range in the settings schema for " +
                           std::string(settingRange(s).key));
}

}  // namespace

QString unitSuffix(Setting s) {
    const std::string_view unit = settingRange(s).unit;
    if (unit.empty())
        return {};
    return " " + QString::fromUtf8(unit.data(), qsizetype(unit.size()));
}

void rangeFromTable(QDoubleSpinBox* box, Setting s) {
    const SettingRange& r = settingRange(s);
    box->setRange(r.min, r.max);
    box->setSuffix(unitSuffix(s));
    if (r.whole)
        box->setDecimals(0);
}

void rangeFromTable(QSpinBox* box, Setting s) {
    const SettingRange& r = settingRange(s);
    constexpr double most = std::numeric_limits<int>::max();
    box->setRange(int(std::ceil(std::max(r.min, -most))), int(std::floor(std::min(r.max, most))));
    box->setSuffix(unitSuffix(s));
}

void rangeFromTable(QSlider* slider, Setting s) {
    const PanelRange& p = panelOf(s);
    slider->setRange(sliderPosition(s, p.min), sliderPosition(s, p.max));
}

double sliderValue(Setting s, int position) {
    return position * panelOf(s).step;
}

int sliderPosition(Setting s, double value) {
    return int(std::lround(value / panelOf(s).step));
}

}  // namespace cv::app
