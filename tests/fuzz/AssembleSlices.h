// What the series assembly does with slice headers before any voxel is read, for the fuzzers:
// sort the slices, survey their spacing, resample a tiny stack of them (small slices keep each
// run fast; the resampler refuses grids it cannot hold). Refusals (InputError) are outcomes.
#pragma once

#include <cstdint>
#include <vector>

#include "io/SliceGeometry.h"
#include "io/data/Error.h"

namespace cv::fuzz {

inline void assembleTinySeries(const std::vector<io::SlicePlacement>& slices, int columns, int rows,
                               int16_t value) {
    try {
        const std::vector<std::size_t> order = io::sortSlices(slices, "fuzz");
        std::vector<io::SlicePlacement> sorted;
        for (std::size_t k : order) sorted.push_back(slices[k]);
        (void)io::surveySlices(sorted);
        std::vector<int16_t> stack(sorted.size() * std::size_t(columns) * std::size_t(rows), value);
        (void)io::resampleSlices(sorted, stack, columns, rows);
    } catch (const InputError&) {
    }
}

}  // namespace cv::fuzz
