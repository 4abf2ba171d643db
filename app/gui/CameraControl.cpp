#include "app/gui/CameraControl.h"

#include <algorithm>
#include <cmath>

namespace clearview::app {

namespace {

double clampTo(double v, Setting s) {
    const SettingRange& r = settingRange(s);
    return std::clamp(v, r.min, r.max);
}

}  // namespace

double wheelZoom(double zoom, double steps) {
    return zoomedBy(zoom, std::pow(1.1, steps));
}

double wheelRadiusMm(double radiusMm, double steps) {
    const SettingRange& r = settingRange(Setting::RadiusMm);
    const double lo = std::min(std::max(r.min, 1.0), radiusMm),
                 hi = std::max(std::min(r.max, 1000.0), radiusMm);
    return std::clamp(radiusMm * std::pow(1.1, steps), lo, hi);
}

render::CameraSettings orbited(const render::CameraSettings& start, QPoint by) {
    constexpr double kDegreesPerPixel = 0.4, kPoleDeg = 89;
    render::CameraSettings c = start;
    c.azimuthDeg = clampTo(start.azimuthDeg - by.x() * kDegreesPerPixel, Setting::AzimuthDeg);
    c.elevationDeg =
        std::clamp(start.elevationDeg + by.y() * kDegreesPerPixel, -kPoleDeg, kPoleDeg);
    return c;
}

render::CameraSettings panned(const render::CameraSettings& start, QPoint by, double mmPerPixel) {
    render::CameraSettings c = start;
    c.panRightMm = clampTo(start.panRightMm - by.x() * mmPerPixel, Setting::PanMm);
    c.panUpMm = clampTo(start.panUpMm + by.y() * mmPerPixel, Setting::PanMm);
    return c;
}

}  // namespace clearview::app
