#include "app/common/Session.h"

#include "app/common/MadeSegments.h"
#include "core/Text.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "app/common/SettingsSchema.h"
#include "core/AtomicFile.h"
#include "core/BoundedFile.h"
#include "core/Error.h"
#include "io/LabelValues.h"

namespace clearview::app {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

namespace {

// A value as a message quotes it: the string "front", the number 5, an object.
std::string describe(const json& v) {
    if (v.is_string())
        return "the text \"" + v.get<std::string>().substr(0, 60) + "\"";
    if (v.is_number())
        return "the number " + formatNumber(v.get<double>());
    if (v.is_boolean())
        return v.get<bool>() ? "true" : "false";
    if (v.is_null())
        return "null";
    return std::string(v.is_array() ? "a list" : "an object");
}

std::string quoted(std::string_view key) {
    return "\"" + std::string(key) + "\"";
}

// Every key of `obj` must be one of `keys`: a misspelt or foreign setting is not silently lost.
void onlyKeys(const json& obj, const std::vector<std::string>& keys, const std::string& what,
              const std::string& prefix) {
    for (auto it = obj.begin(); it != obj.end(); ++it)
        if (std::find(keys.begin(), keys.end(), it.key()) == keys.end())
            throw InputError(
                what + ": unknown key \"" + prefix + it.key() +
                "\" (a misspelt setting, or one this version of ClearView does not have)");
}

// The keys the schema gives a section ("" the top level, "camera", "layers[]").
std::vector<std::string> keysOf(std::span<const SettingRow> rows, std::string_view section) {
    std::vector<std::string> keys;
    for (const SettingRow& r : rows) {
        if (r.key.empty())
            continue;
        const std::string_view top = r.section().empty() ? r.key : r.section();
        const std::string k(section.empty() ? top : r.name());
        if ((section.empty() || r.section() == section) &&
            std::find(keys.begin(), keys.end(), k) == keys.end())
            keys.push_back(k);
    }
    return keys;
}

// The object under `key`, or null when there is none.
const json* section(const json& j, std::string_view key, const std::string& what) {
    const std::string k(key);
    if (!j.contains(k))
        return nullptr;
    const json& v = j.at(k);
    if (!v.is_object())
        throw InputError(what + ": " + quoted(key) + " must be an object of settings {...}, not " +
                         describe(v));
    return &v;
}

double numberIn(const json& v, std::string_view key, const std::string& what,
                const char* expected = "a number") {
    if (!v.is_number())
        throw InputError(what + ": " + quoted(key) + " must be " + expected + ", not " +
                         describe(v));
    return v.get<double>();
}

std::vector<double> parseHexColor(const std::string& s, const std::string& what,
                                  std::string_view key) {
    const std::string bad = what + ": " + quoted(key) + ": colour \"" + s + "\" is not #rrggbb";
    if (s.size() != 7 || s[0] != '#')
        throw InputError(bad);
    std::vector<double> c;
    for (int i = 0; i < 3; ++i) {
        char* end = nullptr;
        const std::string part = s.substr(std::size_t(1 + 2 * i), 2);
        const long v = std::strtol(part.c_str(), &end, 16);
        if (*end || !std::isxdigit(static_cast<unsigned char>(part[0])))
            throw InputError(bad);
        c.push_back(double(float(v) / 255.0f));
    }
    return c;
}

// A row's value as a file gives it, its type checked (the ranges are checked after).
SettingValue decode(const SettingRow& r, const json& v, const std::string& what) {
    SettingValue out;
    const std::string_view key = r.key;
    auto numbers = [&](std::size_t n) {
        if (!v.is_array() || (n && v.size() != n))
            throw InputError(what + ": " + quoted(key) + " must be " + std::string(r.form));
        for (const json& x : v)
            out.numbers.push_back(numberIn(x, key, what));
    };
    switch (r.type) {
        case SettingType::Number:
        case SettingType::Whole:
            out.numbers = {numberIn(v, key, what)};
            break;
        case SettingType::Bool:
            if (!v.is_boolean())
                throw InputError(what + ": " + quoted(key) + " must be true or false, not " +
                                 describe(v));
            out.on = v.get<bool>();
            break;
        case SettingType::Enum: {
            if (!v.is_string())
                throw InputError(what + ": " + quoted(key) + " must be text, not " + describe(v));
            const std::string s = v.get<std::string>();
            out.index = -1;
            for (std::size_t i = 0; i < r.names.size(); ++i)
                if (r.names[i] == s)
                    out.index = int(i);
            if (out.index < 0)
                throw InputError(what + ": " + quoted(key) + " has the unknown value \"" + s +
                                 "\" (expected " + render::namesInWords(r.names) + ")");
            break;
        }
        case SettingType::NumberOrOff:
            if (v.is_string() && v.get<std::string>() == "off")
                out.none = true;
            else
                out.numbers = {numberIn(v, key, what, std::string(r.form).c_str())};
            break;
        case SettingType::VecOrNone:
            if (v.is_null()) {
                out.none = true;
                break;
            }
            numbers(r.count);
            break;
        case SettingType::Vec:
            numbers(r.count);
            break;
        case SettingType::Color:
            if (v.is_string())
                out.numbers = parseHexColor(v.get<std::string>(), what, key);
            else
                numbers(3);
            break;
        case SettingType::Text:
            if (!v.is_string())
                throw InputError(what + ": " + quoted(key) + " must be text, not " + describe(v));
            out.text = v.get<std::string>();
            break;
        case SettingType::WholeList:
            numbers(0);
            break;
        case SettingType::Custom:
            break;
    }
    checkFileValue(r, out, what);
    return out;
}

// A number as a file shows it: whole numbers of whole settings without a decimal point.
ojson numberJson(const SettingRow& r, std::size_t i, double v) {
    if (settingRange(r.part(i)).whole)
        return ojson(static_cast<long long>(v));
    return ojson(v);
}

ojson encode(const SettingRow& r, const SettingValue& v) {
    auto numbers = [&] {
        ojson list = ojson::array();
        for (std::size_t i = 0; i < v.numbers.size(); ++i)
            list.push_back(numberJson(r, i, v.numbers[i]));
        return list;
    };
    switch (r.type) {
        case SettingType::Number:
        case SettingType::Whole:
            return numberJson(r, 0, v.numbers.at(0));
        case SettingType::Bool:
            return v.on;
        case SettingType::Enum:
            return std::string(r.names[std::size_t(v.index)]);
        case SettingType::NumberOrOff:
            return v.none ? ojson("off") : ojson(v.numbers.at(0));
        case SettingType::VecOrNone:
            return v.none ? ojson(nullptr) : numbers();
        case SettingType::Vec:
        case SettingType::WholeList:
            return numbers();
        case SettingType::Color: {  // RGB 0..1 as the floats hold them, exact; "#rrggbb" is read
                                    // too
            ojson list = ojson::array();
            for (double x : v.numbers)
                list.push_back(float(x));
            return list;
        }
        case SettingType::Text:
            return v.text;
        case SettingType::Custom:
            break;
    }
    return nullptr;
}

// One row from the object `j` (the top level or its section), where it is there.
template <typename Target, typename Set>
void readRow(const SettingRow& r, const json& j, const std::string& what, Target& target, Set set) {
    const std::string name(r.name());
    if (!j.contains(name))
        return;
    set(target, decode(r, j.at(name), what));
}

ojson vec(Vec3 v) {
    return {v.x, v.y, v.z};
}

Vec3 vecFrom(const json& j, Setting s, const std::string& what, std::string_view key) {
    if (!j.is_array() || j.size() != 3)
        throw InputError(what + ": " + quoted(key) + " must be three numbers [x, y, z]");
    Vec3 out;
    double* c[] = {&out.x, &out.y, &out.z};
    for (std::size_t i = 0; i < 3; ++i)
        *c[i] = checkValue(s, numberIn(j[i], key, what), what, key);
    return out;
}

// ---- The Custom rows: input, layers, clip_planes.

const std::vector<std::string> kInputKeys = {
    "dicom",        "series",    "volume",   "labels",        "label_names",       "sample",
    "remove_table", "fill_gaps", "segments", "made_segments", "made_segments_file"};

// input.segments: the label map's segments as the user named and coloured them, one object each.
ojson segmentsJson(const std::vector<Segment>& segments) {
    ojson list = ojson::array();
    for (const Segment& s : segments) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "#%02x%02x%02x", s.color[0], s.color[1], s.color[2]);
        list.push_back(
            {{"label", s.value}, {"name", s.name}, {"color", hex}, {"opacity", double(s.opacity)}});
    }
    return list;
}

std::vector<Segment> readSegments(const json& list, const std::string& what) {
    const std::string key = "input.segments";
    if (!list.is_array())
        throw InputError(what + ": \"" + key +
                         "\" is a list of {\"label\", \"name\", \"color\", \"opacity\"}");
    if (list.size() > 65535)
        throw InputError(what + ": \"" + key + "\" lists more than 65535 segments");
    std::vector<Segment> out;
    for (const json& o : list) {
        if (!o.is_object())
            throw InputError(what + ": each of \"" + key + "\" is an object {\"label\": N, ...}");
        onlyKeys(o, {"label", "name", "color", "opacity"}, what, key + "[].");
        Segment s;
        if (!o.contains("label"))
            throw InputError(what + ": a segment of \"" + key + "\" needs its \"label\"");
        const double v = numberIn(o.at("label"), key + "[].label", what);
        if (!(v >= 1 && v <= 65535 && v == std::floor(v)))
            throw InputError(what + ": \"" + key + "[].label\" = " + formatNumber(v) +
                             " is no label value (whole numbers from 1 to 65535)");
        s.value = int(v);
        if (o.contains("name")) {
            const json& n = o.at("name");
            if (!n.is_string() || n.get<std::string>().empty() ||
                n.get<std::string>().size() > 256 || !io::validUtf8(n.get<std::string>()))
                throw InputError(what + ": \"" + key + "[].name\" of label " +
                                 std::to_string(s.value) +
                                 " must be text of 1 to 256 bytes (UTF-8), not " + describe(n));
            s.name = io::sanitizedUtf8(n.get<std::string>());
        } else {
            s.name = "label " + std::to_string(s.value);
        }
        if (o.contains("color")) {
            const json& c = o.at("color");
            std::vector<double> rgb;
            if (c.is_string()) {
                rgb = parseHexColor(c.get<std::string>(), what, key + "[].color");
            } else {
                if (!c.is_array() || c.size() != 3)
                    throw InputError(what + ": \"" + key +
                                     "[].color\" must be \"#rrggbb\" or [r, g, b] in 0..1");
                for (const json& x : c) {
                    const double d = numberIn(x, key + "[].color", what);
                    if (!(d >= 0 && d <= 1))
                        throw InputError(what + ": \"" + key + "[].color\" has " + formatNumber(d) +
                                         " (expected 0 to 1)");
                    rgb.push_back(d);
                }
            }
            for (std::size_t k = 0; k < 3; ++k)
                s.color[k] = uint8_t(std::lround(rgb[k] * 255));
            s.colorGiven = true;
        }
        if (o.contains("opacity")) {
            const double a = numberIn(o.at("opacity"), key + "[].opacity", what);
            if (!(a >= 0 && a <= 1))
                throw InputError(what + ": \"" + key + "[].opacity\" = " + formatNumber(a) +
                                 " is out of range (0 to 1)");
            s.opacity = float(a);
        }
        out.push_back(s);
    }
    return out;
}

ojson inputJson(const StudyRequest& in) {
    ojson j = {{"dicom", in.dicomFolder},
               {"series", in.series},
               {"volume", in.volumeFile},
               {"labels", in.labelsFile},
               {"label_names", in.labelNames},
               {"sample", in.sample},
               {"remove_table", in.removeTable},
               {"fill_gaps", in.fillGaps},
               {"segments", segmentsJson(in.segments)}};
    // Made segments only where there are some: a session without them reads as before.
    if (!in.segmentRecipes.empty())
        j["made_segments"] = in.segmentRecipes;
    if (!in.madeSegmentsFile.empty())
        j["made_segments_file"] = in.madeSegmentsFile;
    return j;
}

void readInput(const json& j, StudyRequest& in, const std::string& what) {
    const json* s = section(j, "input", what);
    if (!s)
        return;
    onlyKeys(*s, kInputKeys, what, "input.");
    auto text = [&](const char* key) -> std::string {
        if (!s->contains(key))
            return "";
        const json& v = s->at(key);
        if (!v.is_string())
            throw InputError(what + ": \"input." + key + "\" must be text, not " + describe(v));
        return v.get<std::string>();
    };
    in.dicomFolder = text("dicom");
    in.series = text("series");
    in.volumeFile = text("volume");
    in.labelsFile = text("labels");
    in.labelNames = text("label_names");
    in.sample = text("sample");
    for (const auto& [key, flag] :
         {std::pair{"remove_table", &in.removeTable}, std::pair{"fill_gaps", &in.fillGaps}}) {
        if (!s->contains(key))
            continue;
        const json& v = s->at(key);
        if (!v.is_boolean())
            throw InputError(what + ": \"input." + key + "\" must be true or false, not " +
                             describe(v));
        *flag = v.get<bool>();
    }
    if (s->contains("segments"))
        in.segments = readSegments(s->at("segments"), what);
    in.madeSegmentsFile = text("made_segments_file");
    // input.made_segments: the recipes of --segment-add (app/common/MadeSegments.h), replayed in
    // order when the study opens.
    if (s->contains("made_segments")) {
        const json& list = s->at("made_segments");
        if (!list.is_array() || list.size() > 1000)
            throw InputError(what +
                             ": \"input.made_segments\" is a list of at most 1000 recipes "
                             "NAME:RULE[:RULE...]");
        in.segmentRecipes.clear();
        for (const json& r : list) {
            if (!r.is_string())
                throw InputError(what +
                                 ": each of \"input.made_segments\" is a recipe "
                                 "NAME:RULE[:RULE...], not " +
                                 describe(r));
            try {
                parseSegmentRecipe(r.get<std::string>());
            } catch (const UsageError& e) {
                throw InputError(what + ": \"input.made_segments\": " + e.what());
            }
            in.segmentRecipes.push_back(r.get<std::string>());
        }
    }
}

ojson layersJson(const std::vector<render::Layer>& layers) {
    ojson list = ojson::array();
    for (const render::Layer& l : layers) {
        ojson o = ojson::object();
        for (const SettingRow& r : layerSchema())
            o[std::string(r.name())] = encode(r, r.getLayer(l));
        list.push_back(o);
    }
    return list;
}

void readLayers(const json& j, std::vector<render::Layer>& layers, const std::string& what) {
    if (!j.contains("layers"))
        return;
    const json& list = j.at("layers");
    if (!list.is_array())
        throw InputError(what + ": \"layers\" is a list of layers");
    if (int(list.size()) > render::ViewSettings::kMaxLayers)
        throw InputError(what + ": more layers than " +
                         std::to_string(render::ViewSettings::kMaxLayers));
    static const std::vector<std::string> keys = keysOf(layerSchema(), "layers[]");
    layers.clear();
    for (const json& l : list) {
        if (!l.is_object())
            throw InputError(what + ": each of \"layers\" is an object of layer settings");
        onlyKeys(l, keys, what, "layers[].");
        render::Layer layer;
        for (const SettingRow& r : layerSchema())
            readRow(r, l, what, layer, r.setLayer);
        layers.push_back(layer);
    }
}

ojson clipPlanesJson(const std::vector<render::ClipPlane>& planes) {
    ojson list = ojson::array();
    for (const render::ClipPlane& p : planes)
        list.push_back({{"point", vec(p.point)}, {"normal", vec(p.normal)}});
    return list;
}

void readClipPlanes(const json& j, std::vector<render::ClipPlane>& planes,
                    const std::string& what) {
    if (!j.contains("clip_planes"))
        return;
    const json& list = j.at("clip_planes");
    if (!list.is_array() || int(list.size()) > render::ViewSettings::kMaxClipPlanes)
        throw InputError(what + ": \"clip_planes\" must be a list of at most " +
                         std::to_string(render::ViewSettings::kMaxClipPlanes) + " {point, normal}");
    planes.clear();
    for (const json& p : list) {
        if (!p.is_object())
            throw InputError(what +
                             ": a clip plane is {\"point\": [x, y, z], \"normal\": [x, y, z]}");
        onlyKeys(p, {"point", "normal"}, what, "clip_planes.");
        if (!p.contains("point") || !p.contains("normal"))
            throw InputError(what + ": a clip plane needs its \"point\" and its \"normal\"");
        const Vec3 n = vecFrom(p.at("normal"), Setting::HotspotLpsMm, what, "clip_planes.normal");
        if (!(length(n) > 1e-9))
            throw InputError(what + ": a clip plane's normal must not be zero");
        // Kept as written when it is a unit vector already, so that a session reads back exactly.
        planes.push_back({vecFrom(p.at("point"), Setting::HotspotLpsMm, what, "clip_planes.point"),
                          std::abs(length(n) - 1) < 1e-12 ? n : normalize(n)});
    }
}

// The version of a session or preset: whole, written by this ClearView or an older one.
int versionOf(const json& j, const std::string& what) {
    if (!j.contains("version"))
        throw InputError(what +
                         ": no \"version\": not a ClearView session (they start {\"version\": " +
                         std::to_string(Session::kVersion) + ", ...})");
    const json& v = j.at("version");
    const double d = numberIn(v, "version", what);
    if (!std::isfinite(d) || d != std::floor(d) || d < 1 || d > 1e6)
        throw InputError(what + ": \"version\" = " + formatNumber(d) +
                         " is no session version (whole numbers from 1)");
    if (d > Session::kVersion)
        throw InputError(what + ": written by a newer ClearView (session version " +
                         formatNumber(d) + "); this one reads versions 1 to " +
                         std::to_string(Session::kVersion));
    return int(d);
}

// Version 1 files were written by ClearView before the settings that came later. A key such a
// file lacks takes what ClearView did before the setting existed, so that the view opens as it
// was saved: the light at the camera (the paper's headlight), the hotspot on the focus hit
// itself (the paper's rule) and the CT's own normals on thick slices. (Keys that came later with
// the old behaviour as their default, such as the crop box or the hotspot's shape, need nothing.)
void migrateFromVersion1(const json& j, render::ViewSettings& v) {
    if (!j.contains("light_deg"))
        v.lightAzimuthDeg = v.lightElevationDeg = 0;
    if (!j.contains("focus_depth_mm"))
        v.focusDepthMm.reset();
    if (!j.contains("smooth_thick_slices"))
        v.smoothThickSlices = false;
}

// ---- "slice_views": layout, overlay and measurements (not in the settings schema: the CLI has
// no options for them, but reads and writes them back with the session).

ojson sliceViewsJson(const SliceViewState& v) {
    ojson list = ojson::array();
    for (const Measurement& m : v.measurements)
        list.push_back(measurementToJson(m));
    ojson out = {{"layout", layoutName(v.layout)},
                 {"single_view", orientationName(v.single)},
                 {"overlay_opacity", v.overlayOpacity},
                 {"overlay_outline", v.overlayOutline},
                 {"slab_mm", v.slab.thicknessMm},
                 {"slab_mode", slabModeName(v.slab.mode)},
                 {"measurements", list}};
    if (!v.rowSizes.empty() || !v.topSizes.empty() || !v.bottomSizes.empty())
        out["splitter_sizes"] = {
            {"rows", v.rowSizes}, {"top", v.topSizes}, {"bottom", v.bottomSizes}};
    if (!(v.zoom == std::array<SliceZoom, 4>{})) {
        ojson zoom = ojson::object();
        for (int i = 0; i < 4; ++i) {
            const SliceZoom& z = v.zoom[std::size_t(i)];
            zoom[orientationName(SliceOrientation(i))] = {{"zoom", z.zoom},
                                                          {"pan_mm", {z.panRightMm, z.panDownMm}}};
        }
        out["zoom"] = zoom;
    }
    if (v.obliqueFree) {
        const auto xyz = [](Vec3 a) { return ojson::array({a.x, a.y, a.z}); };
        out["oblique_normal"] = xyz(v.obliqueFree->normal);
        out["oblique_right"] = xyz(v.obliqueFree->right);
    }
    return out;
}

// "slice_views.oblique_normal" and "oblique_right": the free oblique plane's unit axes,
// perpendicular, both or neither.
void readObliqueFree(const json& s, SliceViewState& out, const std::string& what) {
    const bool n = s.contains("oblique_normal"), r = s.contains("oblique_right");
    if (!n && !r)
        return;
    if (!n || !r)
        throw InputError(what + ": \"slice_views." + (n ? "oblique_normal" : "oblique_right") +
                         "\" needs \"slice_views." + (n ? "oblique_right" : "oblique_normal") +
                         "\" beside it (the free oblique plane's two axes)");
    ObliqueAxes a;
    const std::pair<const char*, Vec3*> axes[] = {{"oblique_normal", &a.normal},
                                                  {"oblique_right", &a.right}};
    for (const auto& [key, v] : axes) {
        const std::string name = std::string("slice_views.") + key;
        *v = vecFrom(s.at(key), Setting::HotspotLpsMm, what, name);
        if (!(std::abs(length(*v) - 1) < 1e-6))
            throw InputError(what + ": \"" + name + "\" must be a unit vector, not one of length " +
                             formatNumber(length(*v)));
    }
    if (!(std::abs(dot(a.normal, a.right)) < 1e-6))
        throw InputError(what +
                         ": \"slice_views.oblique_right\" must be perpendicular to "
                         "\"slice_views.oblique_normal\" (their dot product is " +
                         formatNumber(dot(a.normal, a.right)) + ")");
    out.obliqueFree = a;
}

// "slice_views.splitter_sizes": {"rows": [...], "top": [...], "bottom": [...]}, whole pixels.
void readSplitterSizes(const json& j, SliceViewState& out, const std::string& what) {
    const json* s = section(j, "splitter_sizes", what);
    if (!s)
        return;
    onlyKeys(*s, {"rows", "top", "bottom"}, what, "slice_views.splitter_sizes.");
    const std::pair<const char*, std::vector<int>*> lists[] = {
        {"rows", &out.rowSizes}, {"top", &out.topSizes}, {"bottom", &out.bottomSizes}};
    for (const auto& [key, sizes] : lists) {
        if (!s->contains(key))
            continue;
        const std::string name = std::string("slice_views.splitter_sizes.") + key;
        const json& list = s->at(key);
        if (!list.is_array() || list.size() > 8)
            throw InputError(what + ": \"" + name + "\" must be a list of at most 8 sizes, not " +
                             describe(list));
        sizes->clear();
        for (const json& n : list) {
            const double px = numberIn(n, name, what, "a list of whole pixels");
            if (!(px >= 0 && px <= 100000 && px == std::floor(px)))
                throw InputError(what + ": \"" + name + "\" has " + formatNumber(px) +
                                 ", not a whole number of pixels from 0 to 100000");
            sizes->push_back(int(px));
        }
    }
}

// "slice_views.zoom": {"axial": {"zoom": 2, "pan_mm": [right, down]}, ...}.
void readSliceZoom(const json& j, SliceViewState& out, const std::string& what) {
    const json* s = section(j, "zoom", what);
    if (!s)
        return;
    onlyKeys(*s, {"axial", "coronal", "sagittal", "oblique"}, what, "slice_views.zoom.");
    for (auto it = s->begin(); it != s->end(); ++it) {
        const std::string prefix = "slice_views.zoom." + it.key();
        const json* v = section(*s, it.key(), what);
        onlyKeys(*v, {"zoom", "pan_mm"}, what, prefix + ".");
        SliceZoom& z = out.zoom[std::size_t(*orientationNamed(it.key()))];
        if (v->contains("zoom")) {
            z.zoom = numberIn(v->at("zoom"), prefix + ".zoom", what);
            if (!(z.zoom >= kSliceZoomMin && z.zoom <= kSliceZoomMax))
                throw InputError(what + ": \"" + prefix + ".zoom\" = " + formatNumber(z.zoom) +
                                 " is outside " + formatNumber(kSliceZoomMin) + " to " +
                                 formatNumber(kSliceZoomMax));
        }
        if (v->contains("pan_mm")) {
            const json& pan = v->at("pan_mm");
            if (!pan.is_array() || pan.size() != 2)
                throw InputError(what + ": \"" + prefix +
                                 ".pan_mm\" must be [right, down] in mm, not " + describe(pan));
            z.panRightMm = numberIn(pan[0], prefix + ".pan_mm", what);
            z.panDownMm = numberIn(pan[1], prefix + ".pan_mm", what);
            if (!(std::abs(z.panRightMm) <= 1e5 && std::abs(z.panDownMm) <= 1e5))
                throw InputError(what + ": \"" + prefix + ".pan_mm\" is beyond 100 m");
        }
    }
}

void readSliceViews(const json& j, SliceViewState& out, const std::string& what) {
    const json* s = section(j, "slice_views", what);
    if (!s)
        return;
    onlyKeys(*s,
             {"layout", "single_view", "overlay_opacity", "overlay_outline", "slab_mm", "slab_mode",
              "measurements", "splitter_sizes", "zoom", "oblique_normal", "oblique_right"},
             what, "slice_views.");
    readSplitterSizes(*s, out, what);
    readObliqueFree(*s, out, what);
    readSliceZoom(*s, out, what);
    auto name = [&](const char* key) -> std::optional<std::string> {
        if (!s->contains(key))
            return std::nullopt;
        if (!s->at(key).is_string())
            throw InputError(what + ": \"slice_views." + key + "\" must be text, not " +
                             describe(s->at(key)));
        return s->at(key).get<std::string>();
    };
    if (const auto l = name("layout")) {
        const auto layout = layoutNamed(*l);
        if (!layout)
            throw InputError(what + ": \"slice_views.layout\" has the unknown value \"" + *l +
                             "\" (expected 3d-and-slices, 2x2, single, 3d or 1x3)");
        out.layout = *layout;
    }
    if (const auto v = name("single_view")) {
        const auto o = orientationNamed(*v);
        if (!o)
            throw InputError(what + ": \"slice_views.single_view\" has the unknown value \"" + *v +
                             "\" (expected axial, coronal, sagittal or oblique)");
        out.single = *o;
    }
    if (s->contains("overlay_opacity")) {
        const double o = numberIn(s->at("overlay_opacity"), "slice_views.overlay_opacity", what);
        if (!(o >= 0 && o <= 1))
            throw InputError(what + ": \"slice_views.overlay_opacity\" = " + formatNumber(o) +
                             " is outside 0 to 1");
        out.overlayOpacity = o;
    }
    if (s->contains("overlay_outline")) {
        const json& v = s->at("overlay_outline");
        if (!v.is_boolean())
            throw InputError(what +
                             ": \"slice_views.overlay_outline\" must be true or false, not " +
                             describe(v));
        out.overlayOutline = v.get<bool>();
    }
    // The slab came later: a session without it shows the slices alone.
    if (s->contains("slab_mm")) {
        const double mm = numberIn(s->at("slab_mm"), "slice_views.slab_mm", what);
        if (!(mm >= 0 && mm <= kMaxSlabMm))
            throw InputError(what + ": \"slice_views.slab_mm\" = " + formatNumber(mm) +
                             " is outside 0 to " + formatNumber(kMaxSlabMm));
        out.slab.thicknessMm = mm;
    }
    if (const auto m = name("slab_mode")) {
        const auto mode = slabModeNamed(*m);
        if (!mode)
            throw InputError(what + ": \"slice_views.slab_mode\" has the unknown value \"" + *m +
                             "\" (expected mip, minip or mean)");
        out.slab.mode = *mode;
    }
    if (s->contains("measurements")) {
        const json& list = s->at("measurements");
        if (!list.is_array() || list.size() > 10000)
            throw InputError(what +
                             ": \"slice_views.measurements\" must be a list of at most "
                             "10000 measurements");
        out.measurements.clear();
        for (const json& m : list)
            out.measurements.push_back(measurementFromJson(m, what));
    }
}

}  // namespace

ojson sessionToJson(const Session& s) {
    ojson j = ojson::object();
    for (const SettingRow& r : settingsSchema()) {
        if (r.key.empty())
            continue;
        if (r.key == "version")
            j["version"] = Session::kVersion;
        else if (r.key == "input")
            j["input"] = inputJson(s.study);
        else if (r.key == "layers")
            j["layers"] = layersJson(s.view.layers);
        else if (r.key == "clip_planes")
            j["clip_planes"] = clipPlanesJson(s.view.clipPlanes);
        else if (!r.section().empty())
            j[std::string(r.section())][std::string(r.name())] = encode(r, r.get(s));
        else
            j[std::string(r.key)] = encode(r, r.get(s));
    }
    if (!(s.sliceViews == SliceViewState{}))
        j["slice_views"] = sliceViewsJson(s.sliceViews);
    return j;
}

Session sessionFromJson(const json& j, const std::string& what,
                        const std::vector<std::string>& extraKeys) {
    Session s;
    try {
        if (!j.is_object())
            throw InputError(what + ": a session is a JSON object");
        // The version first: a newer file is refused as such, not for the keys it has. Every
        // version this program reads has the layout of this one; a change of the layout raises
        // Session::kVersion, and the older layout is then converted here.
        const int version = versionOf(j, what);
        std::vector<std::string> topKeys = keysOf(settingsSchema(), "");
        topKeys.insert(topKeys.end(), extraKeys.begin(), extraKeys.end());
        topKeys.emplace_back("slice_views");
        onlyKeys(j, topKeys, what, "");
        readInput(j, s.study, what);
        readLayers(j, s.view.layers, what);
        readClipPlanes(j, s.view.clipPlanes, what);
        readSliceViews(j, s.sliceViews, what);
        for (const std::string& name : keysOf(settingsSchema(), ""))  // "camera", "slices"
            if (!keysOf(settingsSchema(), name).empty())
                if (const json* sec = section(j, name, what))
                    onlyKeys(*sec, keysOf(settingsSchema(), name), what, name + ".");
        for (const SettingRow& r : settingsSchema()) {
            if (r.key.empty() || r.type == SettingType::Custom)
                continue;
            if (r.section().empty()) {
                readRow(r, j, what, s, r.set);
            } else if (const json* sec = section(j, r.section(), what)) {
                readRow(r, *sec, what, s, r.set);
            }
        }
        if (version < 2)
            migrateFromVersion1(j, s.view);
        if (version < 3)  // a positive elevation lowered the camera then; it raises it now
            s.view.camera.elevationDeg = -s.view.camera.elevationDeg;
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

}  // namespace clearview::app
