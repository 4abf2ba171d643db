// 3D Slicer's segmentation files (.seg.nrrd): the segment fields of the header (SegmentN_Name,
// _Color as RGB in 0..1, _LabelValue, _Layer) applied to a label map of one layer, or turning a
// map of several layers into segments that stay apart where they overlap. What the fields and the
// voxels do not agree on is said, never dropped quietly: a segment without voxels, voxels of a
// value no segment names, a SegmentN missing between others.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/LabelMap.h"
#include "io/NrrdReader.h"

namespace clearview::io {

struct SlicerSegment {
    std::string name;
    std::optional<std::array<uint8_t, 3>> color;
    int labelValue = 0, layer = 0;
    int index = 0;  // N of its SegmentN_ fields
};

// The segments the key/value fields declare, by N (every SegmentN_Name there is; a gap in the
// numbering is noted in `notices`). Refuses, naming `path`: a label value outside 1..65535, two
// segments with one label value in one layer, and two segments of one name (compared as a
// segment is chosen by name: without case, with spaces, '-' and '_' alike), naming both: which is
// which could not be told. Throws InputError.
std::vector<SlicerSegment> slicerSegments(const std::map<std::string, std::string>& keyValues,
                                          const std::string& path,
                                          std::vector<std::string>* notices = nullptr);

// Names and colours for the label values a one-layer map holds; a notice in map.warnings for
// declared segments without voxels and for values no segment declares.
void applySlicerSegments(LabelMap& map, const std::map<std::string, std::string>& keyValues,
                         const std::string& path);

// A segmentation of several layers: each (layer, label value) becomes a segment of its own value
// (its SegmentN index + 1; values no segment declares follow, with a notice), so that segments
// sharing a voxel in different layers stay separate. Throws InputError naming `path`.
LabelMap slicerLayeredMap(NrrdLabelLayers&& layers, const std::string& path);

}  // namespace clearview::io
