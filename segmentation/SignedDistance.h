// The signed distance to a segment's surface, in mm, for proximity queries ("how close is the
// tumour to the vessel"): negative inside, positive outside, on the segment's bounding box grown
// by a margin (farther points report "beyond the margin") and kept within the map (one voxel past
// its edges: no anatomy lies beyond). The surface is the one every program shows and exports, 0.5
// of the segment's levelled smoothed indicator (segmentation/SmoothedIndicator.h), taken where it
// crosses the edges between voxel centres: each voxel's distance is to the crossings of the
// nearest voxel at the end of such an edge (an exact Euclidean distance transform, Felzenszwalb
// and Huttenlocher's lower envelope, one axis at a time, anisotropic spacing, carrying which site
// is nearest), each crossing standing for a disc of surface across its normal
// (docs/RENDERING.md, 9.3).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "core/LabelMap.h"
#include "core/Volume.h"
#include "segmentation/LabelOps.h"
#include "segmentation/Scratch.h"

namespace clearview::seg {

// How far from a segment the readouts' fields reach (mm): the window's and --measure's; the
// closest approach's reaches at least as far, with the same values where both reach.
inline constexpr double kReadoutMarginMm = 40;

struct SignedDistanceField {
    Grid grid;              // cropped, the map's orientation and spacing
    std::vector<float> mm;  // per voxel of `grid`
    double marginMm = 0;
    // Trilinear at an LPS point; empty outside the field (farther than the margin from the
    // segment).
    std::optional<double> at(Vec3 lps) const;
};

// Where a field over `box` (map voxel indices) with `marginMm` lies on the map's index grid: the
// box grown by the margin, clipped to one voxel past the map's edges.
struct FieldCrop {
    std::array<int, 3> start, dims;
};
FieldCrop distanceFieldCrop(const Grid& map, const IndexBox& box, double marginMm);

// Throws InputError when none of `labels` occurs in the map.
SignedDistanceField signedDistance(const LabelMap& map, const std::vector<int>& labels,
                                   double marginMm = kReadoutMarginMm);
// The same from the map's labelExtents(), which several segments of one map share.
SignedDistanceField signedDistance(const LabelMap& map, const LabelExtents& extents,
                                   const std::vector<int>& labels,
                                   double marginMm = kReadoutMarginMm);
// The same with `scratch`'s buffers for the intermediate ones (several segments in turn).
SignedDistanceField signedDistance(const LabelMap& map, const LabelExtents& extents,
                                   const std::vector<int>& labels, Scratch& scratch,
                                   double marginMm = kReadoutMarginMm);
// The same from the segment's smoothedIndicator() made already (the renderer's).
SignedDistanceField signedDistance(const LabelMap& map, const LabelExtents& extents,
                                   const std::vector<int>& labels, const Volume& indicator,
                                   Scratch& scratch, double marginMm = kReadoutMarginMm);

}  // namespace clearview::seg
