// Assembling a volume from DICOM slices as the scanner placed them: slices sorted along their
// normal, and, where the slices do not form a regular grid (uneven distances, missing slices,
// gantry tilt), resampling onto one that does, so that every voxel sits at the LPS point the
// slices' tags give. Pure geometry on our own types; io/VolumeReaders.cpp feeds it.
#pragma once

#include <string>
#include <vector>

#include "core/Volume.h"

namespace clearview::io {

struct SlicePlacement {
    Vec3 position;      // ImagePositionPatient: LPS mm of pixel (0, 0)'s centre
    Vec3 rowDirection;  // ImageOrientationPatient[0..2]: along a row (increasing column index)
    Vec3 colDirection;  // ImageOrientationPatient[3..5]: down a column (increasing row index)
    double columnSpacing = 1, rowSpacing = 1;  // mm between columns, between rows
};

// Whether slices (sorted along the normal) need resampling, and the notices that say why.
struct SliceSurvey {
    bool regular = true;
    double tiltDegrees = 0;
    double finestDistance = 0, coarsestDistance = 0, medianDistance = 0;
    // The distance a resampled grid aims at: the finest slice distance, but no finer than a quarter
    // of the median (two slices 0.01 mm apart must not turn a CT into 30000 planes).
    double gridDistance = 0;
    // Stretches between two slices wider than kNoDataFactor times the median distance: no data
    // (or, with fillGaps, interpolated and said so).
    std::vector<SliceGap> gaps;
    std::vector<std::string> notices;
    std::vector<std::string> reconstructions;  // short lines for the header (Volume's)
};

// A stretch between two slices holds no data where it is wider than twice the series' usual
// (median) slice distance.
constexpr double kNoDataFactor = 2.0;

// Sorts slice indices by position along the common normal (row x col). Throws InputError naming
// the folder (and, when `names` are given, the slice's file) if a placement is not valid (numbers,
// orientation two perpendicular unit vectors, positive spacing) or orientations or pixel spacings
// differ between slices.
std::vector<std::size_t> sortSlices(const std::vector<SlicePlacement>& slices,
                                    const std::string& what,
                                    const std::vector<std::string>& names = {});

// The one validator of a DICOM series' geometry, run on the tags before any pixel is decoded:
// sortSlices, then the positions: slices at one place (copies) are left out with a notice, but all
// slices at one position, or two stacks at the same places, are refused; every slice must lie on
// one line through the others' positions (straight along the normal, or tilted by the gantry),
// within a pixel (at least 0.5 mm): a slice moved sideways, or the slices of two scans sharing one
// series UID, are refused with the file named and the reason, never stacked.
struct SeriesLayout {
    std::vector<std::size_t> order;  // the slices to stack, sorted along the normal
    std::vector<std::string> notices;
};
SeriesLayout layoutSeries(const std::vector<SlicePlacement>& slices,
                          const std::vector<std::string>& names, const std::string& what);

// With fillGaps, stretches of no data are interpolated instead (and said so).
SliceSurvey surveySlices(const std::vector<SlicePlacement>& sorted, bool fillGaps = false);

// The regular grid the slices (sorted along the normal) are resampled onto: along the slice normal
// at (at most) the survey's grid distance, covering every slice's extent. Decided before anything
// is allocated: throws InputError when it would hold more than kMaxResampleGrowth times the slices'
// voxels, or more than `maxVoxels`.
constexpr double kMaxResampleGrowth = 16;
Grid resampledGrid(const std::vector<SlicePlacement>& sorted, int columns, int rows,
                   std::size_t maxVoxels = std::size_t(1) << 31);

// The slices' pixels (stack: slice k's rows x columns, column index fastest) resampled onto
// resampledGrid(): linear between slices, bilinear within a slice; `outside` where no slice
// reaches, and on the planes strictly inside an unfilled one of `gaps` (surveySlices'), whose
// plane ranges the result's gaps give.
Volume resampleSlices(const std::vector<SlicePlacement>& sorted, const std::vector<int16_t>& stack,
                      int columns, int rows, int16_t outside = -1024,
                      std::size_t maxVoxels = std::size_t(1) << 31,
                      const std::vector<SliceGap>& gaps = {});

}  // namespace clearview::io
