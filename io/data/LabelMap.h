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
    std::vector<Segment> segments;  // the values present (or declared), ascending
    std::string sourcePath;
    std::vector<std::string> warnings;

    const Segment* find(int value) const {
        for (const Segment& s : segments)
            if (s.value == value) return &s;
        return nullptr;
    }
};

}  // namespace cv
