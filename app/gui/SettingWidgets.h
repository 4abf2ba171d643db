// Widgets for one numeric setting, ranged from the settings schema (app/common/SettingsSchema.h):
// a spin box covers the setting's whole range, with its unit; a slider covers the reach the
// schema's panel range gives (a radius may be 0.001 mm to 1 km, a hand on a slider wants 2 to
// 300 mm), in the panel's steps. A value beyond the reach (from a session) is still shown in
// the row's label and kept as it is.
#pragma once

#include <QString>

#include "app/common/SettingsSchema.h"

class QDoubleSpinBox;
class QSlider;
class QSpinBox;

namespace clearview::app {

// The setting's range and unit (" mm", " HU", ...) on a spin box.
void rangeFromTable(QDoubleSpinBox* box, Setting s);
void rangeFromTable(QSpinBox* box, Setting s);
// A slider over the setting's panel reach, one tick a panel step. Throws std::logic_error for a
// setting the schema gives no panel row.
void rangeFromTable(QSlider* slider, Setting s);
// A slider's position as the setting's value, and back (rounded to the nearest tick).
double sliderValue(Setting s, int position);
int sliderPosition(Setting s, double value);

// The window's label of the setting's row ("Radius").
QString panelLabel(Setting s);
// The setting's unit with a leading space, or "" for a setting without one.
QString unitSuffix(Setting s);

}  // namespace clearview::app
