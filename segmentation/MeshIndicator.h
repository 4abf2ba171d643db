// A closed triangle mesh as a field, so that a mesh focus is a target of distance importance
// like a segment: its inside voxelised on an axis-aligned LPS grid around it and Gaussian-smoothed
// (seg::smoothedIndicator), whose 0.5 iso-surface lies on the mesh within a voxel.
#pragma once

#include "io/data/Mesh.h"
#include "io/data/Volume.h"

namespace cv::seg {

// The indicator as int16 0..32767 (for 0..1) on a grid of `spacingMm` (cubic voxels, LPS axes)
// over the mesh's bounding box with a margin. Inside: an odd number of crossings along +x (the
// mesh must be closed; an open one gives streaks). The spacing grows where the grid would pass
// 256 voxels a side. Throws InputError for a mesh without triangles.
Volume meshIndicator(const Mesh& mesh, double spacingMm);

}  // namespace cv::seg
