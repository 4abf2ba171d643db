// The smooth surface of a segment (docs/RENDERING.md, 9.1): the indicator of a set of labels (1
// inside, 0 outside), cropped to their bounding box with a margin and Gaussian-smoothed, so that
// its 0.5 iso-surface is smooth rather than voxel stairs and its gradient gives smooth normals. The
// smoothed values are then levelled to the label (docs/RENDERING.md, 9.1):
// each is raised to a power, varying smoothly through the crop, that puts the 0.5 surface through
// the label's own faces (the midpoints between inside and outside voxel centres), so that the
// surface encloses the label's volume and thin structures keep their width. Everyone who shows,
// exports or measures a segment surface takes it at 0.5 of this field.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/LabelMap.h"
#include "core/Volume.h"
#include "segmentation/LabelOps.h"
#include "segmentation/Scratch.h"

namespace clearview::seg {

// The indicator as int16 0..32767 (for 0..1) on the cropped grid (same orientation and spacing as
// the map, LPS). sigmaVoxels: the Gaussian's standard deviation along each axis, in voxels; along
// an axis where the segment spans fewer than 4 * sigmaVoxels voxels, a quarter of its span (so that
// a segment on a single slice keeps its surface). The levels are smoothed over twice that width.
// Throws InputError when none of `labels` occurs in the map.
Volume smoothedIndicator(const LabelMap& map, const std::vector<int>& labels,
                         double sigmaVoxels = 1.0, int marginVoxels = 4);
// The same from the map's labelExtents(), which several segments of one map share.
Volume smoothedIndicator(const LabelMap& map, const LabelExtents& extents,
                         const std::vector<int>& labels, double sigmaVoxels = 1.0,
                         int marginVoxels = 4);
// The same with `scratch`'s buffers for the intermediate fields (several segments in turn).
Volume smoothedIndicator(const LabelMap& map, const LabelExtents& extents,
                         const std::vector<int>& labels, Scratch& scratch, double sigmaVoxels = 1.0,
                         int marginVoxels = 4);

// 1 where a voxel of the crop (the map's index box from `start`, `dims` voxels a side) carries any
// of `labels` in any layer, else 0 (also past the map's edges); i fastest.
std::vector<uint8_t> cropIndicator(const LabelMap& map, const std::vector<int>& labels,
                                   const std::array<int, 3>& start, const std::array<int, 3>& dims);
// The same into `out`, which holds the crop's voxel count of zeros.
void cropIndicator(const LabelMap& map, const std::vector<int>& labels,
                   const std::array<int, 3>& start, const std::array<int, 3>& dims,
                   std::vector<uint8_t>& out);

}  // namespace clearview::seg
