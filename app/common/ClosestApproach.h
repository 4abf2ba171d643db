// Closest approach: where a segment comes closest to the context surface (the skin, from which a
// surgeon reaches it) or to a second segment (a tumour to a vessel), with the distance in LPS mm
// and a point on each surface. The surfaces are those the renderer shows: a segment's is the 0.5
// level of its smoothed indicator, an iso-surface's the level of the CT where it faces the air
// around the body. Faces where the scan ends (the outermost voxel layer of the volume) are cuts,
// not surfaces of the patient, and never count. The distance is the one every proximity readout
// gives (app/common/Proximity.h, surfaceGap), over the whole scan: none of them reads less.
#pragma once

#include <string>
#include <vector>

#include "app/common/Proximity.h"
#include "app/common/Study.h"
#include "render/ViewSettings.h"

namespace clearview::app {

struct ClosestApproach {
    double distanceMm = 0;  // 0 where the two overlap; unrounded
    double stepMm = 0.1;    // how finely it is known (distanceStepMm): print with distanceText
    Vec3 lpsA;              // on the first segment's surface (its foot, distanceMm from lpsB)
    Vec3 lpsB;              // on the context surface (one segment) or on the second segment
    // Where the hotspot goes: lpsB with one segment (the context clears right where it comes
    // closest, the segment lies distanceMm beneath); the midpoint of the two with two segments.
    Vec3 hotspotLps;
    std::string nameA;  // "liver"
    std::string nameB;  // the context layer's spec ("iso:-500", "segment:skin") or the second name
};

// "liver" or "tumour,vessel" (names or label values, '+' joining several labels into one
// structure). Throws UsageError for an empty name, more than two, or the same one twice.
std::vector<std::string> parseClosestSegments(const std::string& text);

// With one segment: to the first visible context layer that is an iso-surface or a segment (volume
// and mesh contexts are passed over). With two: between them. Throws UsageError without a context
// surface to measure to, InputError without a label map, for a name the map does not have, or
// when no surface point of one of them lies inside the scan (off its cut faces). `cache`
// (optional) supplies and keeps the exterior masks and indicators.
ClosestApproach closestApproach(const Study& study, const render::ViewSettings& settings,
                                const std::vector<std::string>& segments,
                                ProximityCache* cache = nullptr);

}  // namespace clearview::app
