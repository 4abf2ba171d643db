// The headless GL context and a Renderer made on a worker thread while the caller does other work
// (clearview-render reads the study meanwhile): making the renderer (its passes, LUTs and the
// programs of the default layers, from the program cache or from source) then costs the first
// image nothing. The context is current on the worker until the renderer is made, then on the
// thread that calls renderer(). The GPU's limits are known as soon as the context exists. Told the
// first frame's size and the volume's dims while the volume is still being read, the worker also
// allocates the frame's layer images and the volume's texture meanwhile.
#pragma once

#include <array>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "render/Renderer.h"
#include "render/gl/HeadlessContext.h"

namespace clearview::render {

class RendererStartup {
  public:
    // The first frame's size, when known: the worker allocates its layer images too.
    struct Frame {
        int width = 0, height = 0, layers = 0;
    };
    // Starts the worker at once.
    RendererStartup();
    explicit RendererStartup(const Frame& frame);
    // Waits for the worker; the renderer goes before its context, on the calling thread.
    ~RendererStartup();
    RendererStartup(const RendererStartup&) = delete;
    RendererStartup& operator=(const RendererStartup&) = delete;

    // Renderer::maxVolumeTextureSize() and Renderer::texturesInMainMemory() of the context,
    // waiting for it to exist. Throw what making the context threw (GraphicsError).
    int maxVolumeTextureSize();
    bool texturesInMainMemory();
    // From any thread, once: the volume to come has dims[0] x dims[1] x dims[2] voxels. The worker
    // reserves its texture (Renderer::reserveVolume) once the renderer is made, while the caller
    // goes on reading; a call after renderer() is ignored.
    void reserveVolume(const std::array<int, 3>& dims);
    // Waits for the worker, makes the context current on this thread and returns the renderer.
    // Throws what the worker threw (GraphicsError).
    Renderer& renderer();

    // Wall-clock ms: the worker making the context and then the renderer; the caller waiting in
    // maxVolumeTextureSize() and renderer().
    double contextMs() const { return contextMs_; }
    double rendererMs() const { return rendererMs_; }
    double waitedMs() const { return waitedMs_; }
    // The worker reserving the volume's texture, 0 when nothing was reserved.
    double reserveMs() const { return reserveMs_; }

  private:
    void work();
    void join();

    std::mutex mutex_;
    std::condition_variable changed_;
    bool contextReady_ = false;  // or failed: error_ says
    std::exception_ptr error_;
    int maxVolumeTextureSize_ = 0;
    bool texturesInMainMemory_ = false;
    void waitForContext();
    std::unique_ptr<gl::HeadlessContext> context_;
    std::unique_ptr<Renderer> renderer_;
    bool current_ = false;  // the context current on the caller's thread
    Frame frame_;
    std::optional<std::array<int, 3>> reserve_;  // asked for by reserveVolume()
    bool handedOver_ = false;                    // renderer() called (or the destructor): no more
    double contextMs_ = 0, rendererMs_ = 0, waitedMs_ = 0, reserveMs_ = 0;
    std::thread worker_;
};

}  // namespace clearview::render
