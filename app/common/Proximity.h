// Proximity planning: within the hotspot, how close does the context surface come to a focus
// segment? The context surface is found in the data itself inside the hotspot sphere (voxels of an
// iso-surface that face the air around the body, or of a context segment's boundary), so parts
// turned away from the view count too; the distance to each focus segment comes from its signed
// distance field.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/common/Study.h"
#include "render/ViewSettings.h"
#include "segmentation/SignedDistance.h"

namespace cv::app {

struct HotspotProximity {
    double mm = 0;      // the smallest distance, context surface to focus surface
    Vec3 contextLps;    // where on the context surface
    std::string focus;  // which focus segment
};

// Voxels below `iso` connected to the volume's border (the air around the body), 6-connected.
std::vector<bool> exteriorBelow(const Volume& volume, double iso);

// Exterior masks by iso-value, kept between calls for one study (the flood fill is the costly
// part).
using ExteriorCache = std::map<double, std::shared_ptr<const std::vector<bool>>>;

// Focus fields: (name, field) of the focus segment layers. Empty without a hotspot, a context
// surface inside it, or a focus field reaching it. `cache` (optional) supplies and keeps masks.
std::optional<HotspotProximity> closestFocusInHotspot(
    const Study& study, const render::ViewSettings& settings,
    const std::vector<std::pair<std::string, const seg::SignedDistanceField*>>& focusFields,
    ExteriorCache* cache = nullptr);

}  // namespace cv::app
