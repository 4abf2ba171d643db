// Defaults that fit the study at hand, for what the user did not set (the window on opening a
// study, the CLI without --radius / --distance-scale): a body is not a skull under thin skin.
#pragma once

#include "io/data/Volume.h"
#include "render/Renderer.h"
#include "render/ViewSettings.h"

namespace cv::app {

// The hotspot radius (mm): 15 % of the volume's diagonal (the paper's), within 20..60 mm, whole
// millimetres: 57 mm on a head, 60 mm on a chest, where 15 % (93 mm) would open half the body.
double defaultRadiusMm(const Volume& volume);

// The bone iso-value (HU): 300 for a CT with bone (at least 0.05 % of its voxels at or above
// 300); otherwise the volume's 99.5th percentile (an MR, a phantom, a scan without bone).
double defaultBoneIsoHu(const Volume& volume);

// Puts every iso-surface focus layer of `view` (the preset's bone) at defaultBoneIsoHu.
void fitIsoFocusToStudy(render::ViewSettings& view, const Volume& volume);

// The distance scale (mm) measured on the first frame: the median depth, along the view, from
// the first context hit to the nearest focus hit over a 24x18 grid of the renderer's pixels
// where both exist, within 5..50 mm and whole; `fallbackMm` where no pixel has both. 20-30 mm on
// a chest, where the paper's scale (10 mm) shows nothing. The renderer keeps its settings.
double measuredDistanceScaleMm(render::Renderer& renderer, double fallbackMm);

}  // namespace cv::app
