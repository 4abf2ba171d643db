// The headless GL context and a Renderer made on a worker thread while the caller does other work
// (clearview-render reads the study meanwhile): making the renderer (its passes, LUTs and the
// programs of the default layers, from the program cache or from source) then costs the first
// image nothing. The context is current on the worker until the renderer is made, then on the
// thread that calls renderer(). The GPU's limits are known as soon as the context exists.
#pragma once

#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "render/Renderer.h"
#include "render/gl/HeadlessContext.h"

namespace cv::render {

class RendererStartup {
  public:
    // Starts the worker at once.
    RendererStartup();
    // Waits for the worker; the renderer goes before its context, on the calling thread.
    ~RendererStartup();
    RendererStartup(const RendererStartup&) = delete;
    RendererStartup& operator=(const RendererStartup&) = delete;

    // Renderer::maxVolumeTextureSize() and Renderer::texturesInMainMemory() of the context,
    // waiting for it to exist. Throw what making the context threw (GraphicsError).
    int maxVolumeTextureSize();
    bool texturesInMainMemory();
    // Waits for the worker, makes the context current on this thread and returns the renderer.
    // Throws what the worker threw (GraphicsError).
    Renderer& renderer();

    // Wall-clock ms: the worker making the context and then the renderer; the caller waiting in
    // maxVolumeTextureSize() and renderer().
    double contextMs() const { return contextMs_; }
    double rendererMs() const { return rendererMs_; }
    double waitedMs() const { return waitedMs_; }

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
    double contextMs_ = 0, rendererMs_ = 0, waitedMs_ = 0;
    std::thread worker_;
};

}  // namespace cv::render
