// Turning layer specifications into what the renderer draws: segment names resolved against the
// label map, smoothed indicators for segment layers, meshes read from their files. Shared by the
// window and the CLI.
#pragma once

#include <array>
#include <vector>

#include "app/common/Study.h"
#include "app/common/TransferFunctions.h"
#include "render/Renderer.h"
#include "render/ViewSettings.h"

namespace clearview::app {

// Fills each segment layer's label values from its name ("liver", "5", "liver+spleen"), and its
// colour from the label table where `keepColor[i]` is false. Throws InputError for a name the
// map does not have, or segment layers without a label map.
void resolveSegmentLayers(render::ViewSettings& settings, const Study& study,
                          const std::vector<bool>& keepColor = {});

// The label value of a segment named by its name (compared without case, with spaces, '-' and '_'
// alike) or by its label value, as segment:NAME names it. Throws InputError naming the map's
// file and listing some of its segments.
int findSegment(const LabelMap& map, const std::string& nameOrValue);

// A segment's colour as a layer draws it (RGB 0..1).
std::array<float, 3> layerColor(const Segment& segment);

// A focus layer showing one segment of the label table in its own colour and opacity.
render::Layer focusSegmentLayer(const Segment& segment, render::SurfaceShader shader);

// Gives the renderer the fields, meshes and transfer functions the layers need that it does not
// have yet (each read from its file or the embedded presets once).
void provideLayerData(render::Renderer& renderer, const render::ViewSettings& settings,
                      const Study& study);

}  // namespace clearview::app
