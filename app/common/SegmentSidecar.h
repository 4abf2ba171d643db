// Segment names and colours saved for 3D Slicer: a segmentation file (.seg.nrrd) holding the label
// map as stored (its own grid, LPS) with Slicer's segment fields (Segment{N}_Name, _Color,
// _LabelValue, _Layer, _Extent, ...), which Slicer opens as a segmentation with those names and
// colours, and which ClearView reads back as a label map (--labels). Written to a new file only
// (app/common/OutputPolicy.h): the user's inputs are never touched.
#pragma once

#include <string>
#include <vector>

#include "core/LabelMap.h"

namespace clearview::app {

// Writes `map`'s voxels (gzip) with the names, colours and label values of `segments` (those of
// `map` where empty) to `path` (a temporary file of writeOutput()). One layer: a 3-D NRRD; a map of
// several layers (overlapping segments): 4-D, the layer axis first, as Slicer writes them. Throws
// OutputError naming the file.
void writeSegNrrd(const std::string& path, const LabelMap& map,
                  const std::vector<Segment>& segments = {});

}  // namespace clearview::app
