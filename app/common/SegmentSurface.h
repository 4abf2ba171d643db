// A segment's surface as an STL file, the one way the window and the CLI (--export-stl) make it:
// the label map's indicator of the segment's values, Gaussian-smoothed and levelled to the label
// (seg::smoothedIndicator: the surface encloses the label's volume, thin vessels keep their
// width), contoured at 0.5 (io::writeSurfaceStl), in LPS mm.
//
// The grid is the label map's own, as stored (Study::labelsAsStored), not the label map resampled
// onto the CT (Study::labels, what the renderer samples). The segmentation was drawn on its own
// voxels: resampling it by nearest label onto another grid moves its boundary by up to half a CT
// voxel, turns its stairs into the CT's coarser ones where the CT is coarser or was reduced to fit
// the GPU, and cuts it at the CT's extent. On its own grid the exported anatomy is what was
// segmented (tests/unit/SegmentSurfaceTest.cpp pins the difference on a sphere).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "app/common/Study.h"
#include "core/Volume.h"

namespace clearview::app {

// The smoothed indicator of `labels` (label values) on the label map's own grid.
// Throws InputError when the study has no label map or none of `labels` occurs in it.
Volume segmentSurfaceIndicator(const Study& study, const std::vector<int>& labels);

// Writes the surface of `labels` to `path` (overwriting it; callers stage outputs themselves) and
// returns the number of triangles. Throws InputError (no label map, no such segment, no surface),
// OutputError (the file cannot be written).
std::size_t writeSegmentStl(const std::string& path, const Study& study,
                            const std::vector<int>& labels);

}  // namespace clearview::app
