// Defaults that fit the study at hand, for what the user did not set (the window on opening a
// study, the CLI without --radius / --distance-scale): a body is not a skull under thin skin.
#pragma once

#include "core/Volume.h"
#include "render/Renderer.h"
#include "render/ViewSettings.h"

namespace clearview::app {

// The hotspot radius (mm): 15 % of the volume's diagonal (the paper's), within 20..60 mm, whole
// millimetres: 57 mm on a head, 60 mm on a chest, where 15 % (93 mm) would open half the body.
double defaultRadiusMm(const Volume& volume);

// The skin's iso-value in the volume's values: -500 HU, or where the values are not HU
// (Volume::values, segmentation/ValueScale.h) its place between their air and soft tissue.
double defaultSkinIso(const Volume& volume);

// The bone iso-value in the volume's values: 200 HU for a CT with bone (at least 0.05 % of its
// voxels at or above 300 HU), where a real sternum's and skull's thin cortex (455-576 HU, over
// marrow of 32-215 HU) closes; otherwise the volume's 99.5th percentile (an MR, a phantom, a scan
// without bone). Fitted likewise where the values are not HU.
double defaultBoneIso(const Volume& volume);

// Puts the default layers of `view` at the study's levels: iso context layers at defaultSkinIso,
// iso focus layers at defaultBoneIso. `isDefault` says which layers are the preset's (those the
// user did not give), in the order of view.layers; empty: all of them.
void fitDefaultLayersToStudy(render::ViewSettings& view, const Volume& volume,
                             const std::vector<bool>& isDefault = {});

// The distance scale (mm) measured on the first frame: the depth from the first context hit to
// the nearest focus surface as the importance reads it (along the view for view distance, else
// along -N, as distance importance does), over a 24x18 grid of the renderer's pixels where both
// exist. The scale covers those depths (twice their 90th percentile, whole mm within 5 mm
// and the proximity reach), so that the focus shows through the context above it (I = depth /
// scale below 1); `fallbackMm` where no pixel has a depth. The renderer keeps its settings.
double measuredDistanceScaleMm(render::Renderer& renderer, double fallbackMm);

}  // namespace clearview::app
