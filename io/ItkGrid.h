// Our Grid from an ITK image's geometry, and the checks every reader makes of it (private to io/:
// the DICOM series reader and the volume-file readers share them).
#pragma once

#include <string>

#include "core/Grid.h"

namespace clearview::io {

// Dimensions, spacing, origin and direction (index -> LPS, as ITK defines them).
template <typename ImagePointer>
Grid gridOf(const ImagePointer& img) {
    Grid g;
    const auto size = img->GetLargestPossibleRegion().GetSize();
    for (int a = 0; a < 3; ++a) {
        g.dims[a] = int(size[a]);
        g.spacing[a] = img->GetSpacing()[a];
        g.origin[a] = img->GetOrigin()[a];
    }
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            g.direction.m[r][c] = img->GetDirection()(r, c);
    return g;
}

// Throws InputError naming `path`: no voxels along an axis, a spacing that is not a positive
// number, an origin that is not finite, an orientation that is no rotation, more than kMaxVoxels.
void validateGrid(const Grid& g, const std::string& path);

}  // namespace clearview::io
