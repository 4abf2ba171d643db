// Proximity planning: how close does a segment come to another surface (the skin from which a
// surgeon reaches it, or a second segment)? One answer for every figure the programs give
// (docs/RENDERING.md, 9.3): the closest approach over the whole scan, the closest
// inside the hotspot, the readout under the cursor and --measure. A segment's distance is its
// signed distance field (seg::signedDistance); the other surface is the set of points where its
// field crosses its level on the edges between voxel centres (exactly on the trilinear surface the
// renderer marches to), off the scan's cut faces. A figure over part of the surface (inside the
// hotspot) is the same minimum over fewer of those points, so it is never below the whole one.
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

namespace clearview::app {

struct HotspotProximity {
    double mm = 0;      // the smallest distance, context surface to focus surface
    Vec3 contextLps;    // where on the context surface
    std::string focus;  // which focus segment
};

// Voxels below `iso` connected to the volume's border (the air around the body), 6-connected.
std::vector<bool> exteriorBelow(const Volume& volume, double iso);

// What the proximity figures keep between calls for one study: the exterior masks by iso-value
// (the flood fill is the costly part) and the indicators of context segments, by label values.
struct ProximityCache {
    std::map<double, std::shared_ptr<const std::vector<bool>>> exteriors;
    std::map<std::vector<int>, std::shared_ptr<const Volume>> indicators;
};

// A surface measured to: an iso-surface of the CT where it faces the air around the body (the
// skin, not the lungs' walls behind it), or a segment's (0.5 of seg::smoothedIndicator).
struct MeasuredSurface {
    std::string name;                                   // "iso:-500", "segment:skin", "liver"
    std::shared_ptr<const Volume> field;                // the CT, or the segment's indicator
    double level = 0;                                   // in the field's values
    std::shared_ptr<const std::vector<bool>> exterior;  // an iso-surface's air around the body
};

// The first visible context layer that is an iso-surface or a segment (volume and mesh contexts
// are passed over): "the context surface" of every proximity figure. nullptr when there is none.
const render::Layer* contextSurfaceLayer(const render::ViewSettings& settings);

// The surface of a context layer (iso or segment; its segments resolved), or of the segment of
// `labels` called `name`. `cache` supplies and keeps masks and indicators.
MeasuredSurface layerSurface(const Study& study, const render::Layer& layer, ProximityCache& cache);
MeasuredSurface segmentSurface(const Study& study, const std::string& name,
                               const std::vector<int>& labels, ProximityCache& cache);

// The LPS points where `s` crosses its level on the edges between voxel centres of its field
// (within the LPS box [boxLo, boxHi] when given), leaving out those on the outermost voxel layer
// of `scan` (the CT's grid: where the scan ends, surfaces are cuts, not the patient's).
std::vector<Vec3> surfacePoints(const MeasuredSurface& s, const Grid& scan,
                                const std::optional<std::pair<Vec3, Vec3>>& box = std::nullopt);

// The distance from a segment to another surface, the one function behind every figure: the
// least of the segment's signed distance (mm) over `points` of the other surface, 0 where they
// touch or overlap. `onOther` is that point; `onSegment` its foot on the segment, down the
// field's gradient, so that the two lie `mm` apart. Empty when no point lies within the field.
struct SurfaceGap {
    double mm = 0;
    Vec3 onOther, onSegment;
};
std::optional<SurfaceGap> surfaceGap(const seg::SignedDistanceField& segment,
                                     const std::vector<Vec3>& points);
// The same from one point (the cursor's, a --measure pixel's): 0 inside or on the segment.
std::optional<double> distanceToSegment(const seg::SignedDistanceField& segment, const Vec3& lps);

// Focus fields: (name, field) of the focus segment layers. The closest the context surface
// (contextSurfaceLayer) comes to any of them at its points inside the hotspot sphere. Empty
// without a hotspot, a context surface inside it, or a focus field reaching it.
std::optional<HotspotProximity> closestFocusInHotspot(
    const Study& study, const render::ViewSettings& settings,
    const std::vector<std::pair<std::string, const seg::SignedDistanceField*>>& focusFields,
    ProximityCache* cache = nullptr);

// How finely a distance between surfaces on `grid` (the CT as shown, which the label map is
// resampled onto) is known, and so printed: the largest of 0.1, 0.2, 0.5, 1, 2 and 5 mm that is
// at most half the coarsest voxel spacing (1 mm on 3 mm voxels, 0.5 mm on 1 mm voxels).
double distanceStepMm(const Grid& grid);
// `mm` rounded to a whole number of steps (the figure the JSON reports carry).
double roundedDistanceMm(double mm, double stepMm);
// "21 mm", "17.5 mm": every readout of a distance (status bar, overlay, ruler) prints this.
std::string distanceText(double mm, double stepMm);

}  // namespace clearview::app
