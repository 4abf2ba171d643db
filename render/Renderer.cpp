#include "render/Renderer.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "io/data/Error.h"
#include "render/Stages.h"
#include "render/gl/GlObjects.h"
#include "render/passes/Passes.h"

namespace cv::render {

namespace {

// Times one pass when enabled: the GPU's own clock (GL_TIME_ELAPSED) and the wall clock between
// two glFinish() fences. The larger is kept: some drivers (llvmpipe) stamp timer queries when
// commands are queued rather than when their rasterisation finishes.
class PassTimer {
public:
    PassTimer(bool enabled, double& resultMs) : enabled_(enabled), result_(resultMs) {
        if (!enabled_) return;
        glFinish();
        query_ = gl::createQuery(GL_TIME_ELAPSED);
        glBeginQuery(GL_TIME_ELAPSED, query_.id());
        start_ = std::chrono::steady_clock::now();
    }
    ~PassTimer() {
        if (!enabled_) return;
        glEndQuery(GL_TIME_ELAPSED);
        glFinish();
        const double wallMs =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
        GLuint64 ns = 0;
        glGetQueryObjectui64v(query_.id(), GL_QUERY_RESULT, &ns);
        result_ = std::max(double(ns) * 1e-6, wallMs);
    }

private:
    bool enabled_;
    double& result_;
    gl::Query query_;
    std::chrono::steady_clock::time_point start_;
};

void requireGl45() {
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 45)
        throw GraphicsError("OpenGL 4.5 is required; this context offers " + std::to_string(major) +
                            "." + std::to_string(minor));
}

}  // namespace

struct Renderer::Impl {
    explicit Impl(const Luts& luts) : composite(luts) {}

    ExtractionPass extraction;
    CurvaturePass curvature;
    ProximityPass proximity;
    CompositePass composite;
    LayerTargets targets;
    std::unique_ptr<VolumeTexture> volume;
    ViewSettings settings = skinBonePreset();
    int width = 800, height = 600;
    unsigned dirty = kStageAll;
    bool timing = false;
    PassCounts counts;
    PassTimings timings;

    bool needsProximity() const {
        return settings.importance == ImportanceMode::Distance && settings.focusLayerIndex() >= 0;
    }

    // Brings the layer textures up to date for the current camera and layers.
    void updateLayers(bool withProximity) {
        if (!volume) throw Error("no volume to render");
        const int layers = int(settings.layers.size());
        targets.allocate(width, height, layers);
        const CameraFrame cam = makeCamera(settings.camera, volume->grid(), width, height);
        if (dirty & kStageExtraction) {
            PassTimer timer(timing, timings.extractionMs);
            extraction.run(*volume, cam, settings, targets);
            ++counts.extraction;
            dirty &= ~kStageExtraction;
        }
        if (dirty & kStageCurvature) {
            PassTimer timer(timing, timings.curvatureMs);
            curvature.run(targets);
            ++counts.curvature;
            dirty &= ~kStageCurvature;
        }
        if (withProximity && (dirty & kStageProximity)) {
            PassTimer timer(timing, timings.proximityMs);
            proximity.run(*volume, settings, targets);
            ++counts.proximity;
            dirty &= ~kStageProximity;
        }
    }

    template <typename T>
    T readTexel(const gl::Texture& tex, GLenum format, int x, int y) {
        T v{};
        glGetTextureSubImage(tex.id(), 0, x, targets.height - 1 - y, 0, 1, 1, 1, format, GL_FLOAT,
                             sizeof v, &v);
        return v;
    }
};

Renderer::Renderer(const Luts& luts) {
    requireGl45();
    impl_ = std::make_unique<Impl>(luts);
}

Renderer::~Renderer() = default;

void Renderer::setVolume(const Volume& volume) {
    impl_->volume = std::make_unique<VolumeTexture>(volume);
    impl_->dirty = kStageAll;
}

bool Renderer::hasVolume() const { return impl_->volume != nullptr; }
const Grid& Renderer::grid() const {
    if (!impl_->volume) throw Error("no volume loaded");
    return impl_->volume->grid();
}

void Renderer::setSettings(const ViewSettings& s) {
    if (int(s.layers.size()) > ViewSettings::kMaxLayers)
        throw UsageError("at most " + std::to_string(ViewSettings::kMaxLayers) +
                         " layers can be shown at once");
    impl_->dirty |= invalidatedStages(impl_->settings, s);
    impl_->settings = s;
}

const ViewSettings& Renderer::settings() const { return impl_->settings; }

void Renderer::setViewport(int width, int height) {
    if (width == impl_->width && height == impl_->height) return;
    impl_->width = width;
    impl_->height = height;
    impl_->dirty = kStageAll;
}

int Renderer::width() const { return impl_->width; }
int Renderer::height() const { return impl_->height; }

void Renderer::render(unsigned framebuffer) {
    gl::SavedFramebufferState saved;
    Impl& d = *impl_;
    if (!d.volume || d.settings.layers.empty()) {
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
        glViewport(0, 0, d.width, d.height);
        const float a = d.settings.transparentBackground ? 0.0f : 1.0f;
        glClearColor(d.settings.background[0] * a, d.settings.background[1] * a,
                     d.settings.background[2] * a, a);
        glClear(GL_COLOR_BUFFER_BIT);
        return;
    }
    d.updateLayers(d.needsProximity());
    PassTimer timer(d.timing, d.timings.compositeMs);
    d.composite.run(camera(), d.settings, d.targets, framebuffer);
    ++d.counts.composite;
    d.dirty &= ~kStageComposite;
}

std::optional<Vec3> Renderer::focusHitAt(int x, int y) {
    Impl& d = *impl_;
    const int focus = d.settings.focusLayerIndex();
    if (!d.volume || focus < 0 || x < 0 || y < 0 || x >= d.width || y >= d.height) return std::nullopt;
    gl::SavedFramebufferState saved;
    d.updateLayers(false);
    struct Texel { float v[4]; };
    const Texel n = d.readTexel<Texel>(d.targets.normal[focus], GL_RGBA, x, y);
    if (n.v[3] < 0.5f) return std::nullopt;
    const Texel p = d.readTexel<Texel>(d.targets.position[focus], GL_RGBA, x, y);
    return Vec3{p.v[0], p.v[1], p.v[2]};
}

PixelProbe Renderer::probe(int x, int y) {
    Impl& d = *impl_;
    PixelProbe out;
    out.layers.resize(d.settings.layers.size());
    if (!d.volume || x < 0 || y < 0 || x >= d.width || y >= d.height) return out;
    gl::SavedFramebufferState saved;
    d.updateLayers(d.settings.focusLayerIndex() >= 0);
    struct Texel { float v[4]; };
    int firstContext = -1, nearestFocus = -1;
    for (std::size_t i = 0; i < d.settings.layers.size(); ++i) {
        const Texel n = d.readTexel<Texel>(d.targets.normal[i], GL_RGBA, x, y);
        if (n.v[3] < 0.5f) continue;
        const Texel p = d.readTexel<Texel>(d.targets.position[i], GL_RGBA, x, y);
        PixelProbe::LayerHit& h = out.layers[i];
        h.hit = true;
        h.lps = {p.v[0], p.v[1], p.v[2]};
        h.normal = {n.v[0], n.v[1], n.v[2]};
        h.t = p.v[3];
        if (d.settings.layers[i].role == LayerRole::Context) {
            if (firstContext < 0) firstContext = int(i);
        } else if (nearestFocus < 0 || h.t < out.layers[std::size_t(nearestFocus)].t) {
            nearestFocus = int(i);
        }
    }
    if (firstContext >= 0 && d.settings.focusLayerIndex() >= 0) {
        const float dn = d.readTexel<float>(d.targets.proximity[firstContext], GL_RED, x, y);
        if (dn >= 0) out.normalDistanceMm = dn;
        if (nearestFocus >= 0)
            out.viewDistanceMm = std::abs(out.layers[std::size_t(nearestFocus)].t -
                                          out.layers[std::size_t(firstContext)].t);
    }
    return out;
}

CameraFrame Renderer::camera() const {
    if (!impl_->volume) return {};
    return makeCamera(impl_->settings.camera, impl_->volume->grid(), impl_->width, impl_->height);
}

const PassCounts& Renderer::passCounts() const { return impl_->counts; }
void Renderer::setTimingEnabled(bool on) { impl_->timing = on; }
PassTimings Renderer::lastTimings() const { return impl_->timings; }

}  // namespace cv::render
