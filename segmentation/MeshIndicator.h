// A triangle mesh as a field, so that a mesh focus is a target of distance importance like a
// segment: voxelised on an axis-aligned LPS grid around it and Gaussian-smoothed
// (seg::smoothedIndicator), whose 0.5 iso-surface lies on the mesh within a voxel.
#pragma once

#include "core/Mesh.h"
#include "core/Volume.h"

namespace clearview::seg {

// The indicator as int16 0..32767 (for 0..1) on a grid of `spacingMm` (cubic voxels, LPS axes)
// over the mesh's bounding box with a margin. A closed mesh (isClosed) is filled: inside, an
// odd number of crossings along +x, then smoothed. An open one has no inside: a tent of one voxel
// about its triangles, whose 0.5 level wraps the surface half a voxel off it on both sides. The
// spacing grows where the grid would pass 256 voxels a side. Throws InputError for a mesh without
// triangles.
Volume meshIndicator(const Mesh& mesh, double spacingMm);

}  // namespace clearview::seg
