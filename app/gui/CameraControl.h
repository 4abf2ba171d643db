// How the window moves the camera: a left-drag orbits, a middle- or Shift-drag pans, the wheel
// and the View menu zoom, Ctrl+wheel changes the focus radius. The values stay within the
// ranges a session keeps (app/common/SettingsSchema.h).
#pragma once

#include <QPoint>

#include "app/common/SettingsSchema.h"
#include "render/ViewSettings.h"

namespace clearview::app {

// The wheel's zoom for `steps` notches (120ths of an angle delta), 10 % a notch. The wheel and
// the View menu reach the same zoom: app::zoomedBy of the settings schema, kZoomMin to kZoomMax
// (narrower than a session's 0.001 to 1000, at whose ends nothing is left to see).
double wheelZoom(double zoom, double steps);
// Ctrl+wheel: the radius 10 % larger or smaller a notch, from 1 to 1000 mm (the reach of a
// hand; the radius slider covers the common part of it).
double wheelRadiusMm(double radiusMm, double steps);
// The camera at the start of a drag, rotated by a drag of `by` pixels (0.4 degrees a pixel;
// the elevation stops short of the poles, where the view would flip over).
render::CameraSettings orbited(const render::CameraSettings& start, QPoint by);
// The camera at the start of a drag, panned so that the image follows the mouse at
// mmPerPixel (at the orbit centre's depth).
render::CameraSettings panned(const render::CameraSettings& start, QPoint by, double mmPerPixel);

}  // namespace clearview::app
