// The skin and bone lookup tables of SPEC.md section 3, shipped as 256x1 PNG images in resources/
// and embedded in the binary at build time.
#pragma once

#include "render/reference/Shading.h"

namespace cv::render {

struct Luts {
    reference::Lut skin;
    reference::Lut bone;
};

// Decodes the embedded resources/luts/{skin,bone}.png. Throws cv::Error if they are malformed.
const Luts& defaultLuts();

}  // namespace cv::render
