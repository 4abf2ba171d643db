// The patient's body found in a CT, so that what is not connected to it (the table, a head holder,
// cables, blankets) can be removed before rendering. Pure algorithm on our Volume: no I/O, no GL.
//
// The rule (chosen by measurement on the 3 mm abdomen and the tilted GE head of the shared data and
// on phantoms, tests/unit/BodyMaskTest.cpp, tests/data/BodyMaskDataTest.cpp):
//  1. Tissue is every voxel at or above thresholdHu (-500 HU: skin, fat, muscle, bone; not air,
//     lung, foam mattresses).
//  2. In each slice (the grid axis closest to the patient's head-feet axis), tissue is eroded by a
//     disc of openingRadiusMm: bridges thinner than twice that (a narrow pad, a strut, a cable
//     lying on the skin) fall apart there.
//  3. The eroded tissue's 3-D components (6-connected) are the candidates. The largest is the body,
//     and so is every other one that is thick somewhere (a separate leg or arm): in some slice a
//     pixel whose nearest air along the slice's rows and columns, both ways, is at least
//     bodyThicknessMm away, in a component of at least the voxels of a disc of that radius. A
//     table shell, a head holder, a cable or a blanket never is.
//  4. The kept components are dilated back by the same disc, within tissue (completing the
//     opening: what the erosion took from the body's surface returns).
//  5. What the opening alone detached (tissue outside the body that touches it) returns where it
//     is small, under keepDetachedCm3 (the rim of an ear, a skin fold, a thin bone, a cable on the
//     skin); a large piece (the table behind a pad, a head holder's wall against the ears) stays
//     out, whole. Tissue that does not touch the body is never body.
//  6. In each slice, the holes of the body are filled: the lungs, the airways and bowel gas are
//     inside the body (only air connected to the slice's edge is outside).
//  7. A margin of marginVoxels around the body (a cube, in 3-D) keeps its air values so that the
//     skin's partial-volume voxels, and so its iso-surface and normals, stay as they were.
// Removal sets every voxel outside the body and its margin, and every tissue voxel outside the
// body, to the volume's air value (airValue()). Linear time in the voxels; the per-slice steps
// run on all cores; one byte of memory per voxel.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/Volume.h"

namespace clearview::seg {

struct BodyMaskOptions {
    double thresholdHu = -500;
    double openingRadiusMm = 2.5;
    double bodyThicknessMm = 15;
    double keepDetachedCm3 = 5;
    double keepContactFraction = 0.05;
    int marginVoxels = 2;
    int threads = 0;  // 0: as many as the machine has
};

enum BodyLabel : std::uint8_t { kOutsideBody = 0, kBody = 1, kBodyMargin = 2 };

struct BodyMask {
    std::vector<std::uint8_t> labels;  // per voxel of the volume's grid: a BodyLabel
    int sliceAxis = 2;                 // the grid axis the per-slice steps work across
    std::size_t tissueVoxels = 0;      // voxels at or above the threshold
    std::size_t tissueOutside = 0;     // of those, not in the body: what removal takes
    std::size_t bodyVoxels = 0;        // kBody voxels (holes included)
    int candidates = 0;                // components of the eroded tissue
    int keptCandidates = 0;            // of those, the body's
    int returnedParts = 0;             // small parts the opening detached, put back
};

// The body of `ct` by the rule above. A volume without tissue gives an empty body.
BodyMask findBody(const Volume& ct, const BodyMaskOptions& options = {});

// The value removed voxels get: -1024 HU (air), or the volume's minimum where that is higher.
std::int16_t airValue(const Volume& ct);

struct BodyRemoval {
    std::size_t tissueVoxels = 0;   // voxels at or above the threshold before removal
    std::size_t removedTissue = 0;  // of those, set to air
    std::size_t changedVoxels = 0;  // every voxel whose value changed (tissue and air outside)
    double removedFraction = 0;     // removedTissue / tissueVoxels (0 without tissue)
    double thresholdHu = -500;
    std::int16_t air = -1024;
    double seconds = 0;          // wall time of finding and removing
    std::string notice;          // what the user reads, e.g. "removed 3.2 % of ..."
    std::string reconstruction;  // the line for the image's header: "table removed (3.2 % ...)"
};

// Removes what is not connected to the body from `ct` (in memory), returning what was removed.
BodyRemoval removeOutsideBody(Volume& ct, const BodyMaskOptions& options = {});

}  // namespace clearview::seg
