// Analytic phantoms built in the tests: a bone ball inside a soft-tissue ball, stored on a grid
// with a flipped axis, anisotropic spacing and an offset origin, so that orientation mistakes show.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/Volume.h"

namespace clearview::test {

struct BallPhantom {
    Volume volume;
    Vec3 centre;              // LPS mm
    double outerRadius = 15;  // the -500 HU surface
    double innerRadius = 8;   // the 350 HU surface
};

// HU falls linearly over 4 mm across each surface, so the iso-values sit exactly on the spheres:
// air -1000, soft tissue 0, bone 700; -500 HU at r = outer, 350 HU at r = inner.
inline BallPhantom makeBallPhantom() {
    BallPhantom p;
    Grid& g = p.volume.grid;
    g.dims = {48, 40, 44};
    g.spacing = {1.0, 1.2, 0.9};
    g.origin = {24.0, 30.0, 100.0};
    g.direction = Mat3::diagonal({-1, 1, 1});  // i runs towards the patient's right
    p.centre = g.centerLps();
    p.volume.voxels.resize(g.voxelCount());
    auto ramp = [](double x) { return std::clamp(x, 0.0, 1.0); };
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const double r = length(g.indexToLps({double(i), double(j), double(k)}) - p.centre);
                const double hu = -1000 + 1000 * ramp((p.outerRadius + 2 - r) / 4) +
                                  700 * ramp((p.innerRadius + 2 - r) / 4);
                p.volume.voxels[g.linearIndex(i, j, k)] = int16_t(std::lround(hu));
            }
    p.volume.study.modality = "CT";
    return p;
}

}  // namespace clearview::test
