// The benchmark's volumes, made at benchmark time from ../shared/data so that ClearView and the
// VTK peer render exactly the same voxels: a 512^3 CT resampled from the head phantom series, and
// the GE head series as ClearView assembles it.
#pragma once

#include <string>

#include "io/data/Volume.h"

namespace cv::bench {

// The 512x512x28 phantom (0.45 x 0.45 x 5 mm) resampled along z to 512 slices (linear).
Volume makeCube512(const std::string& sharedData);
Volume loadGeHead(const std::string& sharedData);

}  // namespace cv::bench
