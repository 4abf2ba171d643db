// An RGBA8 framebuffer object for headless rendering, and its read-back as a top-down image.
#pragma once

#include "render/PngImage.h"
#include "render/gl/GlObjects.h"

namespace clearview::render {

class OffscreenTarget {
  public:
    // Throws GraphicsError if the size exceeds the GPU's limits or memory.
    OffscreenTarget(int width, int height);
    GLuint framebuffer() const { return fbo_.id(); }
    // The image, top row first; premultiplied colour is converted to straight alpha.
    RgbaImage read() const;

  private:
    int width_, height_;
    gl::Texture color_;
    gl::Framebuffer fbo_;
};

}  // namespace clearview::render
