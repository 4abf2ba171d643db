#include "app/gui/SettingWidgets.h"

#include <QDoubleSpinBox>
#include <QSlider>
#include <QSpinBox>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace clearview::app {

namespace {

const PanelRange& panelOf(Setting s) {
    const PanelRange& p = settingRow(s).panel;
    if (p.step <= 0)
        throw std::logic_error("no panel range in the settings schema for " +
                               std::string(settingRange(s).key));
    return p;
}

// Ticks per unit when a step is 1/n (0.01: 100), so that 57 ticks are 0.57 and not
// 0.5700000000000001 (a session keeps what the panel set); else 0.
double ticksPerUnit(double step) {
    const double n = std::round(1 / step);
    return n >= 1 && std::abs(n * step - 1) < 1e-9 ? n : 0;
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
    constexpr double kMost = std::numeric_limits<int>::max();
    box->setRange(int(std::ceil(std::max(r.min, -kMost))), int(std::floor(std::min(r.max, kMost))));
    box->setSuffix(unitSuffix(s));
}

QString panelLabel(Setting s) {
    const std::string_view label = settingRow(s).label;
    return QString::fromUtf8(label.data(), qsizetype(label.size()));
}

void rangeFromTable(QSlider* slider, Setting s) {
    const PanelRange& p = panelOf(s);
    slider->setRange(sliderPosition(s, p.min), sliderPosition(s, p.max));
}

double sliderValue(Setting s, int position) {
    const double step = panelOf(s).step, n = ticksPerUnit(step);
    return n > 0 ? position / n : position * step;
}

int sliderPosition(Setting s, double value) {
    const double step = panelOf(s).step, n = ticksPerUnit(step);
    return int(std::lround(n > 0 ? value * n : value / step));
}

}  // namespace clearview::app
