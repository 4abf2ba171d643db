// 3D Slicer's segmentation files (.seg.nrrd): the segment fields of the header (SegmentN_Name,
// _Color as RGB in 0..1, _LabelValue, _Layer) applied to a label map of one layer, or turning a
// map of several layers into segments that stay apart where they overlap.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/NrrdReader.h"
#include "io/data/LabelMap.h"

namespace cv::io {

struct SlicerSegment {
    std::string name;
    std::optional<std::array<uint8_t, 3>> color;
    int labelValue = 0, layer = 0;
};

// The segments the key/value fields declare, in their order. Throws InputError naming `path`.
std::vector<SlicerSegment> slicerSegments(const std::map<std::string, std::string>& keyValues,
                                          const std::string& path);

// Names and colours for the label values a one-layer map holds.
void applySlicerSegments(LabelMap& map, const std::map<std::string, std::string>& keyValues,
                         const std::string& path);

// A segmentation of several layers: each (layer, label value) becomes a segment of its own value
// (its SegmentN index + 1; values no segment declares follow), so that segments sharing a voxel in
// different layers stay separate. Throws InputError naming `path`.
LabelMap slicerLayeredMap(NrrdLabelLayers&& layers, const std::string& path);

}  // namespace cv::io
