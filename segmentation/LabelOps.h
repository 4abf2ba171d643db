// Pure algorithms on label maps: per-segment statistics and resampling onto another grid.
// Positions are LPS mm; no I/O, no GUI, no GL.
#pragma once

#include <array>
#include <limits>
#include <vector>

#include "core/LabelMap.h"

namespace clearview::seg {

struct SegmentStats {
    int value = 0;
    std::size_t voxels = 0;
    Vec3 centroidLps;  // mean of the segment's voxel centres, LPS mm
};

// One entry per segment in `map.segments` (in that order), counted on the map's own grid.
std::vector<SegmentStats> segmentStats(const LabelMap& map);

// The map resampled onto `target` by physical position (nearest label); voxels of `target`
// outside the map get 0. The segment table is kept.
LabelMap resampleNearest(const LabelMap& map, const Grid& target);

// Indexed by label value: true for each of `labels` (values outside 1..65535 are ignored).
std::vector<bool> labelSet(const std::vector<int>& labels);

// The index box (inclusive) of the voxels carrying any of `wanted` in any layer. Throws InputError
// naming the map's file when there is none.
struct IndexBox {
    std::array<int, 3> lo, hi;
};
IndexBox segmentBounds(const LabelMap& map, const std::vector<bool>& wanted,
                       const std::vector<int>& labels);

// Per label value (the index; 0, the background, is left empty): how many voxels carry it in any
// layer and their index box. One pass over the map on every core: the work all the segments of a
// map share, done once for all of them.
struct LabelExtent {
    std::size_t voxels = 0;
    IndexBox box{{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(),
                  std::numeric_limits<int>::max()},
                 {-1, -1, -1}};
};
using LabelExtents = std::vector<LabelExtent>;  // 65536 entries
LabelExtents labelExtents(const LabelMap& map);

// The index box of `labels` from the map's extents: segmentBounds() without reading the voxels.
// Throws InputError naming the map's file when none of them occurs.
IndexBox segmentBounds(const LabelMap& map, const LabelExtents& extents,
                       const std::vector<int>& labels);

// How many voxels of `target` the map covers (non-zero overlap in LPS).
std::size_t overlapVoxels(const LabelMap& map, const Grid& target);

}  // namespace clearview::seg
