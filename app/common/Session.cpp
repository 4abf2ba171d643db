#include "app/common/Session.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "app/common/SettingsRanges.h"
#include "io/data/AtomicFile.h"
#include "io/data/BoundedFile.h"
#include "io/data/Error.h"

namespace cv::app {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

namespace {

// A value as a message quotes it: the string "front", the number 5, an object.
std::string describe(const json& v) {
    if (v.is_string()) return "the text \"" + v.get<std::string>().substr(0, 60) + "\"";
    if (v.is_number()) return "the number " + formatNumber(v.get<double>());
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_null()) return "null";
    return std::string(v.is_array() ? "a list" : "an object");
}

// Every key of `obj` must be one of `keys`: a misspelt or foreign setting is not silently lost.
void onlyKeys(const json& obj, const std::vector<std::string>& keys, const std::string& what, const std::string& prefix) {
    for (auto it = obj.begin(); it != obj.end(); ++it)
        if (std::find(keys.begin(), keys.end(), it.key()) == keys.end())
            throw InputError(what + ": unknown key \"" + prefix + it.key() +
                             "\" (a misspelt setting, or one this version of ClearView does not have)");
}

// The object under `key`, or null when there is none.
const json* section(const json& j, const char* key, const std::string& what) {
    if (!j.contains(key)) return nullptr;
    const json& v = j.at(key);
    if (!v.is_object())
        throw InputError(what + ": \"" + key + "\" must be an object of settings {...}, not " + describe(v));
    return &v;
}

// A number checked against its setting's range (app/common/SettingsRanges.h).
double checkedNumber(const json& v, Setting s, const std::string& what, std::string_view key,
                     const char* expected = "a number") {
    if (!v.is_number()) throw InputError(what + ": \"" + std::string(key) + "\" must be " + expected + ", not " + describe(v));
    return checkValue(s, v.get<double>(), what, key);
}

double number(const json& j, const char* key, double fallback, Setting s, const std::string& what,
              std::string_view keyName = {}) {
    if (!j.contains(key)) return fallback;
    return checkedNumber(j.at(key), s, what, keyName.empty() ? settingRange(s).key : keyName);
}

// An integer within [lo, hi] (the version); checked before any conversion, which would be
// undefined for out-of-range values.
int integer(const json& v, const std::string& what, const char* key, double lo, double hi) {
    if (!v.is_number()) throw InputError(what + ": \"" + std::string(key) + "\" must be a number, not " + describe(v));
    const double d = v.get<double>();
    if (!std::isfinite(d) || d != std::floor(d) || d < lo || d > hi)
        throw InputError(what + ": \"" + std::string(key) + "\" must be a whole number in " +
                         std::to_string(long(lo)) + ".." + std::to_string(long(hi)));
    return int(d);
}

std::string text(const json& j, const char* key, const std::string& fallback, const std::string& what,
                 std::string_view keyName) {
    if (!j.contains(key)) return fallback;
    const json& v = j.at(key);
    if (!v.is_string()) throw InputError(what + ": \"" + std::string(keyName) + "\" must be text, not " + describe(v));
    return v.get<std::string>();
}

bool flag(const json& j, const char* key, bool fallback, const std::string& what, std::string_view keyName) {
    if (!j.contains(key)) return fallback;
    const json& v = j.at(key);
    if (!v.is_boolean())
        throw InputError(what + ": \"" + std::string(keyName) + "\" must be true or false, not " + describe(v));
    return v.get<bool>();
}

template <typename E>
E named(const json& j, const char* key, E fallback, bool (*parse)(const std::string&, E&), const std::string& what,
        std::string_view keyName) {
    if (!j.contains(key)) return fallback;
    const std::string s = text(j, key, "", what, keyName);
    E out{};
    if (!parse(s, out))
        throw InputError(what + ": \"" + std::string(keyName) + "\" has the unknown value \"" + s + "\"");
    return out;
}

std::array<float, 3> parseHexColor(const std::string& s, const std::string& what, std::string_view key) {
    const std::string bad = what + ": \"" + std::string(key) + "\": colour \"" + s + "\" is not #rrggbb";
    if (s.size() != 7 || s[0] != '#') throw InputError(bad);
    std::array<float, 3> c{};
    for (int i = 0; i < 3; ++i) {
        char* end = nullptr;
        const std::string part = s.substr(std::size_t(1 + 2 * i), 2);
        const long v = std::strtol(part.c_str(), &end, 16);
        if (*end || !std::isxdigit(static_cast<unsigned char>(part[0]))) throw InputError(bad);
        c[std::size_t(i)] = float(v) / 255.0f;
    }
    return c;
}

// A colour as [r, g, b] in 0..1 or as "#rrggbb".
std::array<float, 3> colorFrom(const json& j, const std::string& what, std::string_view key) {
    if (j.is_string()) return parseHexColor(j.get<std::string>(), what, key);
    if (!j.is_array() || j.size() != 3)
        throw InputError(what + ": \"" + std::string(key) + "\": a colour is [r, g, b] in 0..1 or \"#rrggbb\"");
    std::array<float, 3> c{};
    for (std::size_t i = 0; i < 3; ++i) c[i] = float(checkedNumber(j[i], Setting::ColorComponent, what, key));
    return c;
}

ojson vec(Vec3 v) { return {v.x, v.y, v.z}; }

Vec3 vecFrom(const json& j, Setting s, const std::string& what, std::string_view key) {
    if (!j.is_array() || j.size() != 3)
        throw InputError(what + ": \"" + std::string(key) + "\" must be three numbers [x, y, z]");
    return {checkedNumber(j[0], s, what, key), checkedNumber(j[1], s, what, key), checkedNumber(j[2], s, what, key)};
}

bool parseRole(const std::string& s, render::LayerRole& r) {
    if (s == "context") r = render::LayerRole::Context;
    else if (s == "focus") r = render::LayerRole::Focus;
    else return false;
    return true;
}

bool parseSource(const std::string& s, render::LayerSource& r) {
    for (int i = 0; i < 4; ++i)
        if (s == render::toString(render::LayerSource(i))) {
            r = render::LayerSource(i);
            return true;
        }
    return false;
}

bool parseDebug(const std::string& s, render::DebugView& d) {
    const char* names[] = {"off", "positions", "normals", "curvature", "importance"};
    for (int i = 0; i < 5; ++i)
        if (s == names[i]) {
            d = render::DebugView(i);
            return true;
        }
    return false;
}

ojson clipPlanesJson(const std::vector<render::ClipPlane>& planes) {
    ojson list = ojson::array();
    for (const render::ClipPlane& p : planes) list.push_back({{"point", vec(p.point)}, {"normal", vec(p.normal)}});
    return list;
}

// crop_lps [xmin, xmax, ymin, ymax, zmin, zmax] or null, clip_planes [{point, normal}],
// clip_at_hotspot, cut_window [window, level].
void readCuts(const json& j, render::ViewSettings& v, const std::string& what) {
    if (j.contains("crop_lps") && !j.at("crop_lps").is_null()) {
        const json& c = j.at("crop_lps");
        if (!c.is_array() || c.size() != 6)
            throw InputError(what + ": \"crop_lps\" must be [xmin, xmax, ymin, ymax, zmin, zmax] in mm");
        double b[6];
        for (std::size_t k = 0; k < 6; ++k) b[k] = checkedNumber(c[k], Setting::CropLpsMm, what, "crop_lps");
        if (!(b[0] < b[1] && b[2] < b[3] && b[4] < b[5]))
            throw InputError(what + ": \"crop_lps\" needs each minimum below its maximum");
        v.cropLps = render::CropBox{{b[0], b[2], b[4]}, {b[1], b[3], b[5]}};
    }
    if (j.contains("clip_planes")) {
        const json& list = j.at("clip_planes");
        if (!list.is_array() || int(list.size()) > render::ViewSettings::kMaxClipPlanes)
            throw InputError(what + ": \"clip_planes\" must be a list of at most " +
                             std::to_string(render::ViewSettings::kMaxClipPlanes) + " {point, normal}");
        for (const json& p : list) {
            if (!p.is_object()) throw InputError(what + ": a clip plane is {\"point\": [x, y, z], \"normal\": [x, y, z]}");
            onlyKeys(p, {"point", "normal"}, what, "clip_planes.");
            if (!p.contains("point") || !p.contains("normal"))
                throw InputError(what + ": a clip plane needs its \"point\" and its \"normal\"");
            const Vec3 n = vecFrom(p.at("normal"), Setting::HotspotLpsMm, what, "clip_planes.normal");
            if (!(length(n) > 1e-9)) throw InputError(what + ": a clip plane's normal must not be zero");
            // Kept as written when it is a unit vector already, so that a session reads back exactly.
            v.clipPlanes.push_back({vecFrom(p.at("point"), Setting::HotspotLpsMm, what, "clip_planes.point"),
                                    std::abs(length(n) - 1) < 1e-12 ? n : normalize(n)});
        }
    }
    v.clipAtHotspot = flag(j, "clip_at_hotspot", v.clipAtHotspot, what, "clip_at_hotspot");
    if (j.contains("cut_window")) {
        const json& w = j.at("cut_window");
        if (!w.is_array() || w.size() != 2) throw InputError(what + ": \"cut_window\" must be [window, level] in HU");
        v.cutWindow = checkedNumber(w[0], Setting::CutWindow, what, "cut_window");
        v.cutLevel = checkedNumber(w[1], Setting::CutLevel, what, "cut_window");
    }
}

}  // namespace

ojson sessionToJson(const Session& s) {
    const render::ViewSettings& v = s.view;
    ojson layers = ojson::array();
    for (const render::Layer& l : v.layers)
        layers.push_back({{"role", render::toString(l.role)},
                          {"source", render::toString(l.source)},
                          {"iso_hu", l.isoHu},
                          {"segments", l.segments},
                          {"name", l.name},
                          {"transfer_function", l.transferFunction},
                          {"mesh", l.meshPath},
                          {"shader", render::toString(l.shader)},
                          {"color", l.color},  // RGB 0..1, exact; "#rrggbb" is read too
                          {"visible", l.visible}});
    const char* debug[] = {"off", "positions", "normals", "curvature", "importance"};
    return {{"version", Session::kVersion},
            {"input",
             {{"dicom", s.study.dicomFolder},
              {"series", s.study.series},
              {"volume", s.study.volumeFile},
              {"labels", s.study.labelsFile},
              {"label_names", s.study.labelNames},
              {"sample", s.study.sample},
              {"remove_table", s.study.removeTable}}},
            {"size", {s.width, s.height}},
            {"layers", layers},
            {"camera",
             {{"view", render::toString(v.camera.view)},
              {"azimuth_deg", v.camera.azimuthDeg},
              {"elevation_deg", v.camera.elevationDeg},
              {"zoom", v.camera.zoom},
              {"pan_mm", {v.camera.panRightMm, v.camera.panUpMm}}}},
            {"hotspot_lps", v.hasFocusPoint ? vec(v.focusPoint) : ojson(nullptr)},
            {"radius_mm", v.radiusMm},
            {"hotspot_shape", render::toString(v.hotspotShape)},
            {"focus_depth_mm", v.focusDepthMm ? ojson(*v.focusDepthMm) : ojson("off")},
            {"context_weight", v.contextWeight},
            {"importance", render::toString(v.importance)},
            {"distance_scale_mm", v.distanceScaleMm},
            {"border", v.border},
            {"max_proximity_mm", v.maxProximityMm},
            {"crop_lps", v.cropLps ? ojson{v.cropLps->min.x, v.cropLps->max.x, v.cropLps->min.y, v.cropLps->max.y,
                                           v.cropLps->min.z, v.cropLps->max.z}
                                   : ojson(nullptr)},
            {"clip_planes", clipPlanesJson(v.clipPlanes)},
            {"clip_at_hotspot", v.clipAtHotspot},
            {"cut_window", {v.cutWindow, v.cutLevel}},
            {"smooth_thick_slices", v.smoothThickSlices},
            {"ambient", v.ambient},
            {"light_deg", {v.lightAzimuthDeg, v.lightElevationDeg}},
            {"light_offset_mm", vec(v.lightOffsetMm)},
            {"background", v.background},
            {"transparent", v.transparentBackground},
            {"step_voxels", v.stepVoxels},
            {"empty_space_skipping", v.emptySpaceSkipping},
            {"debug_view", debug[int(v.debugView)]},
            {"debug_layer", v.debugLayer},
            {"slices", {{"window", s.sliceWindow}, {"level", s.sliceLevel}}}};
}

Session sessionFromJson(const json& j, const std::string& what, const std::vector<std::string>& extraKeys) {
    Session s;
    try {
        if (!j.is_object()) throw InputError(what + ": a session is a JSON object");
        std::vector<std::string> topKeys = {"version",      "input",          "size",
                                            "layers",       "camera",         "hotspot_lps",
                                            "radius_mm",    "hotspot_shape",  "focus_depth_mm",
                                            "context_weight", "importance",   "distance_scale_mm",
                                            "border",       "max_proximity_mm", "ambient",
                                            "light_offset_mm", "background",  "transparent",
                                            "crop_lps",     "clip_planes",    "clip_at_hotspot",
                                            "cut_window",   "smooth_thick_slices", "light_deg",
                                            "step_voxels",  "empty_space_skipping", "debug_view",
                                            "debug_layer",  "slices"};
        topKeys.insert(topKeys.end(), extraKeys.begin(), extraKeys.end());
        onlyKeys(j, topKeys, what, "");
        const int version = j.contains("version") ? integer(j.at("version"), what, "version", -1e6, 1e6) : 0;
        if (version != Session::kVersion)
            throw InputError(what + ": session version " + std::to_string(version) + " (this program reads version " +
                             std::to_string(Session::kVersion) + ")");
        if (const json* in = section(j, "input", what)) {
            onlyKeys(*in, {"dicom", "series", "volume", "labels", "label_names", "sample", "remove_table"}, what,
                     "input.");
            s.study.dicomFolder = text(*in, "dicom", "", what, "input.dicom");
            s.study.series = text(*in, "series", "", what, "input.series");
            s.study.volumeFile = text(*in, "volume", "", what, "input.volume");
            s.study.labelsFile = text(*in, "labels", "", what, "input.labels");
            s.study.labelNames = text(*in, "label_names", "", what, "input.label_names");
            s.study.sample = text(*in, "sample", "", what, "input.sample");
            s.study.removeTable = flag(*in, "remove_table", false, what, "input.remove_table");
        }
        if (j.contains("size")) {
            const json& sz = j.at("size");
            if (!sz.is_array() || sz.size() != 2) throw InputError(what + ": \"size\" is [width, height] in pixels");
            s.width = int(checkedNumber(sz[0], Setting::Width, what, "size"));
            s.height = int(checkedNumber(sz[1], Setting::Height, what, "size"));
        }
        render::ViewSettings& v = s.view;
        if (j.contains("layers")) {
            const json& list = j.at("layers");
            if (!list.is_array()) throw InputError(what + ": \"layers\" is a list of layers");
            if (int(list.size()) > render::ViewSettings::kMaxLayers)
                throw InputError(what + ": more layers than " + std::to_string(render::ViewSettings::kMaxLayers));
            v.layers.clear();
            for (const json& l : list) {
                if (!l.is_object()) throw InputError(what + ": each of \"layers\" is an object of layer settings");
                onlyKeys(l,
                         {"role", "source", "iso_hu", "segments", "name", "transfer_function", "mesh", "shader", "color",
                          "visible"},
                         what, "layers[].");
                render::Layer layer;
                layer.role = named<render::LayerRole>(l, "role", layer.role, parseRole, what, "layers[].role");
                layer.source = named<render::LayerSource>(l, "source", layer.source, parseSource, what, "layers[].source");
                layer.isoHu = number(l, "iso_hu", layer.isoHu, Setting::IsoHu, what, "layers[].iso_hu");
                if (l.contains("segments")) {
                    if (!l.at("segments").is_array())
                        throw InputError(what + ": \"layers[].segments\" is a list of label values");
                    for (const json& value : l.at("segments"))
                        layer.segments.push_back(int(checkedNumber(value, Setting::SegmentValue, what, "layers[].segments")));
                }
                layer.name = text(l, "name", "", what, "layers[].name");
                layer.transferFunction = text(l, "transfer_function", layer.transferFunction, what, "layers[].transfer_function");
                layer.meshPath = text(l, "mesh", "", what, "layers[].mesh");
                layer.shader = named<render::SurfaceShader>(l, "shader", layer.shader, render::parseShader, what, "layers[].shader");
                if (l.contains("color")) layer.color = colorFrom(l.at("color"), what, "layers[].color");
                layer.visible = flag(l, "visible", layer.visible, what, "layers[].visible");
                v.layers.push_back(layer);
            }
        }
        if (const json* c = section(j, "camera", what)) {
            onlyKeys(*c, {"view", "azimuth_deg", "elevation_deg", "zoom", "pan_mm"}, what, "camera.");
            v.camera.view = named<render::ViewDirection>(*c, "view", v.camera.view, render::parseView, what, "camera.view");
            v.camera.azimuthDeg = number(*c, "azimuth_deg", v.camera.azimuthDeg, Setting::AzimuthDeg, what);
            v.camera.elevationDeg = number(*c, "elevation_deg", v.camera.elevationDeg, Setting::ElevationDeg, what);
            v.camera.zoom = number(*c, "zoom", v.camera.zoom, Setting::Zoom, what);
            if (c->contains("pan_mm")) {
                const json& p = c->at("pan_mm");
                if (!p.is_array() || p.size() != 2) throw InputError(what + ": \"camera.pan_mm\" is [right, up] in mm");
                v.camera.panRightMm = checkedNumber(p[0], Setting::PanMm, what, "camera.pan_mm");
                v.camera.panUpMm = checkedNumber(p[1], Setting::PanMm, what, "camera.pan_mm");
            }
        }
        if (j.contains("hotspot_lps") && !j.at("hotspot_lps").is_null()) {
            v.hasFocusPoint = true;
            v.focusPoint = vecFrom(j.at("hotspot_lps"), Setting::HotspotLpsMm, what, "hotspot_lps");
        }
        v.radiusMm = number(j, "radius_mm", v.radiusMm, Setting::RadiusMm, what);
        v.hotspotShape = named<render::HotspotShape>(j, "hotspot_shape", v.hotspotShape, render::parseHotspotShape, what,
                                                     "hotspot_shape");
        if (j.contains("focus_depth_mm")) {
            const json& d = j.at("focus_depth_mm");
            if (d.is_string() && d.get<std::string>() == "off")
                v.focusDepthMm.reset();
            else
                v.focusDepthMm = checkedNumber(d, Setting::FocusDepthMm, what, "focus_depth_mm", "a number (mm) or \"off\"");
        }
        v.contextWeight = number(j, "context_weight", v.contextWeight, Setting::ContextWeight, what);
        v.importance = named<render::ImportanceMode>(j, "importance", v.importance, render::parseImportance, what, "importance");
        v.distanceScaleMm = number(j, "distance_scale_mm", v.distanceScaleMm, Setting::DistanceScaleMm, what);
        v.border = number(j, "border", v.border, Setting::Border, what);
        v.maxProximityMm = number(j, "max_proximity_mm", v.maxProximityMm, Setting::MaxProximityMm, what);
        v.ambient = number(j, "ambient", v.ambient, Setting::Ambient, what);
        if (j.contains("light_offset_mm"))
            v.lightOffsetMm = vecFrom(j.at("light_offset_mm"), Setting::LightOffsetMm, what, "light_offset_mm");
        if (j.contains("light_deg")) {
            const json& l = j.at("light_deg");
            if (!l.is_array() || l.size() != 2)
                throw InputError(what + ": \"light_deg\" must be [azimuth, elevation] in degrees");
            v.lightAzimuthDeg = checkedNumber(l[0], Setting::LightAzimuthDeg, what, "light_deg");
            v.lightElevationDeg = checkedNumber(l[1], Setting::LightElevationDeg, what, "light_deg");
        }
        readCuts(j, v, what);
        v.smoothThickSlices = flag(j, "smooth_thick_slices", v.smoothThickSlices, what, "smooth_thick_slices");
        if (j.contains("background")) v.background = colorFrom(j.at("background"), what, "background");
        v.transparentBackground = flag(j, "transparent", v.transparentBackground, what, "transparent");
        v.stepVoxels = number(j, "step_voxels", v.stepVoxels, Setting::StepVoxels, what);
        v.emptySpaceSkipping = flag(j, "empty_space_skipping", v.emptySpaceSkipping, what, "empty_space_skipping");
        v.debugView = named<render::DebugView>(j, "debug_view", v.debugView, parseDebug, what, "debug_view");
        v.debugLayer = int(number(j, "debug_layer", v.debugLayer, Setting::DebugLayer, what));
        if (const json* sl = section(j, "slices", what)) {
            onlyKeys(*sl, {"window", "level"}, what, "slices.");
            s.sliceWindow = number(*sl, "window", s.sliceWindow, Setting::SliceWindow, what);
            s.sliceLevel = number(*sl, "level", s.sliceLevel, Setting::SliceLevel, what);
        }
    } catch (const json::exception& e) {
        throw InputError(what + ": not a valid session (" + e.what() + ")");
    }
    return s;
}

Session readSession(const std::string& path) {
    // A regular file only (a named pipe would block for ever, a device never end), of bounded size.
    const std::string text = readWholeFile(path, "the session file", kMaxTextFileBytes);
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception& e) {
        throw InputError(path + ": not a valid session (" + e.what() + ")");
    }
    return sessionFromJson(j, path);
}

void writeSession(const std::string& path, const Session& session, bool overwrite) {
    writeFileAtomic(path, sessionToJson(session).dump(2) + "\n", overwrite);
}

}  // namespace cv::app
