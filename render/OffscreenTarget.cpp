#include "render/OffscreenTarget.h"

#include <cmath>
#include <string>

#include "core/Error.h"
#include "render/gl/GlState.h"

namespace clearview::render {

OffscreenTarget::OffscreenTarget(int width, int height) : width_(width), height_(height) {
    gl::requireImageSize(width, height);
    color_ = gl::createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(color_.id(), 1, GL_RGBA8, width, height);
    fbo_ = gl::createFramebuffer();
    glNamedFramebufferTexture(fbo_.id(), GL_COLOR_ATTACHMENT0, color_.id(), 0);
    if (glGetError() == GL_OUT_OF_MEMORY)
        throw GraphicsError("the GPU has not enough memory for a " + std::to_string(width) + "x" +
                            std::to_string(height) + " image");
    if (glCheckNamedFramebufferStatus(fbo_.id(), GL_DRAW_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw GraphicsError("the offscreen framebuffer is incomplete");
}

RgbaImage OffscreenTarget::read() const {
    RgbaImage img;
    img.width = width_;
    img.height = height_;
    std::vector<uint8_t> raw(std::size_t(width_) * height_ * 4);
    const gl::SavedPixelStore savedPixelStore;
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(color_.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(raw.size()), raw.data());
    img.pixels.resize(raw.size());
    const std::size_t row = std::size_t(width_) * 4;
    for (int y = 0; y < height_; ++y) {
        const uint8_t* src = &raw[std::size_t(height_ - 1 - y) * row];
        uint8_t* dst = &img.pixels[std::size_t(y) * row];
        for (int x = 0; x < width_; ++x, src += 4, dst += 4) {
            const int a = src[3];
            for (int c = 0; c < 3; ++c)
                dst[c] = (a == 255 || a == 0)
                             ? src[c]
                             : uint8_t(std::min(255L, std::lround(src[c] * 255.0 / a)));
            dst[3] = uint8_t(a);
        }
    }
    return img;
}

}  // namespace clearview::render
