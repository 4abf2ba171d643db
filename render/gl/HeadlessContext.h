// An OpenGL 4.5 core context without any window or display: EGL surfaceless (Mesa llvmpipe where
// there is no GPU), or an EGL device (NVIDIA) when surfaceless is not offered. Made current on
// construction; rendering goes to framebuffer objects.
#pragma once

#include <memory>
#include <string>

namespace clearview::render::gl {

class HeadlessContext {
  public:
    // Throws clearview::GraphicsError when no GL 4.5 core context can be had.
    HeadlessContext();
    ~HeadlessContext();
    HeadlessContext(const HeadlessContext&) = delete;
    HeadlessContext& operator=(const HeadlessContext&) = delete;

    void makeCurrent();
    // "4.5 (Core Profile) Mesa 22.3.6 / llvmpipe (LLVM 15.0.6, 256 bits)"
    std::string description() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace clearview::render::gl
