#include "render/Stages.h"

namespace cv::render {

unsigned invalidatedStages(const ViewSettings& a, const ViewSettings& b) {
    // Geometry of the layers: where rays hit. Everything downstream depends on it.
    bool extraction = a.camera != b.camera || a.stepVoxels != b.stepVoxels ||
                      a.smoothThickSlices != b.smoothThickSlices ||
                      a.emptySpaceSkipping != b.emptySpaceSkipping ||
                      a.layers.size() != b.layers.size() || a.cropLps != b.cropLps ||
                      a.clipPlanes != b.clipPlanes || a.clipAtHotspot != b.clipAtHotspot ||
                      (b.clipAtHotspot && (a.hasFocusPoint != b.hasFocusPoint || !(a.focusPoint == b.focusPoint)));
    for (std::size_t i = 0; !extraction && i < a.layers.size(); ++i) {
        const Layer &x = a.layers[i], &y = b.layers[i];
        extraction = x.role != y.role || x.source != y.source || x.isoHu != y.isoHu ||
                     x.segments != y.segments || x.meshPath != y.meshPath ||
                     x.transferFunction != y.transferFunction;
    }
    if (extraction) return kStageAll;

    unsigned stages = kStageNone;
    if (a.maxProximityMm != b.maxProximityMm) stages |= kStageProximity | kStageShade | kStageComposite;

    // A layer's colour and importance at each pixel (what does not depend on the hotspot).
    const bool shade = a.cutWindow != b.cutWindow || a.cutLevel != b.cutLevel || a.importance != b.importance || a.distanceScaleMm != b.distanceScaleMm ||
                       a.ambient != b.ambient || a.lightAzimuthDeg != b.lightAzimuthDeg ||
                       a.lightElevationDeg != b.lightElevationDeg || a.lightOffsetMm.x != b.lightOffsetMm.x ||
                       a.lightOffsetMm.y != b.lightOffsetMm.y || a.lightOffsetMm.z != b.lightOffsetMm.z ||
                       a.layers != b.layers;  // shader, colour, name, visibility
    if (shade) stages |= kStageShade | kStageComposite;

    // The rest is blended per pixel in the compositing pass.
    const bool composite =
        a.hasFocusPoint != b.hasFocusPoint || a.focusPoint.x != b.focusPoint.x ||
        a.focusPoint.y != b.focusPoint.y || a.focusPoint.z != b.focusPoint.z ||
        a.radiusMm != b.radiusMm || a.hotspotShape != b.hotspotShape || a.contextWeight != b.contextWeight || a.border != b.border ||
        a.background != b.background || a.transparentBackground != b.transparentBackground ||
        a.debugView != b.debugView || a.debugLayer != b.debugLayer;
    if (composite) stages |= kStageComposite;
    return stages;
}

}  // namespace cv::render
