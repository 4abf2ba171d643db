// A scalar CT (or other) volume in our own terms: int16 voxels (HU for CT) on a Grid in LPS mm,
// with the study metadata the application shows and copies into exports.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/Grid.h"

namespace clearview {

// What a 16-bit voxel holds: whole values from kVoxelMin to kVoxelMax (HU for a CT; the GPU's
// R16_SNORM texel reads kVoxelMax as 1.0). A segment's smoothed indicator stores its 0..1 as
// 0..kIndicatorOne.
inline constexpr int kVoxelMin = std::numeric_limits<int16_t>::min();
inline constexpr int kVoxelMax = std::numeric_limits<int16_t>::max();
inline constexpr double kIndicatorOne = kVoxelMax;

// A finite value as a voxel: clamped to [kVoxelMin, kVoxelMax], then rounded half away from zero,
// as std::lround rounds, bit for bit (c - long(c) is exact), without the library call.
inline int16_t roundedVoxel(double v) {
    const double c = std::clamp(v, double(kVoxelMin), double(kVoxelMax));
    const long whole = long(c);
    const double fraction = c - double(whole);
    return int16_t(whole + long(fraction >= 0.5) - long(fraction <= -0.5));
}

struct StudyInfo {
    std::string modality;  // "CT", "MR", ... ; empty for non-DICOM volumes
    std::string seriesUid, studyUid;
    std::string seriesDescription, studyDescription, studyDate;
    std::optional<int> seriesNumber;     // Series Number, as io::parseSeriesNumber reads it
    std::string patientName, patientId;  // never printed by default (patient data)
    // How the series was acquired, as its first file gives it (empty: the file does not say).
    std::string kernel;           // Convolution Kernel
    std::string kvp;              // KVP
    std::string patientPosition;  // Patient Position ("HFS")
    // Slice Thickness and X-Ray Tube Current over the series' files: each value they hold,
    // ascending (empty: none gives it). Tube current varies where the scanner modulated it.
    std::vector<double> sliceThicknessesMm, tubeCurrentsMa;
    int slices = 0;                  // DICOM files the volume was built from (0 for other files)
    std::string sourcePath;          // the folder or file it was read from
    std::vector<std::string> files;  // DICOM files, sorted along the slice normal
};

// A stretch of a DICOM series along its slice normal that no slice covers, wider than twice the
// series' usual slice distance (io/SliceGeometry.h, surveySlices): no data there, never invented
// (docs/RENDERING.md, "No data"). Positions are mm along the grid's k direction, dot(LPS, n) with
// n the unit third column of Grid::direction, as the notices print them.
struct SliceGap {
    double fromMm = 0, toMm = 0;  // the last slice before the stretch, the first after it
    bool filled = false;          // --fill-gaps: interpolated between the two, and said so
    // The grid planes (k, inclusive) that hold no data: each lies strictly inside the stretch, or
    // (on a reduced grid) averaged a plane that did. Empty (first > last) when filled.
    int firstPlane = 1, lastPlane = 0;
};

// A volume's values against Hounsfield units: for a CT in HU the identity; otherwise the linear
// map its histogram's landmarks give (segmentation/ValueScale.h), and where its skin lies.
struct ValueScale {
    bool hounsfield = true;
    double huAtZero = 0, huPerValue = 1;        // HU = huAtZero + huPerValue * value
    double skinValue = -500;                    // the skin's level in the volume's values
    double airValue = -1000, tissueValue = 40;  // the landmarks found (for the notice)
    double fromHu(double hu) const { return hounsfield ? hu : (hu - huAtZero) / huPerValue; }
    double toHu(double value) const { return hounsfield ? value : huAtZero + huPerValue * value; }
};

struct Volume {
    Grid grid;
    std::vector<int16_t> voxels;  // i fastest, then j, then k
    StudyInfo study;
    std::vector<std::string> warnings;  // notices a user should read (resampling, skipped files)
    // What was reconstructed rather than read, one short line each for the image's header and a
    // Secondary Capture's Derivation Description ("gantry tilt of 18.5 degrees corrected").
    std::vector<std::string> reconstructions;
    std::vector<SliceGap> gaps;  // sorted along the slice normal
    // False where the file gave no orientation (NIfTI qform and sform codes 0, an NRRD without a
    // space, a .vti without Direction) and the axes were assumed to be L, P, S: no orientation
    // letters are drawn then, and the header says "orientation unknown".
    bool orientationKnown = true;
    // Whether the values are Hounsfield units, and if not, where air and soft tissue lie in them
    // (an 8-bit or unrescaled CT-like volume: segmentation/ValueScale.h); they print without "HU"
    // then.
    ValueScale values;

    int16_t at(int i, int j, int k) const { return voxels[grid.linearIndex(i, j, k)]; }

    // A volume of the same study on another grid (reduced, resampled): everything but the grid
    // and the voxels carried over.
    Volume describedLike() const {
        Volume v;
        v.study = study;
        v.warnings = warnings;
        v.reconstructions = reconstructions;
        v.gaps = gaps;
        v.orientationKnown = orientationKnown;
        v.values = values;
        return v;
    }
};

// Whether the volume's values are Hounsfield units, to be printed as "HU": a CT (or a file that
// names no modality) whose values were found to be HU.
inline bool showsHounsfield(const Volume& v) {
    return v.values.hounsfield && (v.study.modality.empty() || v.study.modality == "CT");
}

// Trilinear value at continuous index p (voxel units); false outside the voxel-centre hull. A
// point on the hull's faces is inside, within 1e-3 voxel: DICOM's decimal tags (orientations to
// about 7 digits, positions hundreds of mm from the origin) put a point computed on the first or
// last slice plane up to ~1e-4 voxel off it.
inline bool sampleTrilinear(const Grid& g, const std::vector<int16_t>& v, Vec3 p, double& out) {
    const double eps = 1e-3;
    for (int a = 0; a < 3; ++a)
        if (p[a] < -eps || p[a] > g.dims[a] - 1 + eps)
            return false;
    int i0[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        const double c = std::fmin(std::fmax(p[a], 0.0), g.dims[a] - 1.0);
        i0[a] = std::min(int(c), std::max(g.dims[a] - 2, 0));
        f[a] = c - i0[a];
    }
    auto val = [&](int di, int dj, int dk) {
        const int i = std::min(i0[0] + di, g.dims[0] - 1), j = std::min(i0[1] + dj, g.dims[1] - 1),
                  k = std::min(i0[2] + dk, g.dims[2] - 1);
        return double(v[g.linearIndex(i, j, k)]);
    };
    double r = 0;
    for (int n = 0; n < 8; ++n) {
        const int di = n & 1, dj = (n >> 1) & 1, dk = (n >> 2) & 1;
        const double w = (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]);
        if (w != 0)
            r += w * val(di, dj, dk);
    }
    out = r;
    return true;
}

}  // namespace clearview
