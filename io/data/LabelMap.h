// A label map (segmentation) in our own terms: one label value per voxel on a Grid in LPS mm, and a
// segment table giving each value its name and colour.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/data/Grid.h"

namespace cv {

struct Segment {
    int value = 0;
    std::string name;
    std::array<uint8_t, 3> color{255, 255, 255};
};

struct LabelMap {
    Grid grid;
    std::vector<uint16_t> labels;  // i fastest, then j, then k; 0 is background
    // Further layers on the same grid for segments that overlap those above (a DICOM SEG or a
    // Slicer .seg.nrrd may give one voxel to several segments). Every segment value is unique
    // across layers and lives in one layer only.
    std::vector<std::vector<uint16_t>> moreLayers;
    std::vector<Segment> segments;  // the values present (or declared), ascending
    std::string sourcePath;
    std::vector<std::string> warnings;

    // Whether voxel n carries any of the `wanted` values (indexed by label value), in any layer.
    bool carries(std::size_t n, const std::vector<bool>& wanted) const {
        if (wanted[labels[n]]) return true;
        for (const auto& layer : moreLayers)
            if (wanted[layer[n]]) return true;
        return false;
    }

    const Segment* find(int value) const {
        for (const Segment& s : segments)
            if (s.value == value) return &s;
        return nullptr;
    }
};

}  // namespace cv
