#include "render/RendererStartup.h"

#include <epoxy/egl.h>

#include <chrono>

#include "core/Error.h"

namespace clearview::render {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Leaves the worker's thread without a current context, so that another thread may take it.
void releaseCurrentContext() {
    if (const EGLDisplay d = eglGetCurrentDisplay(); d != EGL_NO_DISPLAY)
        eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

}  // namespace

RendererStartup::RendererStartup() : RendererStartup(Frame{}) {}

RendererStartup::RendererStartup(const Frame& frame) : frame_(frame), worker_([this] { work(); }) {}

RendererStartup::~RendererStartup() {
    join();
    if (renderer_ && !current_ && context_) {
        try {
            context_->makeCurrent();  // GL objects die with their context current
        } catch (const std::exception&) {
            return;  // leaked rather than deleted without a context
        }
    }
    renderer_.reset();
    context_.reset();
}

void RendererStartup::work() {
    auto t0 = std::chrono::steady_clock::now();
    try {
        auto context = std::make_unique<gl::HeadlessContext>();
        const int size = Renderer::maxVolumeTextureSize();
        const bool mainMemory = Renderer::texturesInMainMemory();
        {
            const std::lock_guard lock(mutex_);
            context_ = std::move(context);
            maxVolumeTextureSize_ = size;
            texturesInMainMemory_ = mainMemory;
            contextReady_ = true;
            contextMs_ = msSince(t0);
        }
        changed_.notify_all();
        t0 = std::chrono::steady_clock::now();
        auto renderer = std::make_unique<Renderer>();
        if (frame_.width > 0 && frame_.height > 0) {
            renderer->setViewport(frame_.width, frame_.height);
            try {
                renderer->prepareLayerImages(frame_.layers);
            } catch (const GraphicsError&) {
                // Too large for this GPU: the first frame says so, as it would have.
            }
        }
        glFinish();
        {
            const std::lock_guard lock(mutex_);
            renderer_ = std::move(renderer);
            rendererMs_ = msSince(t0);
        }
        // Then the volume's texture, when its size comes before the renderer is asked for.
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [this] { return reserve_ || handedOver_; });
        if (reserve_) {
            const std::array<int, 3> dims = *reserve_;
            lock.unlock();
            t0 = std::chrono::steady_clock::now();
            renderer_->reserveVolume(dims);
            glFinish();
            reserveMs_ = msSince(t0);
        }
    } catch (...) {
        const std::lock_guard lock(mutex_);
        error_ = std::current_exception();
        contextReady_ = true;
    }
    releaseCurrentContext();
    changed_.notify_all();
}

void RendererStartup::join() {
    {
        const std::lock_guard lock(mutex_);
        handedOver_ = true;
    }
    changed_.notify_all();
    if (worker_.joinable())
        worker_.join();
}

void RendererStartup::reserveVolume(const std::array<int, 3>& dims) {
    {
        const std::lock_guard lock(mutex_);
        if (handedOver_ || reserve_)
            return;
        reserve_ = dims;
    }
    changed_.notify_all();
}

void RendererStartup::waitForContext() {
    const auto t0 = std::chrono::steady_clock::now();
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [this] { return contextReady_; });
    waitedMs_ += msSince(t0);
    if (!context_ && error_)
        std::rethrow_exception(error_);
}

int RendererStartup::maxVolumeTextureSize() {
    waitForContext();
    const std::lock_guard lock(mutex_);
    return maxVolumeTextureSize_;
}

bool RendererStartup::texturesInMainMemory() {
    waitForContext();
    const std::lock_guard lock(mutex_);
    return texturesInMainMemory_;
}

Renderer& RendererStartup::renderer() {
    if (!current_) {
        const auto t0 = std::chrono::steady_clock::now();
        join();
        waitedMs_ += msSince(t0);
        if (error_)
            std::rethrow_exception(error_);
        if (!context_ || !renderer_)
            throw GraphicsError("the OpenGL renderer could not be started");
        context_->makeCurrent();
        current_ = true;
    }
    return *renderer_;
}

}  // namespace clearview::render
