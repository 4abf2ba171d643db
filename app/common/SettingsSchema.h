// The settings schema, in the manner of f3d's options table: one row per setting of a view with
// its session/preset key, command-line option, window label, type, unit, range, default and the
// render fields (so the stages) it changes. The command line's parsing and --help, session and
// preset reading and writing, the window's panels and render/Stages.cpp's invalidation all go by
// it, so adding a setting is one row and the entry points cannot drift apart: a value one of them
// accepts, every other accepts; whatever --save-session writes, --session reads back.
//
// Each number of a row has its range there, under a `Setting` name: a row of several numbers
// ("light_deg", "size") names one per number. The Setting API is what the window's panels range
// their widgets by (app/gui/SettingWidgets.h). Rows without a key are options of the command
// line that are no setting of a view (--frames), ranged here all the same.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "render/Stages.h"

namespace clearview::app {

struct Session;

// One number of a setting: what its range is kept under.
enum class Setting {
    RadiusMm,
    FocusDepthMm,
    ContextWeight,
    DistanceScaleMm,
    Border,
    MaxProximityMm,
    InnerContextOpacity,
    InnerContextWindow,
    InnerContextLevel,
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
    TargetFps,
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

// Every number's range, in the order of the enum: the range, key, option, unit and default of
// the first row that names it.
const std::vector<SettingRange>& settingRanges();
const SettingRange& settingRange(Setting s);

// Whether v is finite, within the range and (for whole settings) a whole number.
bool inRange(Setting s, double v);
// "0 to 1", "0.001 to 1000000 mm", "whole numbers from 0 to 15".
std::string allowedRange(Setting s);

// On the command line: returns v, or throws UsageError naming `option` (default: the setting's
// own) and the allowed range.
double checkOption(Setting s, double v, std::string_view option = {});
// In a session or preset file `what`: returns v, or throws InputError naming the file, the key
// (default: the setting's own) and the allowed range.
double checkValue(Setting s, double v, const std::string& what, std::string_view key = {});

// ---- The rows.

enum class SettingType {
    Number,       // a number within its range
    Whole,        // a whole number within its range
    Bool,         // true or false; on the command line an option without a value
    Enum,         // one of the row's names
    Vec,          // `count` numbers: [a, b, ...] in a file, "A,B,..." on the command line
    NumberOrOff,  // a number or "off"
    VecOrNone,    // `count` numbers, or none (null in a file, the option not given)
    Color,        // [r, g, b] in 0..1 (or "#rrggbb" in a file)
    Text,         // a string
    WholeList,    // a list of whole numbers
    Custom,       // a structure of its own (input paths, layers, clip planes): coded by hand
};

// A setting's value, whatever its type.
struct SettingValue {
    std::vector<double> numbers;  // Number, Whole, Vec, NumberOrOff, VecOrNone, Color, WholeList
    bool on = false;              // Bool
    bool none = false;            // NumberOrOff: "off"; VecOrNone: none
    int index = 0;                // Enum: into the row's names
    std::string text;             // Text
    bool operator==(const SettingValue&) const = default;
};

// Where a preset stands on a row: not a preset's setting, always set by a preset (its default
// where the preset does not name it), or set only where the preset names it.
enum class PresetUse { No, Always, IfNamed };

// The range a window panel offers for a row (a slider's reach), within the row's range.
struct PanelRange {
    double min = 0, max = 0;
    double step = 0;  // a slider's step in the row's unit; 0: no panel row
};

struct SettingRow {
    std::string_view key;  // "radius_mm", "camera.zoom" (in the object "camera"), "layers[].iso_hu"
    std::string_view option;  // "--radius"; empty when the command line has none
    std::string_view label;   // the window's label; empty when no panel shows it
    SettingType type = SettingType::Number;
    std::string_view unit;  // of its numbers: "mm", "degrees", "HU", "voxels", "pixels" or ""
    // The range of each number (the last one for the rest when fewer than count).
    struct Part {
        Setting id;
        double min, max;  // inclusive
        bool whole = false;
    };
    std::vector<Part> parts;
    std::size_t count = 1;                    // numbers of a Vec or VecOrNone
    std::span<const std::string_view> names;  // Enum: render::enumNames<E>()
    std::string_view metavar;                 // on the command line: "MM", "AZ,EL", "WxH"
    std::string_view help;                    // one line for --help
    std::string_view form;                  // in a file, for messages: "[width, height] in pixels"
    std::vector<render::ViewField> fields;  // what it changes in the view (its stages)
    PresetUse preset = PresetUse::No;
    PanelRange panel;
    char separator = ',';  // between the numbers on the command line
    // Options that give several rows one value each ("--rotate AZ,EL"): this row's place in it.
    int optionPart = -1;
    bool flagSets = true;  // Bool: what the option sets
    // A rule beyond the ranges: the reason a value breaks it, or nullptr.
    const char* (*invalid)(const SettingValue&) = nullptr;
    SettingValue (*get)(const Session&) = nullptr;  // session rows
    void (*set)(Session&, const SettingValue&) = nullptr;
    SettingValue (*getLayer)(const render::Layer&) = nullptr;  // layer rows
    void (*setLayer)(render::Layer&, const SettingValue&) = nullptr;

    // The section of a file the key lies in ("camera"; "" at the top) and its name there.
    std::string_view section() const;
    std::string_view name() const;
    Setting part(std::size_t i) const;  // of its i-th number
};

// Every session row (every top-level key and every key of "camera" and "slices"), in the order a
// session file lists them; Custom rows are coded by app/common/Session.cpp.
std::span<const SettingRow> settingsSchema();
// The keys of one layer ("layers[].iso_hu" ...), in the order a session file lists them.
std::span<const SettingRow> layerSchema();
// The row of a key ("camera.zoom", "layers[].shader") or of an option ("--zoom"; the first of the
// rows an option sets); nullptr when there is none.
const SettingRow* findSettingByKey(std::string_view key);
const SettingRow* findSettingByOption(std::string_view option);
// The row a Setting's number belongs to (the first that names it): its label, panel reach, key.
const SettingRow& settingRow(Setting s);
// Every row an option sets, in order of their parts.
std::vector<const SettingRow*> rowsOfOption(std::string_view option);

// A row's value as its command-line option gives it (for a Bool: no text). Throws UsageError
// naming `option` and the allowed values or range.
SettingValue parseOptionValue(const SettingRow& row, const std::string& text,
                              std::string_view option);
// The value of each row an option sets (one row, or one per part: --rotate AZ,EL), checked.
std::vector<std::pair<const SettingRow*, SettingValue>> parseOptionValues(std::string_view option,
                                                                          const std::string& text);
// Throws UsageError / InputError naming the option / the file and key when `v` is outside the
// row's ranges, names or rules.
void checkOptionValue(const SettingRow& row, const SettingValue& v, std::string_view option);
void checkFileValue(const SettingRow& row, const SettingValue& v, const std::string& what);
// The value as text: "40", "anterior", "800x600", "-30,35", "off", "none".
std::string formatValue(const SettingRow& row, const SettingValue& v);
// A fresh view's value of the row (the defaults of Session, ViewSettings and Layer).
SettingValue defaultValue(const SettingRow& row);
// The --help lines of every row with an option.
std::string settingsHelp();

// ---- The window's rules, the same for every control that sets the value.

// The zoom any control (menu, wheel) may reach: within the row's range, narrower.
inline constexpr double kZoomMin = 0.05, kZoomMax = 20;
// Zoom times `factor`, kept within [kZoomMin, kZoomMax].
double zoomedBy(double zoom, double factor);

}  // namespace clearview::app
