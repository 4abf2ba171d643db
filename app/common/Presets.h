// Presets: views as data files (resources/presets/*.json, embedded; or files of one's own in the
// same form): layers and compositing settings, with focus segments picked from the label map by
// name. A preset can be saved from the current view.
#pragma once

#include <string>
#include <vector>

#include "app/common/Study.h"
#include "render/ViewSettings.h"

namespace clearview::app {

struct PresetInfo {
    std::string id;    // "skin-bone", "organs", "vessels"
    std::string name;  // as the menu shows it
};

std::vector<PresetInfo> builtInPresets();

// The view `current` with the preset applied: its layers and compositing settings; the camera and
// hotspot stay. Focus segments come from the ticked ones in `current` where the preset says so
// ("use_ticked_segments"), else from the label map by the preset's names; "focus_as_one_layer"
// makes them one surface. Throws InputError when the preset needs segments the study does not have.
render::ViewSettings applyPreset(const std::string& idOrPath, const Study& study,
                                 const render::ViewSettings& current);

// Writes the current layers and compositing settings as a preset file (atomic).
void savePreset(const std::string& path, const std::string& name, const render::ViewSettings& view,
                bool overwrite);

}  // namespace clearview::app
