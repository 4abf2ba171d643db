#include "app/common/Presets.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>

#include "app/common/LayerData.h"
#include "app/common/Resources.h"
#include "app/common/Session.h"
#include "app/common/SettingsSchema.h"
#include "app/common/StudyDefaults.h"
#include "core/AtomicFile.h"
#include "core/BoundedFile.h"
#include "core/Error.h"

namespace clearview::app {

using json = nlohmann::json;

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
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

render::ViewSettings applyPreset(const std::string& idOrPath, const Study& study,
                                 const render::ViewSettings& current) {
    const json j = loadPresetJson(idOrPath);
    // The preset's keys are those of a session; what it does not name keeps the defaults.
    const Session parsed = sessionFromJson(
        j, idOrPath,
        {"name", "description", "focus_segments", "focus_segments_containing", "focus_shader",
         "focus_as_one_layer", "focus_color", "use_ticked_segments"});
    // The rows a preset holds (app/common/SettingsSchema.h, PresetUse): some always (their
    // defaults where the preset does not name them), the rest where the preset names them (a
    // saved view has them all); the camera and hotspot stay.
    Session target;
    target.view = current;
    for (const SettingRow& r : settingsSchema()) {
        if (r.preset == PresetUse::No ||
            (r.preset == PresetUse::IfNamed && !j.contains(std::string(r.key))))
            continue;
        if (r.key == "layers")
            target.view.layers = parsed.view.layers;
        else if (r.key == "clip_planes")
            target.view.clipPlanes = parsed.view.clipPlanes;
        else
            r.set(target, r.get(parsed));
    }
    render::ViewSettings v = target.view;
    // A built-in preset's skin and bone are the defaults: at this study's levels (fitted where its
    // values are not HU). A file of one's own keeps the levels it was saved with.
    const auto builtIn = builtInPresets();
    if (std::any_of(builtIn.begin(), builtIn.end(),
                    [&](const PresetInfo& p) { return p.id == idOrPath; }))
        fitDefaultLayersToStudy(v, study.volume);

    const bool wantsSegments =
        j.contains("focus_segments") || j.contains("focus_segments_containing");
    std::vector<int> values;  // the ticked segments first, where the preset says so
    if (j.value("use_ticked_segments", false))
        for (const render::Layer& l : current.layers)
            if (l.source == render::LayerSource::Segment && l.role == render::LayerRole::Focus &&
                l.segments.size() == 1)
                values.push_back(l.segments.front());
    if (wantsSegments && values.empty() && study.labels) {
        for (const Segment& s : study.labels->segments) {
            const std::string name = lower(s.name);
            bool take = false;
            for (const auto& n : j.value("focus_segments", std::vector<std::string>{}))
                take |= name == lower(n);
            for (const auto& n : j.value("focus_segments_containing", std::vector<std::string>{}))
                take |= name.find(lower(n)) != std::string::npos;
            if (take)
                values.push_back(s.value);
        }
    }
    if (!wantsSegments)
        return v;
    if (values.empty())
        throw InputError(std::string(j.value("name", idOrPath)) +
                         ": this study has no label map with such segments");
    render::SurfaceShader shader = render::SurfaceShader::Diffuse;
    if (j.contains("focus_shader") &&
        (!j.at("focus_shader").is_string() ||
         !render::parseEnum(j.at("focus_shader").get<std::string>(), shader)))
        throw InputError(idOrPath + ": \"focus_shader\" must be one of " +
                         render::namesInWords<render::SurfaceShader>());
    if (j.value("focus_as_one_layer", false) && !values.empty()) {
        // Many small structures (vessels) as one surface: one field, one colour.
        render::Layer l;
        l.role = render::LayerRole::Focus;
        l.source = render::LayerSource::Segment;
        l.segments = values;
        std::sort(l.segments.begin(), l.segments.end());
        for (int value : l.segments)
            if (const Segment* s = study.labels->find(value))
                l.name += (l.name.empty() ? "" : "+") + s->name;
        l.shader = shader;
        const auto c = j.value("focus_color", std::vector<double>{0.85, 0.2, 0.2});
        if (c.size() == 3 &&
            std::all_of(c.begin(), c.end(), [](double x) { return x >= 0 && x <= 1; }))
            l.color = {float(c[0]), float(c[1]), float(c[2])};
        v.layers.push_back(l);
        return v;
    }
    // One layer each, as far as one pass samples distinct segment surfaces.
    int fields = 0;
    for (int value : values) {
        if (++fields > 9)
            break;
        if (int(v.layers.size()) >= render::ViewSettings::kMaxLayers)
            break;
        if (const Segment* s = study.labels ? study.labels->find(value) : nullptr)
            v.layers.push_back(focusSegmentLayer(*s, shader));
    }
    return v;
}

void savePreset(const std::string& path, const std::string& name, const render::ViewSettings& view,
                bool overwrite) {
    Session s;
    s.view = view;
    // The version and the rows a preset applies: what is saved is what loading it sets.
    const nlohmann::ordered_json all = sessionToJson(s);
    nlohmann::ordered_json j = {{"version", all.at("version")}, {"name", name}};
    for (const SettingRow& r : settingsSchema())
        if (r.preset != PresetUse::No)
            j[std::string(r.key)] = all.at(std::string(r.key));
    writeFileAtomic(path, j.dump(2) + "\n", overwrite);
}

}  // namespace clearview::app
