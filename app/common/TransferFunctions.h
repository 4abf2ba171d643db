// The transfer functions of volume layers as the application reads them: presets shipped as JSON
// in resources/transfer-functions/ (embedded in the application, app/common/Resources.h), or a
// JSON file of one's own. The renderer takes the result as a value (provideLayerData).
#pragma once

#include <string>
#include <vector>

#include "render/TransferFunction.h"

namespace clearview::app {

// Preset names: "ct-soft-tissue", "ct-bone", "ct-angio".
std::vector<std::string> transferPresetNames();
// Throws clearview::UsageError for a name that is not a preset.
render::TransferFunction transferPreset(const std::string& name);
// A preset name, or the path of a JSON file of one's own (ending in .json) with the presets' form:
// {"name": ..., "points": [{"hu": -100, "rgb": [r, g, b], "opacity": per_mm}, ...]}.
// Throws clearview::UsageError for an unknown preset, clearview::InputError for an unreadable file.
render::TransferFunction transferFunctionNamed(const std::string& nameOrPath);
// Parses the JSON of a preset file. Throws clearview::InputError naming `what`.
render::TransferFunction parseTransferFunction(const std::string& json, const std::string& what);

}  // namespace clearview::app
