// The benchmark's volumes, made at benchmark time from ../shared/data so that ClearView and the
// VTK peer render exactly the same voxels: a 512^3 CT resampled from the head phantom series, and
// the GE head series as ClearView assembles it.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "core/Volume.h"

namespace clearview::bench {

// The 512x512x28 phantom (0.45 x 0.45 x 5 mm) resampled along z to 512 slices (linear).
Volume makeCube512(const std::string& sharedData);
// The phantom resampled along z to `slices` slices over its own range (512 x 512 x slices).
Volume makeTallVolume(const std::string& sharedData, int slices);
Volume loadGeHead(const std::string& sharedData);

// The median of frame times (the upper one of an even count).
inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace clearview::bench
