#include "render/passes/LayerTargets.h"

#include <string>

#include "io/data/Error.h"

namespace cv::render {

namespace {

gl::Texture makeTarget(GLenum format, int w, int h) {
    gl::Texture t = gl::createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(t.id(), 1, format, w, h);
    glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return t;
}

}  // namespace

void LayerTargets::allocate(int w, int h, int layerCount) {
    if (w == width && h == height && layerCount == layers) return;
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
    if (w < 1 || h < 1 || w > maxSize || h > maxSize)
        throw GraphicsError("image size " + std::to_string(w) + "x" + std::to_string(h) +
                            " is outside this GPU's limit of " + std::to_string(maxSize) + " pixels a side");
    while (glGetError() != GL_NO_ERROR) {
    }
    for (int i = 0; i < kMax; ++i) {
        const bool used = i < layerCount;
        position[i] = used ? makeTarget(GL_RGBA32F, w, h) : gl::Texture();
        normal[i] = used ? makeTarget(GL_RGBA16F, w, h) : gl::Texture();
        curvature[i] = used ? makeTarget(GL_R32F, w, h) : gl::Texture();
        proximity[i] = used ? makeTarget(GL_R32F, w, h) : gl::Texture();
    }
    if (glGetError() == GL_OUT_OF_MEMORY) {
        width = height = layers = 0;
        throw GraphicsError("the GPU has not enough memory for " + std::to_string(w) + "x" +
                            std::to_string(h) + " layer images");
    }
    width = w;
    height = h;
    layers = layerCount;
}

}  // namespace cv::render
