// The named textures through which the passes talk, one set per layer, all at viewport size:
//   position[i]  RGBA32F  (LPS mm of layer i's hit, ray distance t in mm), 0 on a miss
//   normal[i]    RGBA16F  (outward unit normal in LPS facing the eye, hit flag 1/0)
//   curvature[i] R32F     umbrella curvature of normal[i]
//   proximity[i] R32F     mm from the context hit to the focus surface along -N, -1 where none
#pragma once

#include <array>

#include "render/ViewSettings.h"
#include "render/gl/GlObjects.h"

namespace cv::render {

struct LayerTargets {
    static constexpr int kMax = ViewSettings::kMaxLayers;
    int width = 0, height = 0, layers = 0;
    std::array<gl::Texture, kMax> position, normal, curvature, proximity;

    // (Re)allocates for `layerCount` layers at w x h pixels. Throws GraphicsError.
    void allocate(int w, int h, int layerCount);
};

}  // namespace cv::render
