// Which pipeline stages a settings change invalidates. This is the one place that says it:
// camera, viewport and layer definitions -> extraction (and everything after it); shaders,
// colours, light, importance, distance scale -> shading (and compositing); hotspot, radius,
// weight, border, background -> compositing alone.
#pragma once

#include "render/ViewSettings.h"

namespace cv::render {

enum Stage : unsigned {
    kStageNone = 0,
    kStageComposite = 1u << 0,
    kStageShade = 1u << 1,
    kStageProximity = 1u << 2,  // distance importance / proximity readout along -N
    kStageCurvature = 1u << 3,
    kStageExtraction = 1u << 4,
    kStageAll = kStageComposite | kStageShade | kStageProximity | kStageCurvature | kStageExtraction,
};

// The stages that must re-run when the settings change from `before` to `after`.
unsigned invalidatedStages(const ViewSettings& before, const ViewSettings& after);

}  // namespace cv::render
