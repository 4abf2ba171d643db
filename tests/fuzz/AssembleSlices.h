// What the series assembly does with slice headers before any voxel is read, for the fuzzers:
// validate and sort the slices (layoutSeries), survey their spacing, decide the grid, resample a
// tiny stack of them (small slices keep each run fast; grids beyond 2^20 voxels are refused).
// Refusals (InputError) are outcomes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/Error.h"
#include "io/SliceGeometry.h"

namespace clearview::fuzz {

inline void assembleTinySeries(const std::vector<io::SlicePlacement>& slices, int columns, int rows,
                               int16_t value) {
    try {
        // As io/DicomSeries.cpp does: the validator, the survey, the grid decided, then pixels.
        std::vector<std::string> names;
        for (std::size_t k = 0; k < slices.size(); ++k)
            names.push_back("slice" + std::to_string(k));
        const io::SeriesLayout layout = io::layoutSeries(slices, names, "fuzz");
        std::vector<io::SlicePlacement> sorted;
        for (std::size_t k : layout.order)
            sorted.push_back(slices[k]);
        if (!io::surveySlices(sorted).regular)
            (void)io::resampledGrid(sorted, columns, rows, 1 << 20);
        std::vector<int16_t> stack(sorted.size() * std::size_t(columns) * std::size_t(rows), value);
        (void)io::resampleSlices(sorted, stack, columns, rows, -1024, 1 << 20);
    } catch (const InputError&) {
    }
}

}  // namespace clearview::fuzz
