// The named textures through which the passes talk: 2D array textures at viewport size with one
// array layer per settings layer.
//   position   RGBA32F  (LPS mm of the layer's hit, t = mm from the eye), t = -1 on a miss
//   normal     RGBA16F  (outward unit normal in LPS facing the eye, 1) for surfaces and meshes;
//                       a volume layer's accumulated premultiplied RGBA
//   curvature  R32F     umbrella curvature of `normal` (a volume layer's colour high-pass)
//   proximity  R32F     mm from a context hit to the focus surface along -N, -1 where none
//   shaded     RGBA32UI what compositing reads, one texel per layer (shaders/shade.frag): t, the
//                       shaded colour as two half pairs, the importance I
//   proxy      DEPTH32F two array layers per settings layer, a surface layer's occupancy proxy
//                       (Passes.h, ProxyPass): the depth of the nearest entry into its occupied
//                       coarse cells (2i) and of the farthest exit (2i + 1)
//   depth      a depth buffer for rasterised mesh layers
#pragma once

#include "render/gl/GlObjects.h"

namespace clearview::render {

struct LayerTargets {
    int width = 0, height = 0, layers = 0;
    // The whole image these targets are part of, and where they lie in it (GL pixels from its
    // bottom-left): all of it, or a region (Renderer::renderRegion). Rays and screen-space scales
    // (curvature neighbours, the border ring) go by the whole image.
    int originX = 0, originY = 0, imageWidth = 0, imageHeight = 0;
    gl::Texture position, normal, curvature, proximity, shaded, proxy, depth;

    // (Re)allocates for `layerCount` layers at w x h pixels, the whole image (a region's caller
    // sets the origin and image size after). Throws GraphicsError.
    void allocate(int w, int h, int layerCount);
};

}  // namespace clearview::render
