// Which pipeline stages a settings change invalidates. This is the one place that says it:
// camera, viewport and layer definitions -> extraction (and everything after it); hotspot, radius,
// weight, importance, distance scale, border, shaders, colours, light, background -> compositing.
#pragma once

#include "render/ViewSettings.h"

namespace cv::render {

enum Stage : unsigned {
    kStageNone = 0,
    kStageComposite = 1u << 0,
    kStageProximity = 1u << 1,  // distance importance / proximity readout along -N
    kStageCurvature = 1u << 2,
    kStageExtraction = 1u << 3,
    kStageAll = kStageComposite | kStageProximity | kStageCurvature | kStageExtraction,
};

// The stages that must re-run when the settings change from `before` to `after`.
unsigned invalidatedStages(const ViewSettings& before, const ViewSettings& after);

}  // namespace cv::render
