// Where a volume holds no data: the stretches of a DICOM series that no slice covers (Volume::gaps,
// unfilled), as slabs of the patient frame. Every view leaves them out: the renderer draws both
// sides as cut faces, probes answer "no data", the slice views show the stretch as such
// (docs/RENDERING.md, "No data").
#pragma once

#include <vector>

#include "core/Volume.h"

namespace clearview {

// At most this many stretches of no data a volume may have: the renderer compiles each into its
// passes (a series with more is refused, io/SliceGeometry.h).
inline constexpr int kMaxNoDataSlabs = 8;

// No data where fromMm < dot(normal, P) < toMm (P in LPS mm, normal unit): between the grid
// planes on either side of a gap's planes without data, which themselves hold data.
struct NoDataSlab {
    Vec3 normal{0, 0, 1};
    double fromMm = 0, toMm = 0;
};

inline std::vector<NoDataSlab> noDataSlabs(const Volume& volume) {
    std::vector<NoDataSlab> slabs;
    const Grid& g = volume.grid;
    const Vec3 n = normalize(g.direction * Vec3{0, 0, 1});
    auto planeMm = [&](int k) { return dot(g.indexToLps({0, 0, double(k)}), n); };
    for (const SliceGap& gap : volume.gaps)
        if (!gap.filled && gap.firstPlane <= gap.lastPlane) {
            const double a = planeMm(gap.firstPlane - 1), b = planeMm(gap.lastPlane + 1);
            slabs.push_back({n, std::min(a, b), std::max(a, b)});
        }
    return slabs;
}

inline bool inNoData(const std::vector<NoDataSlab>& slabs, Vec3 lps) {
    for (const NoDataSlab& s : slabs) {
        const double z = dot(s.normal, lps);
        if (z > s.fromMm && z < s.toMm)
            return true;
    }
    return false;
}

}  // namespace clearview
