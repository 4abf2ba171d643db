#include "app/common/Session.h"

#include <cmath>
#include <fstream>
#include <iterator>

#include "io/data/AtomicFile.h"
#include "io/data/Error.h"

namespace cv::app {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

namespace {

std::array<float, 3> parseHexColor(const std::string& s, const std::string& what) {
    if (s.size() != 7 || s[0] != '#') throw InputError(what + ": colour \"" + s + "\" is not #rrggbb");
    std::array<float, 3> c{};
    for (int i = 0; i < 3; ++i) {
        char* end = nullptr;
        const std::string part = s.substr(std::size_t(1 + 2 * i), 2);
        const long v = std::strtol(part.c_str(), &end, 16);
        if (*end) throw InputError(what + ": colour \"" + s + "\" is not #rrggbb");
        c[std::size_t(i)] = float(v) / 255.0f;
    }
    return c;
}

// A colour as [r, g, b] in 0..1 or as "#rrggbb".
std::array<float, 3> colorFrom(const json& j, const std::string& what) {
    if (j.is_string()) return parseHexColor(j.get<std::string>(), what);
    if (!j.is_array() || j.size() != 3) throw InputError(what + ": a colour is [r, g, b] in 0..1 or \"#rrggbb\"");
    std::array<float, 3> c{};
    for (std::size_t i = 0; i < 3; ++i) {
        const double v = j[i].get<double>();
        if (!(v >= 0 && v <= 1)) throw InputError(what + ": colour components lie in 0..1");
        c[i] = float(v);
    }
    return c;
}

ojson vec(Vec3 v) { return {v.x, v.y, v.z}; }

Vec3 vecFrom(const json& j, const std::string& what, const char* key) {
    if (!j.is_array() || j.size() != 3) throw InputError(what + ": \"" + key + "\" must be three numbers");
    const Vec3 v{j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
        throw InputError(what + ": \"" + key + "\" must be finite");
    return v;
}

// An integer within [lo, hi]; JSON numbers are checked before any conversion, which would be
// undefined for out-of-range values.
int integer(const json& v, const std::string& what, const char* key, double lo, double hi) {
    if (!v.is_number()) throw InputError(what + ": \"" + std::string(key) + "\" must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d) || d != std::floor(d) || d < lo || d > hi)
        throw InputError(what + ": \"" + std::string(key) + "\" must be a whole number in " +
                         std::to_string(long(lo)) + ".." + std::to_string(long(hi)));
    return int(d);
}

double number(const json& j, const char* key, double fallback, const std::string& what, double lo, double hi) {
    if (!j.contains(key)) return fallback;
    const double v = j.at(key).get<double>();
    if (!std::isfinite(v) || v < lo || v > hi)
        throw InputError(what + ": \"" + std::string(key) + "\" = " + std::to_string(v) + " is out of range");
    return v;
}

template <typename E>
E named(const json& j, const char* key, E fallback, bool (*parse)(const std::string&, E&), const std::string& what) {
    if (!j.contains(key)) return fallback;
    E out{};
    const std::string s = j.at(key).get<std::string>();
    if (!parse(s, out)) throw InputError(what + ": \"" + std::string(key) + "\" has the unknown value \"" + s + "\"");
    return out;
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
              {"sample", s.study.sample}}},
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
            {"context_weight", v.contextWeight},
            {"importance", render::toString(v.importance)},
            {"distance_scale_mm", v.distanceScaleMm},
            {"border", v.border},
            {"max_proximity_mm", v.maxProximityMm},
            {"ambient", v.ambient},
            {"light_offset_mm", vec(v.lightOffsetMm)},
            {"background", v.background},
            {"transparent", v.transparentBackground},
            {"step_voxels", v.stepVoxels},
            {"empty_space_skipping", v.emptySpaceSkipping},
            {"debug_view", debug[int(v.debugView)]},
            {"debug_layer", v.debugLayer},
            {"slices", {{"window", s.sliceWindow}, {"level", s.sliceLevel}}}};
}

Session sessionFromJson(const json& j, const std::string& what) {
    Session s;
    try {
        if (!j.is_object()) throw InputError(what + ": a session is a JSON object");
        const int version = j.contains("version") ? integer(j.at("version"), what, "version", -1e6, 1e6) : 0;
        if (version != Session::kVersion)
            throw InputError(what + ": session version " + std::to_string(version) + " (this program reads version " +
                             std::to_string(Session::kVersion) + ")");
        if (j.contains("input")) {
            const json& in = j.at("input");
            s.study.dicomFolder = in.value("dicom", "");
            s.study.series = in.value("series", "");
            s.study.volumeFile = in.value("volume", "");
            s.study.labelsFile = in.value("labels", "");
            s.study.labelNames = in.value("label_names", "");
            s.study.sample = in.value("sample", "");
        }
        if (j.contains("size")) {
            const json& sz = j.at("size");
            s.width = integer(sz.at(0), what, "size", 1, 65536);
            s.height = integer(sz.at(1), what, "size", 1, 65536);
        }
        render::ViewSettings& v = s.view;
        if (j.contains("layers")) {
            v.layers.clear();
            for (const json& l : j.at("layers")) {
                render::Layer layer;
                layer.role = named<render::LayerRole>(l, "role", layer.role, parseRole, what);
                layer.source = named<render::LayerSource>(l, "source", layer.source, parseSource, what);
                layer.isoHu = number(l, "iso_hu", layer.isoHu, what, -32768, 32767);
                if (l.contains("segments"))
                    for (const json& value : l.at("segments"))
                        layer.segments.push_back(integer(value, what, "segments", 1, 65535));
                layer.name = l.value("name", "");
                layer.transferFunction = l.value("transfer_function", layer.transferFunction);
                layer.meshPath = l.value("mesh", "");
                layer.shader = named<render::SurfaceShader>(l, "shader", layer.shader, render::parseShader, what);
                if (l.contains("color")) layer.color = colorFrom(l.at("color"), what);
                if (l.contains("visible")) {
                    if (!l.at("visible").is_boolean()) throw InputError(what + ": a layer's \"visible\" is true or false");
                    layer.visible = l.at("visible").get<bool>();
                }
                v.layers.push_back(layer);
            }
            if (int(v.layers.size()) > render::ViewSettings::kMaxLayers)
                throw InputError(what + ": more layers than " + std::to_string(render::ViewSettings::kMaxLayers));
        }
        if (j.contains("camera")) {
            const json& c = j.at("camera");
            v.camera.view = named<render::ViewDirection>(c, "view", v.camera.view, render::parseView, what);
            v.camera.azimuthDeg = number(c, "azimuth_deg", 0, what, -1e6, 1e6);
            v.camera.elevationDeg = number(c, "elevation_deg", 0, what, -1e6, 1e6);
            v.camera.zoom = number(c, "zoom", 1, what, 1e-3, 1e3);
            if (c.contains("pan_mm")) {
                const json& p = c.at("pan_mm");
                if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
                    throw InputError(what + ": camera pan_mm is [right, up] in mm");
                v.camera.panRightMm = p[0].get<double>();
                v.camera.panUpMm = p[1].get<double>();
                if (!std::isfinite(v.camera.panRightMm) || !std::isfinite(v.camera.panUpMm) ||
                    std::abs(v.camera.panRightMm) > 1e5 || std::abs(v.camera.panUpMm) > 1e5)
                    throw InputError(what + ": camera pan_mm is out of range");
            }
        }
        if (j.contains("hotspot_lps") && !j.at("hotspot_lps").is_null()) {
            v.hasFocusPoint = true;
            v.focusPoint = vecFrom(j.at("hotspot_lps"), what, "hotspot_lps");
        }
        v.radiusMm = number(j, "radius_mm", v.radiusMm, what, 1e-3, 1e6);
        v.contextWeight = number(j, "context_weight", v.contextWeight, what, 0, 1e6);
        v.importance = named<render::ImportanceMode>(j, "importance", v.importance, render::parseImportance, what);
        v.distanceScaleMm = number(j, "distance_scale_mm", v.distanceScaleMm, what, 1e-3, 1e6);
        v.border = number(j, "border", v.border, what, 0, 1);
        v.maxProximityMm = number(j, "max_proximity_mm", v.maxProximityMm, what, 0, 1e5);
        v.ambient = number(j, "ambient", v.ambient, what, 0, 1);
        if (j.contains("light_offset_mm")) v.lightOffsetMm = vecFrom(j.at("light_offset_mm"), what, "light_offset_mm");
        if (j.contains("background")) v.background = colorFrom(j.at("background"), what);
        v.transparentBackground = j.value("transparent", false);
        v.stepVoxels = number(j, "step_voxels", v.stepVoxels, what, 0.01, 4);
        v.emptySpaceSkipping = j.value("empty_space_skipping", true);
        v.debugView = named<render::DebugView>(j, "debug_view", v.debugView, parseDebug, what);
        v.debugLayer = j.contains("debug_layer") ? integer(j.at("debug_layer"), what, "debug_layer", 0, render::ViewSettings::kMaxLayers) : 0;
        if (j.contains("slices")) {
            const json& sl = j.at("slices");
            if (!sl.is_object()) throw InputError(what + ": \"slices\" is an object {window, level}");
            s.sliceWindow = number(sl, "window", s.sliceWindow, what, 1, 100000);
            s.sliceLevel = number(sl, "level", s.sliceLevel, what, -32768, 32767);
        }
    } catch (const json::exception& e) {
        throw InputError(what + ": not a valid session (" + e.what() + ")");
    }
    return s;
}

Session readSession(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path + ": cannot open the session file");
    const std::string text{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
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
