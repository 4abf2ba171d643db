#include "app/common/SettingsSchema.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "app/common/Session.h"
#include "core/Error.h"
#include "core/Text.h"
#include "core/Volume.h"
#include "render/ViewSettings.h"

namespace clearview::app {

namespace {

using T = SettingType;
using F = render::ViewField;
using P = PresetUse;
using S = Setting;
using V = SettingValue;
using Part = SettingRow::Part;

// The names of an on/off setting's two states (index 0 off, 1 on).
constexpr std::array<std::string_view, 2> kOffOn{"off", "on"};

V many(std::vector<double> x) {
    V v;
    v.numbers = std::move(x);
    return v;
}
V one(double x) {
    return many({x});
}
V flagOf(bool b) {
    V v;
    v.on = b;
    return v;
}
template <typename E>
V indexOf(E e) {
    V v;
    v.index = int(e);
    return v;
}
V textOf(std::string s) {
    V v;
    v.text = std::move(s);
    return v;
}
V colorOf(const std::array<float, 3>& c) {
    return many({c[0], c[1], c[2]});
}
std::array<float, 3> colorFrom(const V& v) {
    return {float(v.numbers[0]), float(v.numbers[1]), float(v.numbers[2])};
}
V vec3(Vec3 p) {
    return many({p.x, p.y, p.z});
}
Vec3 vec3From(const V& v) {
    return {v.numbers[0], v.numbers[1], v.numbers[2]};
}

const char* cropOrdered(const V& v) {
    if (v.none || v.numbers.size() != 6)
        return nullptr;
    const auto& b = v.numbers;
    return b[0] < b[1] && b[2] < b[3] && b[4] < b[5] ? nullptr
                                                     : "each minimum must lie below its maximum";
}

constexpr double kHuMin = kVoxelMin, kHuMax = kVoxelMax;
constexpr double kFar = 1e6;  // mm or degrees: beyond any body, any turn that means something
constexpr Part kColor{S::ColorComponent, 0, 1};

// The rows name only the members they need (designated initializers); GCC 12 would warn of
// every other one, which keeps its default by design.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

// The session rows, in the order a session file lists them.
std::vector<SettingRow> makeSchema() {
    const double maxLayer = render::ViewSettings::kMaxLayers - 1;
    using Sn = Session;
    return {
        {.key = "version", .type = T::Custom, .help = "the session format"},
        {.key = "input", .type = T::Custom, .help = "--dicom, --series, --volume, ..."},
        {.key = "size",
         .option = "--size",
         .label = "Image size",
         .type = T::Vec,
         .unit = "pixels",
         .parts = {{S::Width, 1, 65536, true}, {S::Height, 1, 65536, true}},
         .count = 2,
         .metavar = "WxH",
         .help = "output pixels",
         .form = "[width, height] in pixels",
         .separator = 'x',
         .get =
             [](const Sn& s) {
                 return many({double(s.width), double(s.height)});
             },
         .set =
             [](Sn& s, const V& v) {
                 s.width = int(v.numbers[0]);
                 s.height = int(v.numbers[1]);
             }},
        {.key = "layers",
         .type = T::Custom,
         .help = "--context, --focus",
         .fields = {F::LayerCount},
         .preset = P::Always},
        {.key = "camera.view",
         .option = "--view",
         .label = "View",
         .type = T::Enum,
         .names = render::enumNames<render::ViewDirection>(),
         .help = "the side the camera looks from, patient upright",
         .fields = {F::CameraView},
         .get = [](const Sn& s) { return indexOf(s.view.camera.view); },
         .set = [](Sn& s, const V& v) { s.view.camera.view = render::ViewDirection(v.index); }},
        {.key = "camera.azimuth_deg",
         .option = "--rotate",
         .type = T::Number,
         .unit = "degrees",
         .parts = {{S::AzimuthDeg, -kFar, kFar}},
         .metavar = "AZ,EL",
         .help = "degrees about the patient's superior axis, then the screen horizontal (EL > 0: "
                 "the camera rises and looks down on the patient)",
         .fields = {F::CameraAzimuth},
         .optionPart = 0,
         .get = [](const Sn& s) { return one(s.view.camera.azimuthDeg); },
         .set = [](Sn& s, const V& v) { s.view.camera.azimuthDeg = v.numbers[0]; }},
        {.key = "camera.elevation_deg",
         .option = "--rotate",
         .type = T::Number,
         .unit = "degrees",
         .parts = {{S::ElevationDeg, -kFar, kFar}},
         .fields = {F::CameraElevation},
         .optionPart = 1,
         .get = [](const Sn& s) { return one(s.view.camera.elevationDeg); },
         .set = [](Sn& s, const V& v) { s.view.camera.elevationDeg = v.numbers[0]; }},
        {.key = "camera.zoom",
         .option = "--zoom",
         .label = "Zoom",
         .type = T::Number,
         .parts = {{S::Zoom, 1e-3, 1e3}},
         .metavar = "F",
         .help = "zoom factor",
         .fields = {F::CameraZoom},
         .panel = {kZoomMin, kZoomMax, 0},
         .get = [](const Sn& s) { return one(s.view.camera.zoom); },
         .set = [](Sn& s, const V& v) { s.view.camera.zoom = v.numbers[0]; }},
        {.key = "camera.pan_mm",
         .type = T::Vec,
         .unit = "mm",
         .parts = {{S::PanMm, -1e5, 1e5}},
         .count = 2,
         .help = "the orbit centre moved right and up in the screen plane",
         .form = "[right, up] in mm",
         .fields = {F::CameraPan},
         .get =
             [](const Sn& s) {
                 return many({s.view.camera.panRightMm, s.view.camera.panUpMm});
             },
         .set =
             [](Sn& s, const V& v) {
                 s.view.camera.panRightMm = v.numbers[0];
                 s.view.camera.panUpMm = v.numbers[1];
             }},
        {.key = "hotspot_lps",
         .option = "--hotspot-lps",
         .type = T::VecOrNone,
         .unit = "mm",
         .parts = {{S::HotspotLpsMm, -kFar, kFar}},
         .count = 3,
         .metavar = "X,Y,Z",
         .help = "the focus point C in patient mm (LPS)",
         .form = "[x, y, z] in mm, or null",
         .fields = {F::FocusPoint},
         .get =
             [](const Sn& s) {
                 V v = vec3(s.view.focusPoint);
                 v.none = !s.view.hasFocusPoint;
                 return v;
             },
         .set =
             [](Sn& s, const V& v) {
                 s.view.hasFocusPoint = !v.none;
                 s.view.focusPoint = v.none ? Vec3{} : vec3From(v);
             }},
        {.key = "radius_mm",
         .option = "--radius",
         .label = "Radius",
         .type = T::Number,
         .unit = "mm",
         .parts = {{S::RadiusMm, 1e-3, 1e6}},
         .metavar = "MM",
         .help = "the focus sphere's radius s (default: fitted to the study)",
         .fields = {F::Radius},
         .panel = {2, 300, 1},
         .get = [](const Sn& s) { return one(s.view.radiusMm); },
         .set = [](Sn& s, const V& v) { s.view.radiusMm = v.numbers[0]; }},
        {.key = "hotspot_shape",
         .option = "--hotspot-shape",
         .label = "Shape",
         .type = T::Enum,
         .names = render::enumNames<render::HotspotShape>(),
         .help = "sphere: fade by the distance to C; lens: a see-through tube along the view",
         .fields = {F::HotspotShape},
         .preset = P::IfNamed,
         .get = [](const Sn& s) { return indexOf(s.view.hotspotShape); },
         .set = [](Sn& s, const V& v) { s.view.hotspotShape = render::HotspotShape(v.index); }},
        {.key = "focus_depth_mm",
         .option = "--focus-depth",
         .label = "Focus depth",
         .type = T::NumberOrOff,
         .unit = "mm",
         .parts = {{S::FocusDepthMm, 0, 1000}},
         .metavar = "MM|off",
         .help = "with --hotspot X,Y: C at most MM behind the first context hit; off: the "
                 "focus hit itself, the paper's rule",
         .form = "a number (mm) or \"off\"",
         .fields = {F::FocusDepth},
         .preset = P::IfNamed,
         .panel = {0, 100, 1},
         .get =
             [](const Sn& s) {
                 V v = one(s.view.focusDepthMm.value_or(0));
                 v.none = !s.view.focusDepthMm;
                 return v;
             },
         .set =
             [](Sn& s, const V& v) {
                 s.view.focusDepthMm = v.none ? std::nullopt : std::optional<double>(v.numbers[0]);
             }},
        {.key = "context_weight",
         .option = "--context-weight",
         .label = "Context weight",
         .type = T::Number,
         .parts = {{S::ContextWeight, 0, 1e6}},
         .metavar = "W",
         .help = "how much of the context its importance keeps inside the hotspot (w)",
         .fields = {F::ContextWeight},
         .preset = P::Always,
         .panel = {0, 4, 0.01},
         .get = [](const Sn& s) { return one(s.view.contextWeight); },
         .set = [](Sn& s, const V& v) { s.view.contextWeight = v.numbers[0]; }},
        {.key = "importance",
         .option = "--importance",
         .label = "Importance",
         .type = T::Enum,
         .names = render::enumNames<render::ImportanceMode>(),
         .help = "the importance measure",
         .fields = {F::Importance},
         .preset = P::Always,
         .get = [](const Sn& s) { return indexOf(s.view.importance); },
         .set = [](Sn& s, const V& v) { s.view.importance = render::ImportanceMode(v.index); }},
        {.key = "distance_scale_mm",
         .option = "--distance-scale",
         .label = "Distance scale",
         .type = T::Number,
         .unit = "mm",
         .parts = {{S::DistanceScaleMm, 1e-3, 1e6}},
         .metavar = "MM",
         .help = "the distance scale delta (default: measured on the first frame)",
         .fields = {F::DistanceScale},
         .preset = P::Always,
         .panel = {1, 100, 1},
         .get = [](const Sn& s) { return one(s.view.distanceScaleMm); },
         .set = [](Sn& s, const V& v) { s.view.distanceScaleMm = v.numbers[0]; }},
        {.key = "border",
         .option = "--border",
         .label = "Border",
         .type = T::Number,
         .parts = {{S::Border, 0, 1}},
         .metavar = "B",
         .help = "the border strength b",
         .fields = {F::Border},
         .preset = P::Always,
         .panel = {0, 1, 0.01},
         .get = [](const Sn& s) { return one(s.view.border); },
         .set = [](Sn& s, const V& v) { s.view.border = v.numbers[0]; }},
        {.key = "max_proximity_mm",
         .option = "--max-proximity",
         .label = "Proximity reach",
         .type = T::Number,
         .unit = "mm",
         .parts = {{S::MaxProximityMm, 1, 1000}},
         .metavar = "MM",
         .help = "how far distance importance looks for a focus",
         .fields = {F::MaxProximity},
         .preset = P::IfNamed,
         .panel = {10, 300, 1},
         .get = [](const Sn& s) { return one(s.view.maxProximityMm); },
         .set = [](Sn& s, const V& v) { s.view.maxProximityMm = v.numbers[0]; }},
        {.key = "inner_context",
         .option = "--inner-context",
         .label = "Inner context on",
         .type = T::Enum,
         .names = kOffOn,
         .help = "inside the hotspot, where no focus lies behind, the CT's grey values on the "
                 "hotspot's back, faint",
         .fields = {F::InnerContext},
         .preset = P::IfNamed,
         .get = [](const Sn& s) { return indexOf(int(s.view.innerContext)); },
         .set = [](Sn& s, const V& v) { s.view.innerContext = v.index == 1; }},
        {.key = "inner_context_opacity",
         .option = "--inner-context-opacity",
         .label = "Inner context",
         .type = T::Number,
         .parts = {{S::InnerContextOpacity, 0, 1}},
         .metavar = "A",
         .help = "the inner context's opacity",
         .fields = {F::InnerContextOpacity},
         .preset = P::IfNamed,
         .panel = {0.05, 1, 0.05},
         .get = [](const Sn& s) { return one(s.view.innerContextOpacity); },
         .set = [](Sn& s, const V& v) { s.view.innerContextOpacity = v.numbers[0]; }},
        {.key = "inner_context_window",
         .option = "--inner-context-window",
         .label = "Inner context: window, level",
         .type = T::Vec,
         .unit = "HU",
         .parts = {{S::InnerContextWindow, 1, 100000}, {S::InnerContextLevel, kHuMin, kHuMax}},
         .count = 2,
         .metavar = "W,L",
         .help = "the inner context's window and level (HU; converted where the values are not HU)",
         .form = "[window, level] in HU",
         .fields = {F::InnerContextWindow},
         .preset = P::IfNamed,
         .get =
             [](const Sn& s) {
                 return many({s.view.innerContextWindow, s.view.innerContextLevel});
             },
         .set =
             [](Sn& s, const V& v) {
                 s.view.innerContextWindow = v.numbers[0];
                 s.view.innerContextLevel = v.numbers[1];
             }},
        {.key = "crop_lps",
         .option = "--crop-lps",
         .label = "Crop",
         .type = T::VecOrNone,
         .unit = "mm",
         .parts = {{S::CropLpsMm, -kFar, kFar}},
         .count = 6,
         .metavar = "XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX",
         .help = "keep only that box (LPS) of every layer",
         .form = "[xmin, xmax, ymin, ymax, zmin, zmax] in mm, or null",
         .fields = {F::Crop},
         .preset = P::IfNamed,
         .invalid = cropOrdered,
         .get =
             [](const Sn& s) {
                 const auto& c = s.view.cropLps;
                 V v = c ? many({c->min.x, c->max.x, c->min.y, c->max.y, c->min.z, c->max.z})
                         : many({0, 0, 0, 0, 0, 0});
                 v.none = !c;
                 return v;
             },
         .set =
             [](Sn& s, const V& v) {
                 const auto& b = v.numbers;
                 if (v.none)
                     s.view.cropLps.reset();
                 else
                     s.view.cropLps = render::CropBox{{b[0], b[2], b[4]}, {b[1], b[3], b[5]}};
             }},
        {.key = "clip_planes",
         .type = T::Custom,
         .help = "--clip-plane",
         .fields = {F::ClipPlanes},
         .preset = P::IfNamed},
        {.key = "clip_at_hotspot",
         .option = "--clip-at-hotspot",
         .label = "Cut at the hotspot",
         .type = T::Bool,
         .help = "cut away what lies in front of the focus point, along the view",
         .fields = {F::ClipAtHotspot},
         .preset = P::IfNamed,
         .get = [](const Sn& s) { return flagOf(s.view.clipAtHotspot); },
         .set = [](Sn& s, const V& v) { s.view.clipAtHotspot = v.on; }},
        {.key = "cut_window",
         .option = "--cut-window",
         .label = "Cut faces: window, level",
         .type = T::Vec,
         .unit = "HU",
         .parts = {{S::CutWindow, 1, 100000}, {S::CutLevel, kHuMin, kHuMax}},
         .count = 2,
         .metavar = "W,L",
         .help = "cut faces show the CT's grey values at this window and level",
         .form = "[window, level] in HU",
         .fields = {F::CutWindow, F::CutLevel},
         .preset = P::IfNamed,
         .get =
             [](const Sn& s) {
                 return many({s.view.cutWindow, s.view.cutLevel});
             },
         .set =
             [](Sn& s, const V& v) {
                 s.view.cutWindow = v.numbers[0];
                 s.view.cutLevel = v.numbers[1];
             }},
        {.key = "smooth_thick_slices",
         .option = "--no-smooth",
         .label = "Smooth thick slices",
         .type = T::Bool,
         .help = "thick-slice CT: normals from the slices as they are, terraces and all",
         .fields = {F::SmoothThickSlices},
         .preset = P::IfNamed,
         .flagSets = false,
         .get = [](const Sn& s) { return flagOf(s.view.smoothThickSlices); },
         .set = [](Sn& s, const V& v) { s.view.smoothThickSlices = v.on; }},
        {.key = "ambient",
         .option = "--ambient",
         .label = "Ambient",
         .type = T::Number,
         .parts = {{S::Ambient, 0, 1}},
         .metavar = "KA",
         .help = "the diffuse shader's ambient term",
         .fields = {F::Ambient},
         .get = [](const Sn& s) { return one(s.view.ambient); },
         .set = [](Sn& s, const V& v) { s.view.ambient = v.numbers[0]; }},
        {.key = "light_deg",
         .option = "--light",
         .label = "Light",
         .type = T::Vec,
         .unit = "degrees",
         .parts = {{S::LightAzimuthDeg, -180, 180}, {S::LightElevationDeg, -90, 90}},
         .count = 2,
         .metavar = "AZ,EL",
         .help = "the light, from the eye about the screen's up and right axes (0,0: a "
                 "headlight)",
         .form = "[azimuth, elevation] in degrees",
         .fields = {F::LightAzimuth, F::LightElevation},
         .preset = P::IfNamed,
         .get =
             [](const Sn& s) {
                 return many({s.view.lightAzimuthDeg, s.view.lightElevationDeg});
             },
         .set =
             [](Sn& s, const V& v) {
                 s.view.lightAzimuthDeg = v.numbers[0];
                 s.view.lightElevationDeg = v.numbers[1];
             }},
        {.key = "light_offset_mm",
         .option = "--light-offset",
         .type = T::Vec,
         .unit = "mm",
         .parts = {{S::LightOffsetMm, -kFar, kFar}},
         .count = 3,
         .metavar = "X,Y,Z",
         .help = "the light moved by this much (LPS)",
         .form = "[x, y, z] in mm",
         .fields = {F::LightOffset},
         .get = [](const Sn& s) { return vec3(s.view.lightOffsetMm); },
         .set = [](Sn& s, const V& v) { s.view.lightOffsetMm = vec3From(v); }},
        {.key = "background",
         .label = "Background",
         .type = T::Color,
         .parts = {kColor},
         .count = 3,
         .help = "the background colour",
         .form = "[r, g, b] in 0..1 or \"#rrggbb\"",
         .fields = {F::Background},
         .get = [](const Sn& s) { return colorOf(s.view.background); },
         .set = [](Sn& s, const V& v) { s.view.background = colorFrom(v); }},
        {.key = "transparent",
         .option = "--transparent",
         .type = T::Bool,
         .help = "an alpha background",
         .fields = {F::Transparent},
         .get = [](const Sn& s) { return flagOf(s.view.transparentBackground); },
         .set = [](Sn& s, const V& v) { s.view.transparentBackground = v.on; }},
        {.key = "step_voxels",
         .option = "--step",
         .type = T::Number,
         .unit = "voxels",
         .parts = {{S::StepVoxels, 0.01, 4}},
         .metavar = "VOXELS",
         .help = "the ray-march step along the ray's dominant axis",
         .fields = {F::Step},
         .get = [](const Sn& s) { return one(s.view.stepVoxels); },
         .set = [](Sn& s, const V& v) { s.view.stepVoxels = v.numbers[0]; }},
        {.key = "empty_space_skipping",
         .option = "--no-skip",
         .type = T::Bool,
         .help = "no empty-space skipping",
         .fields = {F::EmptySpaceSkipping},
         .flagSets = false,
         .get = [](const Sn& s) { return flagOf(s.view.emptySpaceSkipping); },
         .set = [](Sn& s, const V& v) { s.view.emptySpaceSkipping = v.on; }},
        {.key = "debug_view",
         .option = "--debug-view",
         .label = "Debug view",
         .type = T::Enum,
         .names = render::enumNames<render::DebugView>(),
         .help = "an intermediate texture instead of the image (the paper's Fig. 7)",
         .fields = {F::DebugView},
         .get = [](const Sn& s) { return indexOf(s.view.debugView); },
         .set = [](Sn& s, const V& v) { s.view.debugView = render::DebugView(v.index); }},
        {.key = "debug_layer",
         .option = "--debug-layer",
         .type = T::Whole,
         .parts = {{S::DebugLayer, 0, maxLayer, true}},
         .metavar = "I",
         .help = "the layer a debug view shows",
         .fields = {F::DebugLayer},
         .get = [](const Sn& s) { return one(s.view.debugLayer); },
         .set = [](Sn& s, const V& v) { s.view.debugLayer = int(v.numbers[0]); }},
        {.key = "slices.window",
         .label = "Window",
         .type = T::Number,
         .unit = "HU",
         .parts = {{S::SliceWindow, 1, 100000}},
         .help = "the 2D slice views' window",
         .get = [](const Sn& s) { return one(s.sliceWindow); },
         .set = [](Sn& s, const V& v) { s.sliceWindow = v.numbers[0]; }},
        {.key = "slices.level",
         .label = "Level",
         .type = T::Number,
         .unit = "HU",
         .parts = {{S::SliceLevel, kHuMin, kHuMax}},
         .help = "the 2D slice views' level",
         .get = [](const Sn& s) { return one(s.sliceLevel); },
         .set = [](Sn& s, const V& v) { s.sliceLevel = v.numbers[0]; }},
        {.key = "target_fps",
         .label = "Frames per second while the camera moves",
         .type = T::Number,
         .unit = "fps",
         .parts = {{S::TargetFps, 1, 120}},
         .help = "the window's frame rate while the camera moves: fewer rays, then the full frame",
         .get = [](const Sn& s) { return one(s.targetFps); },
         .set = [](Sn& s, const V& v) { s.targetFps = v.numbers[0]; }},
        // Options of the command line that are no setting of a view, ranged here all the same.
        {.option = "--frames",
         .type = T::Whole,
         .parts = {{S::Frames, 0, 100000, true}},
         .metavar = "N",
         .help = "with --timing: render N camera positions on an orbit"},
        {.option = "--hotspot-frames",
         .type = T::Whole,
         .parts = {{S::HotspotFrames, 0, 100000, true}},
         .metavar = "M",
         .help = "with --timing: then move the hotspot M times"},
    };
}

// The keys of one layer, in the order a session file lists them. The command line gives layers
// as specifications (--context iso:-500,shader=skin), parsed in app/cli/CliOptions.cpp.
std::vector<SettingRow> makeLayerSchema() {
    using L = render::Layer;
    return {
        {.key = "layers[].role",
         .label = "Role",
         .type = T::Enum,
         .names = render::enumNames<render::LayerRole>(),
         .fields = {F::LayerRole},
         .getLayer = [](const L& l) { return indexOf(l.role); },
         .setLayer = [](L& l, const V& v) { l.role = render::LayerRole(v.index); }},
        {.key = "layers[].source",
         .type = T::Enum,
         .names = render::enumNames<render::LayerSource>(),
         .fields = {F::LayerSource},
         .getLayer = [](const L& l) { return indexOf(l.source); },
         .setLayer = [](L& l, const V& v) { l.source = render::LayerSource(v.index); }},
        {.key = "layers[].iso_hu",
         .option = "iso",
         .label = "Iso-value",
         .type = T::Number,
         .unit = "HU",
         .parts = {{S::IsoHu, kHuMin, kHuMax}},
         .fields = {F::LayerIso},
         .getLayer = [](const L& l) { return one(l.isoHu); },
         .setLayer = [](L& l, const V& v) { l.isoHu = v.numbers[0]; }},
        {.key = "layers[].segments",
         .option = "segment",
         .type = T::WholeList,
         .parts = {{S::SegmentValue, 1, 65535, true}},
         .form = "a list of label values",
         .fields = {F::LayerSegments},
         .getLayer =
             [](const L& l) {
                 return many(std::vector<double>(l.segments.begin(), l.segments.end()));
             },
         .setLayer = [](L& l,
                        const V& v) { l.segments.assign(v.numbers.begin(), v.numbers.end()); }},
        {.key = "layers[].name",
         .type = T::Text,
         .fields = {F::LayerName},
         .getLayer = [](const L& l) { return textOf(l.name); },
         .setLayer = [](L& l, const V& v) { l.name = v.text; }},
        {.key = "layers[].transfer_function",
         .option = "tf",
         .label = "Transfer function",
         .type = T::Text,
         .fields = {F::LayerTransferFunction},
         .getLayer = [](const L& l) { return textOf(l.transferFunction); },
         .setLayer = [](L& l, const V& v) { l.transferFunction = v.text; }},
        {.key = "layers[].mesh",
         .type = T::Text,
         .fields = {F::LayerMesh},
         .getLayer = [](const L& l) { return textOf(l.meshPath); },
         .setLayer = [](L& l, const V& v) { l.meshPath = v.text; }},
        {.key = "layers[].shader",
         .option = "shader",
         .label = "Shader",
         .type = T::Enum,
         .names = render::enumNames<render::SurfaceShader>(),
         .fields = {F::LayerShader},
         .getLayer = [](const L& l) { return indexOf(l.shader); },
         .setLayer = [](L& l, const V& v) { l.shader = render::SurfaceShader(v.index); }},
        {.key = "layers[].color",
         .option = "color",
         .label = "Colour",
         .type = T::Color,
         .parts = {kColor},
         .count = 3,
         .form = "[r, g, b] in 0..1 or \"#rrggbb\"",
         .fields = {F::LayerColor},
         .getLayer = [](const L& l) { return colorOf(l.color); },
         .setLayer = [](L& l, const V& v) { l.color = colorFrom(v); }},
        {.key = "layers[].visible",
         .label = "Visible",
         .type = T::Bool,
         .fields = {F::LayerVisible},
         .getLayer = [](const L& l) { return flagOf(l.visible); },
         .setLayer = [](L& l, const V& v) { l.visible = v.on; }},
        {.key = "layers[].opacity",
         .option = "opacity",
         .label = "Opacity",
         .type = T::Number,
         .parts = {kColor},
         .fields = {F::LayerOpacity},
         .getLayer = [](const L& l) { return one(double(l.opacity)); },
         .setLayer = [](L& l, const V& v) { l.opacity = float(v.numbers[0]); }},
    };
}

#pragma GCC diagnostic pop

const std::vector<SettingRow>& schemaRows() {
    static const std::vector<SettingRow> rows = makeSchema();
    return rows;
}

const std::vector<SettingRow>& layerRows() {
    static const std::vector<SettingRow> rows = makeLayerSchema();
    return rows;
}

// The row and place of every Setting: the first row that names it.
struct PartOf {
    const SettingRow* row = nullptr;
    std::size_t index = 0;
};

const std::vector<PartOf>& partsOf() {
    static const std::vector<PartOf> parts = [] {
        std::vector<PartOf> out(std::size_t(Setting::HotspotFrames) + 1);
        for (const auto* rows : {&schemaRows(), &layerRows()})
            for (const SettingRow& r : *rows)
                for (std::size_t i = 0; i < r.parts.size(); ++i) {
                    PartOf& p = out.at(std::size_t(r.parts[i].id));
                    if (!p.row)
                        p = {&r, i};
                }
        return out;
    }();
    return parts;
}

bool isWhole(const SettingRow& r, std::size_t i) {
    return r.type == T::Whole || r.type == T::WholeList || r.parts.at(i).whole;
}

}  // namespace

// ---- Rows.

std::string_view SettingRow::section() const {
    const auto dot = key.find('.');
    return dot == std::string_view::npos ? std::string_view{} : key.substr(0, dot);
}

std::string_view SettingRow::name() const {
    const auto dot = key.find('.');
    return dot == std::string_view::npos ? key : key.substr(dot + 1);
}

Setting SettingRow::part(std::size_t i) const {
    if (parts.empty())
        throw std::logic_error("settings schema: \"" + std::string(key) + "\" has no numbers");
    return parts[std::min(i, parts.size() - 1)].id;
}

std::span<const SettingRow> settingsSchema() {
    return schemaRows();
}
std::span<const SettingRow> layerSchema() {
    return layerRows();
}

const SettingRow* findSettingByKey(std::string_view key) {
    for (const auto* rows : {&schemaRows(), &layerRows()})
        for (const SettingRow& r : *rows)
            if (!r.key.empty() && r.key == key)
                return &r;
    return nullptr;
}

const SettingRow* findSettingByOption(std::string_view option) {
    const auto rows = rowsOfOption(option);
    return rows.empty() ? nullptr : rows.front();
}

const SettingRow& settingRow(Setting s) {
    const PartOf& p = partsOf().at(std::size_t(s));
    if (!p.row)
        throw std::logic_error("settings schema: no row names this Setting");
    return *p.row;
}

std::vector<const SettingRow*> rowsOfOption(std::string_view option) {
    std::vector<const SettingRow*> out;
    if (option.rfind("--", 0) != 0)
        return out;  // the layer rows' "iso", "shader" are no options
    for (const SettingRow& r : schemaRows())
        if (r.option == option)
            out.push_back(&r);
    std::stable_sort(out.begin(), out.end(), [](const SettingRow* a, const SettingRow* b) {
        return a->optionPart < b->optionPart;
    });
    return out;
}

// ---- Ranges.

const std::vector<SettingRange>& settingRanges() {
    static const std::vector<SettingRange> table = [] {
        std::vector<SettingRange> out;
        for (std::size_t s = 0; s < partsOf().size(); ++s) {
            const PartOf& p = partsOf()[s];
            if (!p.row)
                throw std::logic_error("settings schema: no row names Setting " +
                                       std::to_string(s));
            const SettingRow& r = *p.row;
            const SettingRow::Part& part = r.parts[p.index];
            const V v = defaultValue(r);
            // A Vec's number, or the one number of the rest; a list without values: its minimum.
            const std::size_t i = r.optionPart >= 0 ? 0 : p.index;
            double def =
                i < v.numbers.size() ? v.numbers[i] : std::max(part.min, std::min(0.0, part.max));
            if (v.none || !std::isfinite(def))
                def = std::clamp(0.0, part.min, part.max);
            out.push_back({Setting(s), r.key, r.option, part.min, part.max, def,
                           isWhole(r, p.index), r.unit});
        }
        return out;
    }();
    return table;
}

const SettingRange& settingRange(Setting s) {
    const auto& t = settingRanges();
    const std::size_t i = std::size_t(s);
    if (i >= t.size() || t[i].setting != s)
        throw std::logic_error("settings table out of order");
    return t[i];
}

bool inRange(Setting s, double v) {
    const SettingRange& r = settingRange(s);
    return std::isfinite(v) && v >= r.min && v <= r.max && (!r.whole || v == std::floor(v));
}

std::string allowedRange(Setting s) {
    const SettingRange& r = settingRange(s);
    std::string out = std::string(r.whole ? "whole numbers" : "values") + " from " +
                      formatNumber(r.min) + " to " + formatNumber(r.max);
    if (!r.unit.empty())
        out += " " + std::string(r.unit);
    return out;
}

double checkOption(Setting s, double v, std::string_view option) {
    if (inRange(s, v))
        return v;
    const std::string name(option.empty() ? settingRange(s).option : option);
    throw UsageError(name + ": " + formatNumber(v) + " is out of range; allowed are " +
                     allowedRange(s));
}

double checkValue(Setting s, double v, const std::string& what, std::string_view key) {
    if (inRange(s, v))
        return v;
    const std::string name(key.empty() ? settingRange(s).key : key);
    throw InputError(what + ": \"" + name + "\" = " + formatNumber(v) +
                     " is out of range; allowed are " + allowedRange(s));
}

// ---- Values.

namespace {

double parseNumberText(const std::string& text, std::string_view option) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
        throw UsageError(std::string(option) + ": \"" + text + "\" is not a number");
    return v;
}

std::vector<double> parseNumberList(const std::string& text, std::size_t n, char sep,
                                    std::string_view option, std::string_view metavar) {
    std::vector<double> out;
    std::stringstream ss(text);
    std::string part;
    while (std::getline(ss, part, sep))
        out.push_back(parseNumberText(part, option));
    if (out.size() != n || (!text.empty() && text.back() == sep))
        throw UsageError(std::string(option) + ": expected " + std::to_string(n) + " numbers" +
                         (metavar.empty() ? "" : " " + std::string(metavar)) + " separated by '" +
                         std::string(1, sep) + "', got \"" + text + "\"");
    return out;
}

}  // namespace

SettingValue parseOptionValue(const SettingRow& row, const std::string& text,
                              std::string_view option) {
    V v;
    switch (row.type) {
        case T::Number:
        case T::Whole:
            v.numbers = {parseNumberText(text, option)};
            break;
        case T::Bool:
            v.on = row.flagSets;
            break;
        case T::Enum:
            v.index = -1;
            for (std::size_t i = 0; i < row.names.size(); ++i)
                if (row.names[i] == text)
                    v.index = int(i);
            if (v.index < 0)
                throw UsageError(std::string(option) + ": \"" + text + "\" is not one of " +
                                 render::namesInWords(row.names));
            break;
        case T::NumberOrOff:
            if (text == "off")
                v.none = true;
            else
                v.numbers = {parseNumberText(text, option)};
            break;
        case T::Vec:
        case T::VecOrNone:
        case T::Color:
            v.numbers = parseNumberList(text, row.count, row.separator, option, row.metavar);
            break;
        case T::Text:
            v.text = text;
            break;
        case T::WholeList:
            for (std::size_t from = 0; from <= text.size();) {
                const std::size_t to = std::min(text.find('+', from), text.size());
                v.numbers.push_back(parseNumberText(text.substr(from, to - from), option));
                from = to + 1;
            }
            break;
        case T::Custom:
            throw std::logic_error("settings schema: a Custom row has no option value");
    }
    checkOptionValue(row, v, option);
    return v;
}

std::vector<std::pair<const SettingRow*, SettingValue>> parseOptionValues(std::string_view option,
                                                                          const std::string& text) {
    const std::vector<const SettingRow*> rows = rowsOfOption(option);
    std::vector<std::pair<const SettingRow*, SettingValue>> out;
    if (rows.size() == 1)
        out.emplace_back(rows[0], parseOptionValue(*rows[0], text, option));
    if (rows.size() < 2)
        return out;
    const std::vector<double> numbers =
        parseNumberList(text, rows.size(), rows[0]->separator, option, rows[0]->metavar);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        V v = one(numbers[i]);
        checkOptionValue(*rows[i], v, option);
        out.emplace_back(rows[i], std::move(v));
    }
    return out;
}

void checkOptionValue(const SettingRow& row, const SettingValue& v, std::string_view option) {
    if (!v.none)
        for (std::size_t i = 0; i < v.numbers.size(); ++i)
            checkOption(row.part(i), v.numbers[i], option);
    if (row.type == T::Enum && (v.index < 0 || std::size_t(v.index) >= row.names.size()))
        throw UsageError(std::string(option) + ": expected " + render::namesInWords(row.names));
    if (row.invalid)
        if (const char* why = row.invalid(v))
            throw UsageError(std::string(option) + ": " + std::string(row.metavar) +
                             (row.unit.empty() ? "" : " in " + std::string(row.unit)) + ", " + why);
}

void checkFileValue(const SettingRow& row, const SettingValue& v, const std::string& what) {
    if (!v.none)
        for (std::size_t i = 0; i < v.numbers.size(); ++i)
            checkValue(row.part(i), v.numbers[i], what, row.key);
    if (row.type == T::Enum && (v.index < 0 || std::size_t(v.index) >= row.names.size()))
        throw InputError(what + ": \"" + std::string(row.key) + "\" must be one of " +
                         render::namesInWords(row.names));
    if (row.invalid)
        if (const char* why = row.invalid(v))
            throw InputError(what + ": \"" + std::string(row.key) + "\": " + why);
}

std::string formatValue(const SettingRow& row, const SettingValue& v) {
    switch (row.type) {
        case T::Bool:
            return v.on ? "true" : "false";
        case T::Enum:
            return v.index >= 0 && std::size_t(v.index) < row.names.size()
                       ? std::string(row.names[v.index])
                       : "?";
        case T::Text:
            return v.text;
        case T::Custom:
            return "";
        case T::NumberOrOff:
            if (v.none)
                return "off";
            break;
        case T::VecOrNone:
            if (v.none)
                return "none";
            break;
        default:
            break;
    }
    std::string out;
    for (std::size_t i = 0; i < v.numbers.size(); ++i)
        out += (i ? std::string(1, row.type == T::WholeList ? '+' : row.separator) : "") +
               formatNumber(v.numbers[i]);
    return out;
}

SettingValue defaultValue(const SettingRow& row) {
    static const Session fresh;  // one, not a temporary: GCC 12 -O3 warns falsely about that
    if (row.get)
        return row.get(fresh);
    if (row.getLayer)
        return row.getLayer(render::Layer{});
    return {};
}

std::string settingsHelp() {
    constexpr std::size_t kColumn = 30, kWidth = 100;
    std::string out;
    for (const SettingRow& r : schemaRows()) {
        if (r.option.empty() || r.optionPart > 0)
            continue;
        const std::vector<const SettingRow*> rows = rowsOfOption(r.option);
        std::string metavar(r.metavar);
        if (r.type == T::Enum)
            for (std::size_t i = 0; i < r.names.size(); ++i)
                metavar += (i ? "|" : "") + std::string(r.names[i]);
        // The unit, the ranges (each once) and the default, of every row the option sets.
        std::vector<std::string> ranges;
        std::string def;
        for (const SettingRow* p : rows) {
            for (const Part& part : p->parts) {
                const std::string range = formatNumber(part.min) + " to " + formatNumber(part.max);
                if (std::find(ranges.begin(), ranges.end(), range) == ranges.end())
                    ranges.push_back(range);
            }
            if (p->get && p->type != T::Bool)
                def += (def.empty() ? "" : ",") + formatValue(*p, defaultValue(*p));
        }
        std::string facts = r.unit.empty() || ranges.empty() ? "" : std::string(r.unit);
        for (const std::string& range : ranges)
            facts += (facts.empty() ? "" : ", ") + range;
        if (!def.empty())
            facts += (facts.empty() ? "" : "; ") + std::string("default ") + def;
        std::string text = std::string(r.help) + (facts.empty() ? "" : " (" + facts + ")");
        // The option in the first column, the text wrapped in the second.
        std::string line = "  " + std::string(r.option) + (metavar.empty() ? "" : " " + metavar);
        if (line.size() + 1 > kColumn) {
            out += line + "\n";
            line.clear();
        }
        line.resize(kColumn, ' ');
        std::istringstream words(text);
        std::string word;
        bool first = true;
        while (words >> word) {
            if (!first && line.size() + 1 + word.size() > kWidth) {
                out += line + "\n";
                line = std::string(kColumn, ' ');
                first = true;
            }
            line += (first ? "" : " ") + word;
            first = false;
        }
        out += line + "\n";
    }
    return out;
}

double zoomedBy(double zoom, double factor) {
    return std::clamp(zoom * factor, kZoomMin, kZoomMax);
}

}  // namespace clearview::app
