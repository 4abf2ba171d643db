// Reading one DICOM series into a volume: the folder scanned (io/DicomScan.h), a series chosen,
// every slice's header checked (io/DicomHeaders.h) and its size against the volume budget, the
// geometry validated (io/SliceGeometry.h, layoutSeries) and the resampled grid decided, all before
// any pixel is decoded; then each slice decoded through ITK+GDCM as real numbers (rescale slope
// and intercept applied) and stored as int16, values beyond that range clipped with a notice that
// says how many.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "core/Progress.h"
#include "core/Volume.h"
#include "io/DicomHeaders.h"
#include "io/DicomScan.h"

namespace clearview::io {

// Every DICOM image series under `folder` (io/DicomScan.h), in a stable order. Throws InputError if
// the folder is missing or holds no image series.
std::vector<SeriesEntry> listDicomSeries(const std::string& folder);

// Picks a series: `selector` is a SeriesInstanceUID, a 1-based number into listDicomSeries(), or
// empty for the CT series with the most slices (any modality if there is no CT). A UID that several
// series share (split by study or frame of reference) must be given as a number.
// `choice` receives a sentence saying which series was taken and why.
std::size_t chooseSeries(const std::vector<SeriesEntry>& series, const std::string& selector,
                         std::string& choice);

// The reduction a series' grid needs (voxels averaged along i, j, k: core/BlockAverage.h), asked
// once the grid is known from the headers and before any pixel is decoded; {1, 1, 1} for none.
using ReductionPlan = std::function<std::array<int, 3>(const Grid& full)>;

// Reads one DICOM series as HU (int16) with its LPS geometry and study metadata. What the read
// holds at once (the int16 stack, a resampled grid, one decoded slice) must stay within twice the
// volume budget (`budgetBytes`, 0 for the default: io/VoxelData.h volumeBudgetOrDefault), decided
// from the headers before any pixel is decoded. A regular stack of slices that `reduce` asks to
// reduce is averaged slab by slab while it is decoded, so only the reduced volume is ever held:
// such a series may be far larger than the budget. A stack that must be resampled (tilted or
// uneven slices) and a multi-frame file are decoded whole, and reduced afterwards by the caller.
// Stretches between slices wider than twice the usual slice distance are no data
// (Volume::gaps; io/SliceGeometry.h), or with `fillGaps` interpolated and said so.
Volume readDicomSeries(const std::string& folder, const std::string& selector,
                       const Progress& progress = {}, std::string* choice = nullptr,
                       std::size_t budgetBytes = 0, const ReductionPlan& reduce = {},
                       bool fillGaps = false);

}  // namespace clearview::io
