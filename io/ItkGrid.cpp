#include "io/ItkGrid.h"

#include <cmath>

#include "core/Error.h"
#include "io/VolumeReaders.h"

namespace clearview::io {

void validateGrid(const Grid& g, const std::string& path) {
    for (int a = 0; a < 3; ++a) {
        if (g.dims[a] < 1)
            throw InputError(path + ": the image has no voxels along axis " + std::to_string(a));
        if (!(g.spacing[a] > 0) || !std::isfinite(g.spacing[a]))
            throw InputError(path + ": voxel spacing " + std::to_string(g.spacing[a]) +
                             " mm along axis " + std::to_string(a) + " is not a positive number");
        if (!std::isfinite(g.origin[a]))
            throw InputError(path + ": the image origin is not a finite number");
    }
    const double det = determinant(g.direction);
    if (!std::isfinite(det) || std::abs(std::abs(det) - 1) > 1e-3)
        throw InputError(path + ": the image orientation is not a rotation (determinant " +
                         std::to_string(det) + ")");
    if (double(g.dims[0]) * g.dims[1] * g.dims[2] > double(kMaxVoxels))
        throw InputError(path + ": " + std::to_string(g.dims[0]) + "x" + std::to_string(g.dims[1]) +
                         "x" + std::to_string(g.dims[2]) +
                         " voxels is more than this program accepts (" +
                         std::to_string(kMaxVoxels) + ")");
}

}  // namespace clearview::io
