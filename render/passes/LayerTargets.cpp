#include "render/passes/LayerTargets.h"

#include <algorithm>
#include <string>

#include "core/Error.h"

namespace clearview::render {

namespace {

gl::Texture makeArray(GLenum format, int w, int h, int layers) {
    gl::Texture t = gl::createTexture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(t.id(), 1, format, w, h, layers);
    glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return t;
}

}  // namespace

void LayerTargets::allocate(int w, int h, int layerCount) {
    originX = originY = 0;
    imageWidth = w;
    imageHeight = h;
    if (w == width && h == height && layerCount == layers)
        return;
    gl::requireImageSize(w, h);
    const int n = std::max(layerCount, 1);
    position = makeArray(GL_RGBA32F, w, h, n);
    normal = makeArray(GL_RGBA16F, w, h, n);
    curvature = makeArray(GL_R32F, w, h, n);
    proximity = makeArray(GL_R32F, w, h, n);
    shaded = makeArray(GL_RGBA32UI, w, h, n);
    proxy = makeArray(GL_DEPTH_COMPONENT32F, w, h, 2 * n);
    depth = gl::createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(depth.id(), 1, GL_DEPTH_COMPONENT32F, w, h);
    if (glGetError() == GL_OUT_OF_MEMORY) {
        width = height = layers = 0;
        throw GraphicsError("the GPU has not enough memory for " + std::to_string(w) + "x" +
                            std::to_string(h) + " layer images");
    }
    width = w;
    height = h;
    layers = layerCount;
}

}  // namespace clearview::render
