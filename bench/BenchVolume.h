// The benchmark's volumes, made at benchmark time from ../shared/data so that ClearView and the
// VTK peer render exactly the same voxels: a 512^3 CT resampled from the head phantom series, and
// the GE head series as ClearView assembles it.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/Volume.h"

namespace clearview::bench {

// The 512x512x28 phantom (0.45 x 0.45 x 5 mm) resampled along z to 512 slices (linear).
Volume makeCube512(const std::string& sharedData);
// The phantom resampled along z to `slices` slices over its own range (512 x 512 x slices).
Volume makeTallVolume(const std::string& sharedData, int slices);
Volume loadGeHead(const std::string& sharedData);
// Writes `v` as a raw NRRD in LPS, a volume file the window and the CLI open. Throws
// std::runtime_error naming the file when it cannot be written.
void writeNrrd(const Volume& v, const std::string& path);

// The median of frame times (the upper one of an even count).
inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}
// The nearest-rank percentile (p from 0 to 100) of frame times: the smallest value that p % of
// them do not exceed.
inline double percentile(std::vector<double> v, double p) {
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    const auto rank = std::size_t(std::ceil(p / 100 * double(v.size())));
    return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

}  // namespace clearview::bench
