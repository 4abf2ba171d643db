#include "app/common/Presets.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>

#include "app/common/LayerData.h"
#include "app/common/Session.h"
#include "io/data/AtomicFile.h"
#include "io/data/BoundedFile.h"
#include "io/data/Error.h"
#include "app/common/Resources.h"

namespace cv::app {

using json = nlohmann::json;

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

json loadPresetJson(const std::string& idOrPath) {
    std::string text;
    if (const embedded::File* f = embedded::appResources().find("presets/" + idOrPath + ".json")) {
        text = std::string(f->text());
    } else {
        // Not a built-in name: a file of one's own, read as every input is (regular files only).
        text = readWholeFile(idOrPath, "the preset file", kMaxTextFileBytes);
    }
    try {
        return json::parse(text);
    } catch (const json::exception& e) {
        throw InputError(idOrPath + ": not a valid preset (" + e.what() + ")");
    }
}

}  // namespace

std::vector<PresetInfo> builtInPresets() {
    std::vector<PresetInfo> out;
    for (const char* id : {"skin-bone", "organs", "vessels"})
        out.push_back({id, loadPresetJson(id).value("name", id)});
    return out;
}

render::ViewSettings applyPreset(const std::string& idOrPath, const Study& study, const render::ViewSettings& current) {
    const json j = loadPresetJson(idOrPath);
    // The preset's keys are those of a session; what it does not name keeps the defaults.
    const Session parsed = sessionFromJson(j, idOrPath,
                                           {"name", "description", "focus_segments", "focus_segments_containing",
                                            "focus_shader", "focus_as_one_layer", "focus_color", "use_ticked_segments"});
    render::ViewSettings v = current;
    v.layers = parsed.view.layers;
    v.importance = parsed.view.importance;
    v.contextWeight = parsed.view.contextWeight;
    v.distanceScaleMm = parsed.view.distanceScaleMm;
    v.border = parsed.view.border;
    // The hotspot's shape and depth, the cuts, the light and the smoothing where the preset names
    // them (a saved view has them all); otherwise the current view keeps its own.
    const render::ViewSettings& p = parsed.view;
    if (j.contains("hotspot_shape")) v.hotspotShape = p.hotspotShape;
    if (j.contains("focus_depth_mm")) v.focusDepthMm = p.focusDepthMm;
    if (j.contains("max_proximity_mm")) v.maxProximityMm = p.maxProximityMm;
    if (j.contains("crop_lps")) v.cropLps = p.cropLps;
    if (j.contains("clip_planes")) v.clipPlanes = p.clipPlanes;
    if (j.contains("clip_at_hotspot")) v.clipAtHotspot = p.clipAtHotspot;
    if (j.contains("cut_window")) {
        v.cutWindow = p.cutWindow;
        v.cutLevel = p.cutLevel;
    }
    if (j.contains("light_deg")) {
        v.lightAzimuthDeg = p.lightAzimuthDeg;
        v.lightElevationDeg = p.lightElevationDeg;
    }
    if (j.contains("smooth_thick_slices")) v.smoothThickSlices = p.smoothThickSlices;

    const bool wantsSegments = j.contains("focus_segments") || j.contains("focus_segments_containing");
    std::vector<int> values;  // the ticked segments first, where the preset says so
    if (j.value("use_ticked_segments", false))
        for (const render::Layer& l : current.layers)
            if (l.source == render::LayerSource::Segment && l.role == render::LayerRole::Focus && l.segments.size() == 1)
                values.push_back(l.segments.front());
    if (wantsSegments && values.empty() && study.labels) {
        for (const Segment& s : study.labels->segments) {
            const std::string name = lower(s.name);
            bool take = false;
            for (const auto& n : j.value("focus_segments", std::vector<std::string>{})) take |= name == lower(n);
            for (const auto& n : j.value("focus_segments_containing", std::vector<std::string>{}))
                take |= name.find(lower(n)) != std::string::npos;
            if (take) values.push_back(s.value);
        }
    }
    if (!wantsSegments) return v;
    if (values.empty())
        throw InputError(std::string(j.value("name", idOrPath)) + ": this study has no label map with such segments");
    render::SurfaceShader shader = render::SurfaceShader::Diffuse;
    render::parseShader(j.value("focus_shader", "diffuse"), shader);
    if (j.value("focus_as_one_layer", false) && !values.empty()) {
        // Many small structures (vessels) as one surface: one field, one colour.
        render::Layer l;
        l.role = render::LayerRole::Focus;
        l.source = render::LayerSource::Segment;
        l.segments = values;
        std::sort(l.segments.begin(), l.segments.end());
        for (int value : l.segments)
            if (const Segment* s = study.labels->find(value)) l.name += (l.name.empty() ? "" : "+") + s->name;
        l.shader = shader;
        const auto c = j.value("focus_color", std::vector<double>{0.85, 0.2, 0.2});
        if (c.size() == 3 && std::all_of(c.begin(), c.end(), [](double x) { return x >= 0 && x <= 1; }))
            l.color = {float(c[0]), float(c[1]), float(c[2])};
        v.layers.push_back(l);
        return v;
    }
    // One layer each, as far as one pass samples distinct segment surfaces.
    int fields = 0;
    for (int value : values) {
        if (++fields > 9) break;
        if (int(v.layers.size()) >= render::ViewSettings::kMaxLayers) break;
        if (const Segment* s = study.labels ? study.labels->find(value) : nullptr)
            v.layers.push_back(focusSegmentLayer(*s, shader));
    }
    return v;
}

void savePreset(const std::string& path, const std::string& name, const render::ViewSettings& view, bool overwrite) {
    Session s;
    s.view = view;
    nlohmann::ordered_json j = sessionToJson(s);
    for (const char* key : {"input", "size", "camera", "hotspot_lps", "debug_view", "debug_layer"}) j.erase(key);
    j["name"] = name;
    writeFileAtomic(path, j.dump(2) + "\n", overwrite);
}

}  // namespace cv::app
