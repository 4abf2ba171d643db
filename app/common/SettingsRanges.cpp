#include "app/common/SettingsRanges.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "app/common/Session.h"
#include "io/data/Error.h"
#include "render/ViewSettings.h"

namespace cv::app {

const std::vector<SettingRange>& settingRanges() {
    // The defaults are read from the structs themselves, so this table never disagrees with them.
    static const std::vector<SettingRange> table = [] {
        const render::ViewSettings v;
        const render::Layer l;
        const Session s;
        using S = Setting;
        const double maxLayer = render::ViewSettings::kMaxLayers - 1;
        return std::vector<SettingRange>{
            {S::RadiusMm, "radius_mm", "--radius", 1e-3, 1e6, v.radiusMm, false, "mm"},
            {S::FocusDepthMm, "focus_depth_mm", "--focus-depth", 0, 1000, v.focusDepthMm.value_or(0), false, "mm"},
            {S::ContextWeight, "context_weight", "--context-weight", 0, 1e6, v.contextWeight, false, ""},
            {S::DistanceScaleMm, "distance_scale_mm", "--distance-scale", 1e-3, 1e6, v.distanceScaleMm, false, "mm"},
            {S::Border, "border", "--border", 0, 1, v.border, false, ""},
            {S::MaxProximityMm, "max_proximity_mm", "--max-proximity", 1, 1000, v.maxProximityMm, false, "mm"},
            {S::Ambient, "ambient", "--ambient", 0, 1, v.ambient, false, ""},
            {S::StepVoxels, "step_voxels", "--step", 0.01, 4, v.stepVoxels, false, "voxels"},
            {S::DebugLayer, "debug_layer", "--debug-layer", 0, maxLayer, double(v.debugLayer), true, ""},
            {S::IsoHu, "iso_hu", "iso", -32768, 32767, l.isoHu, false, "HU"},
            {S::SegmentValue, "segments", "segment", 1, 65535, 1, true, ""},
            {S::ColorComponent, "color", "color", 0, 1, 1, false, ""},
            {S::Zoom, "camera.zoom", "--zoom", 1e-3, 1e3, v.camera.zoom, false, ""},
            {S::AzimuthDeg, "camera.azimuth_deg", "--rotate", -1e6, 1e6, v.camera.azimuthDeg, false, "degrees"},
            {S::ElevationDeg, "camera.elevation_deg", "--rotate", -1e6, 1e6, v.camera.elevationDeg, false, "degrees"},
            {S::PanMm, "camera.pan_mm", "", -1e5, 1e5, v.camera.panRightMm, false, "mm"},
            {S::HotspotLpsMm, "hotspot_lps", "--hotspot-lps", -1e6, 1e6, 0, false, "mm"},
            {S::LightOffsetMm, "light_offset_mm", "--light-offset", -1e6, 1e6, v.lightOffsetMm.x, false, "mm"},
            {S::LightAzimuthDeg, "light_deg", "--light", -180, 180, v.lightAzimuthDeg, false, "degrees"},
            {S::LightElevationDeg, "light_deg", "--light", -90, 90, v.lightElevationDeg, false, "degrees"},
            {S::CropLpsMm, "crop_lps", "--crop-lps", -1e6, 1e6, 0, false, "mm"},
            {S::CutWindow, "cut_window", "--cut-window", 1, 100000, v.cutWindow, false, "HU"},
            {S::CutLevel, "cut_window", "--cut-window", -32768, 32767, v.cutLevel, false, "HU"},
            {S::Width, "size", "--size", 1, 65536, double(s.width), true, "pixels"},
            {S::Height, "size", "--size", 1, 65536, double(s.height), true, "pixels"},
            {S::SliceWindow, "slices.window", "", 1, 100000, s.sliceWindow, false, "HU"},
            {S::SliceLevel, "slices.level", "", -32768, 32767, s.sliceLevel, false, "HU"},
            {S::Frames, "", "--frames", 0, 100000, 0, true, ""},
            {S::HotspotFrames, "", "--hotspot-frames", 0, 100000, 0, true, ""},
        };
    }();
    return table;
}

const SettingRange& settingRange(Setting s) {
    const auto& t = settingRanges();
    const std::size_t i = std::size_t(s);
    if (i >= t.size() || t[i].setting != s) throw std::logic_error("settings table out of order");
    return t[i];
}

bool inRange(Setting s, double v) {
    const SettingRange& r = settingRange(s);
    return std::isfinite(v) && v >= r.min && v <= r.max && (!r.whole || v == std::floor(v));
}

std::string formatNumber(double v) {
    if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15) return std::to_string((long long)v);
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", v);
    return buffer;
}

std::string allowedRange(Setting s) {
    const SettingRange& r = settingRange(s);
    std::string out = std::string(r.whole ? "whole numbers" : "values") + " from " + formatNumber(r.min) + " to " +
                      formatNumber(r.max);
    if (!r.unit.empty()) out += " " + std::string(r.unit);
    return out;
}

double checkOption(Setting s, double v, std::string_view option) {
    if (inRange(s, v)) return v;
    const std::string name(option.empty() ? settingRange(s).option : option);
    throw UsageError(name + ": " + formatNumber(v) + " is out of range; allowed are " + allowedRange(s));
}

double checkValue(Setting s, double v, const std::string& what, std::string_view key) {
    if (inRange(s, v)) return v;
    const std::string name(key.empty() ? settingRange(s).key : key);
    throw InputError(what + ": \"" + name + "\" = " + formatNumber(v) + " is out of range; allowed are " +
                     allowedRange(s));
}

}  // namespace cv::app
