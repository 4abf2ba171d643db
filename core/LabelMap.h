// A label map (segmentation) in our own terms: one label value per voxel on a Grid in LPS mm, and a
// segment table giving each value its name and colour.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/Grid.h"

namespace clearview {

struct Segment {
    int value = 0;
    std::string name;
    std::array<uint8_t, 3> color{255, 255, 255};
    bool colorGiven =
        false;             // the file gave this colour (else a default, app/common/SegmentColors.h)
    float opacity = 1.0f;  // how opaque its surface is drawn, 0..1 (the user's; files give none)
    bool operator==(const Segment&) const = default;
};

// The colour a label value gets when its file names none: hues spread by the golden angle.
inline std::array<uint8_t, 3> labelColor(int value) {
    const double h = std::fmod(value * 137.508, 360.0) / 60.0, s = 0.65, val = 0.9;
    const double c = val * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = val - c;
    double r = 0, g = 0, b = 0;
    if (h < 1) {
        r = c;
        g = x;
    } else if (h < 2) {
        r = x;
        g = c;
    } else if (h < 3) {
        g = c;
        b = x;
    } else if (h < 4) {
        g = x;
        b = c;
    } else if (h < 5) {
        r = x;
        b = c;
    } else {
        r = c;
        b = x;
    }
    return {uint8_t(std::lround((r + m) * 255)), uint8_t(std::lround((g + m) * 255)),
            uint8_t(std::lround((b + m) * 255))};
}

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
    // False where the file gave no orientation (as Volume::orientationKnown): its axes were
    // assumed to be L, P, S, and a warning says so.
    bool orientationKnown = true;

    // Whether voxel n carries any of the `wanted` values (indexed by label value), in any layer.
    bool carries(std::size_t n, const std::vector<bool>& wanted) const {
        if (wanted[labels[n]])
            return true;
        for (const auto& layer : moreLayers)
            if (wanted[layer[n]])
                return true;
        return false;
    }

    const Segment* find(int value) const {
        for (const Segment& s : segments)
            if (s.value == value)
                return &s;
        return nullptr;
    }
};

}  // namespace clearview
