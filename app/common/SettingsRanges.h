// The allowed range of every numeric setting, in one table shared by the command line, session
// files, presets and the window: a value the CLI accepts is one a session may hold, so whatever
// --save-session writes, --session reads back. Each entry names the setting as a session file
// does ("camera.zoom") and as the command line does ("--zoom"), with its unit and default.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace cv::app {

enum class Setting {
    RadiusMm,
    FocusDepthMm,
    ContextWeight,
    DistanceScaleMm,
    Border,
    MaxProximityMm,
    Ambient,
    StepVoxels,
    DebugLayer,
    IsoHu,
    SegmentValue,
    ColorComponent,
    Zoom,
    AzimuthDeg,
    ElevationDeg,
    PanMm,
    HotspotLpsMm,
    LightOffsetMm,
    LightAzimuthDeg,
    LightElevationDeg,
    CropLpsMm,
    CutWindow,
    CutLevel,
    Width,
    Height,
    SliceWindow,
    SliceLevel,
    Frames,
    HotspotFrames,
};

struct SettingRange {
    Setting setting;
    std::string_view key;     // in a session file: "radius_mm", "camera.zoom"
    std::string_view option;  // on the command line: "--radius"; empty when it has none
    double min, max;          // inclusive
    double defaultValue;      // as a fresh view has it (render::ViewSettings, app::Session)
    bool whole;               // whole numbers only
    std::string_view unit;    // "mm", "degrees", "HU", "voxels", "pixels" or ""
};

// Every entry, in the order of the enum.
const std::vector<SettingRange>& settingRanges();
const SettingRange& settingRange(Setting s);

// Whether v is finite, within the range and (for whole settings) a whole number.
bool inRange(Setting s, double v);
// "0 to 1", "0.001 to 1000000 mm", "whole numbers from 0 to 15".
std::string allowedRange(Setting s);
// A number as a message shows it: 1e+300, 0.25, 7.
std::string formatNumber(double v);

// On the command line: returns v, or throws UsageError naming `option` (default: the setting's
// own) and the allowed range.
double checkOption(Setting s, double v, std::string_view option = {});
// In a session or preset file `what`: returns v, or throws InputError naming the file, the key
// (default: the setting's own) and the allowed range.
double checkValue(Setting s, double v, const std::string& what, std::string_view key = {});

}  // namespace cv::app
