#include "render/Renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <future>
#include <map>
#include <string>
#include <vector>

#include "core/Error.h"
#include "render/OffscreenTarget.h"
#include "render/ScreenScale.h"
#include "render/Stages.h"
#include "render/gl/GlObjects.h"
#include "render/gl/GlState.h"
#include "render/gl/ShaderConstants.h"
#include "render/passes/Passes.h"

namespace clearview::render {

namespace {

// Times one pass when enabled: the GPU's own clock (GL_TIME_ELAPSED) and the wall clock between
// two glFinish() fences. The larger is kept: some drivers (llvmpipe) stamp timer queries when
// commands are queued rather than when their rasterisation finishes.
class PassTimer {
  public:
    PassTimer(bool enabled, double& resultMs) : enabled_(enabled), result_(resultMs) {
        if (!enabled_)
            return;
        glFinish();
        query_ = gl::createQuery(GL_TIME_ELAPSED);
        glBeginQuery(GL_TIME_ELAPSED, query_.id());
        start_ = std::chrono::steady_clock::now();
    }
    ~PassTimer() {
        if (!enabled_)
            return;
        glEndQuery(GL_TIME_ELAPSED);
        glFinish();
        const double wallMs =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
                .count();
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

// A rectangle of pixels in GL's convention (origin bottom-left), half-open.
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    PixelRect united(const PixelRect& o) const {
        return {std::min(x0, o.x0), std::min(y0, o.y0), std::max(x1, o.x1), std::max(y1, o.y1)};
    }
};

// The pixels where the hotspot (focus point c, radius r mm) can change the composite: the
// projection of the cube about its sphere, two pixels wider. Outside it every context hit lies
// beyond the sphere (alpha 1, no border), whatever c. Empty optional: the eye is at or inside
// the cube, so possibly every pixel.
std::optional<PixelRect> hotspotFootprint(const CameraFrame& cam, Vec3 c, double r, int w, int h) {
    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
    const int margin = 2 + int(std::ceil(0.5 * borderWidthPx(h)));  // the ring straddles the edge
    for (int corner = 0; corner < 8; ++corner) {
        const Vec3 p = c + cam.right * ((corner & 1) ? r : -r) + cam.up * ((corner & 2) ? r : -r) +
                       cam.forward * ((corner & 4) ? r : -r);
        if (dot(p - cam.eye, cam.forward) < 1.0)
            return std::nullopt;
        const auto px = cam.project(p, w, h);
        if (!px)
            return std::nullopt;
        x0 = std::min(x0, (*px)[0]);
        x1 = std::max(x1, (*px)[0]);
        y0 = std::min(y0, (*px)[1]);
        y1 = std::max(y1, (*px)[1]);
    }
    // Top-left pixel coordinates to GL rows, clamped to the image.
    auto clampTo = [](double v, int hi) { return int(std::clamp(v, 0.0, double(hi))); };
    return PixelRect{clampTo(std::floor(x0) - margin, w), clampTo(std::floor(h - y1) - margin, h),
                     clampTo(std::ceil(x1) + margin, w), clampTo(std::ceil(h - y0) + margin, h)};
}

// The same for the lens, the tube of radius r about the view ray through c: it projects to a
// disc about c's pixel, widest at the nearest depth where it meets the volume (`nearMm`, the
// eye's distance to the volume's bounding sphere). Empty: possibly every pixel.
std::optional<PixelRect> lensFootprint(const CameraFrame& cam, Vec3 c, double r, double nearMm,
                                       int w, int h) {
    const auto centre = cam.project(c, w, h);
    if (!centre || nearMm <= r)
        return std::nullopt;
    const double halfAngle = std::asin(r / nearMm);
    const double radiusPx = std::tan(halfAngle) / cam.tanHalfY * 0.5 * h;
    const int margin = 2 + int(std::ceil(0.5 * borderWidthPx(h)));
    auto clampTo = [](double v, int hi) { return int(std::clamp(v, 0.0, double(hi))); };
    const double x = (*centre)[0], y = h - (*centre)[1];
    return PixelRect{clampTo(std::floor(x - radiusPx) - margin, w),
                     clampTo(std::floor(y - radiusPx) - margin, h),
                     clampTo(std::ceil(x + radiusPx) + margin, w),
                     clampTo(std::ceil(y + radiusPx) + margin, h)};
}

// True when b differs from a only in where the hotspot is or how large.
bool onlyHotspotMoved(const ViewSettings& a, const ViewSettings& b) {
    ViewSettings moved = b;
    moved.focusPoint = a.focusPoint;
    moved.radiusMm = a.radiusMm;
    return invalidatedStages(a, moved) == kStageNone;
}

void requireGl45() {
    GLint major = 0, minor = 0, units = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 45)
        throw GraphicsError("OpenGL 4.5 is required; this context offers " + std::to_string(major) +
                            "." + std::to_string(minor));
    // Ten fields with their brick grids plus the pass inputs, in one fragment stage.
    glGetIntegerv(GL_MAX_TEXTURE_IMAGE_UNITS, &units);
    if (units < gl::kTextureUnitCount)
        throw GraphicsError("this GPU samples " + std::to_string(units) +
                            " textures per shader; ClearView needs " +
                            std::to_string(gl::kTextureUnitCount));
}

}  // namespace

struct Renderer::Impl {
    explicit Impl(const Luts& luts) : shade(luts) {}

    ProxyPass proxies;
    ExtractionPass extraction;
    NormalsPass normals;
    MeshPass mesh;
    CurvaturePass curvature;
    ProximityPass proximity;
    ShadePass shade;
    CompositePass composite;
    LayerTargets targets;
    std::unique_ptr<VolumeTexture> volume;
    std::unique_ptr<VolumeTexture> smoothCt;  // thick slices: the CT prefiltered (4.2)
    ValueScale values;                        // the CT's values against HU (10.4)
    gl::Texture reserved;  // reserveVolume(): the next volume's storage, made in advance
    std::array<int, 3> reservedDims{};
    std::map<DataKey, std::unique_ptr<VolumeTexture>> fields;
    std::map<DataKey, std::unique_ptr<MeshBuffers>> meshes;
    std::map<std::string, TransferFunction> transfers;  // by Layer::transferFunction
    ViewSettings settings;  // no layer: nothing drawn until the application sets its view
    LayerPlan plan = planLayers(settings);
    int width = 800, height = 600;
    unsigned dirty = kStageAll;
    bool timing = false;
    bool proxiesEnabled = true;
    PassCounts counts;
    PassTimings timings;
    SetupTimings setup;
    void countSetup(const VolumeTexture& t) {
        setup.uploadMs += t.uploadMs();
        setup.brickMaximaMs += t.brickMaximaMs();
    }
    // The composited frame, kept: a hotspot move re-composites only the pixels it can change
    // (hotspotFootprint) and the whole frame is copied out. fullComposite: it must be redone.
    std::unique_ptr<OffscreenTarget> frame;
    int frameWidth = 0, frameHeight = 0;
    bool fullComposite = true;
    std::optional<PixelRect>
        hotspotRegion;  // what the hotspot changes since the last composite need
    // While renderRegion runs: x, y (GL: from the bottom-left), w, h of the part of the
    // width x height image the targets hold.
    std::optional<std::array<int, 4>> region;

    std::vector<NoDataSlab> noData;  // the volume's (core/NoData.h)

    LayerPlan planFor(const ViewSettings& s) const {
        LayerPlan plan = planLayers(
            s, [this](const DataKey& key) { return fields.count(key) > 0; },
            [this](const std::string& name) -> const TransferFunction* {
                const auto it = transfers.find(name);
                return it == transfers.end() ? nullptr : &it->second;
            });
        plan.noData = noData;
        return plan;
    }

    std::optional<PixelRect> footprint(const ViewSettings& s) const {
        const CameraFrame cam = makeCamera(s.camera, volume->grid(), width, height);
        const double r = std::max(s.radiusMm, 1e-3);
        if (s.hotspotShape == HotspotShape::Lens) {
            const Grid& g = volume->grid();
            const auto corners = g.cornersLps();
            Vec3 centre{};
            for (const Vec3& p : corners)
                centre = centre + p * (1.0 / double(corners.size()));
            double radius = 0;
            for (const Vec3& p : corners)
                radius = std::max(radius, length(p - centre));
            return lensFootprint(cam, s.focusPoint, r, length(centre - cam.eye) - radius, width,
                                 height);
        }
        return hotspotFootprint(cam, s.focusPoint, r, width, height);
    }

    bool needsProximity() const {
        return settings.importance == ImportanceMode::Distance && plan.focusSurface >= 0;
    }

    FieldSlots fieldSlots() const {
        FieldSlots slots;
        for (const DataKey& key : plan.fieldKeys)
            slots.push_back(key.kind == DataKey::Kind::Ct ? volume.get() : fields.at(key).get());
        return slots;
    }

    // Brings the layer textures up to date for the current camera and layers; the shaded layers
    // (what compositing reads) too when `withShading`.
    void updateLayers(bool withProximity, bool withShading) {
        if (!volume)
            throw Error("no volume to render");
        if (region) {  // renderRegion: that part of the whole image, as the whole image has it
            targets.allocate((*region)[2], (*region)[3], int(settings.layers.size()));
            targets.originX = (*region)[0];
            targets.originY = (*region)[1];
            targets.imageWidth = width;
            targets.imageHeight = height;
        } else {
            targets.allocate(width, height, int(settings.layers.size()));
        }
        const CameraFrame cam = makeCamera(settings.camera, volume->grid(), width, height);
        const FieldSlots slots = fieldSlots();
        if (dirty & kStageExtraction) {
            PassTimer timer(timing, timings.extractionMs);
            newLayerImages();
            std::optional<ProxyPass::Depths> depths;
            if (proxiesEnabled && ProxyPass::applies(slots, cam, settings, plan)) {
                depths = proxies.run(slots, cam, plan, targets);
                ++counts.proxy;
            }
            extraction.run(slots, cam, settings, plan, targets, depths);
            normals.run(slots, smoothCt.get(), cam, settings, plan, targets);
            mesh.run(meshes, cam, settings, plan, targets);
            ++counts.extraction;
            ++counts.normals;
            ++counts.mesh;
            dirty &= ~kStageExtraction;
            fullComposite = true;
        }
        if (dirty & kStageCurvature) {
            PassTimer timer(timing, timings.curvatureMs);
            curvature.run(plan, targets);
            ++counts.curvature;
            dirty &= ~kStageCurvature;
        }
        if (withProximity && (dirty & kStageProximity)) {
            PassTimer timer(timing, timings.proximityMs);
            newLayerImages();
            proximity.run(slots, cam, settings, plan, targets);
            ++counts.proximity;
            dirty &= ~kStageProximity;
            dirty |= kStageShade;
        }
        if (withShading && (dirty & kStageShade)) {
            PassTimer timer(timing, timings.shadingMs);
            shade.run(slots, cam, settings, plan, targets);
            ++counts.shading;
            dirty &= ~kStageShade;
            fullComposite = true;
        }
    }

    // One texel of layer `layer` of an array target, (x, y) with origin top-left. Each read is
    // a round trip through the driver (about a millisecond on llvmpipe), so after
    // kTexelReadsBeforeCopy reads of the same layer images (a distance scale measured over 432
    // pixels, a cursor moving over a still view) the whole target is read once and the rest are
    // served from that copy until the images change.
    template <int N>
    std::array<float, N> readTexel(const gl::Texture& tex, int layer, int x, int y) {
        std::array<float, N> v{};
        const int row = targets.height - 1 - y;
        CpuCopy& copy = copies[tex.id()];
        if (copy.generation != layerGeneration) {
            copy.generation = layerGeneration;
            copy.reads = 0;
            copy.texels.clear();
        }
        const std::size_t floats = std::size_t(targets.width) * std::size_t(targets.height) *
                                   std::size_t(std::max(targets.layers, 1)) * N;
        if (copy.texels.empty() && ++copy.reads > kTexelReadsBeforeCopy &&
            floats * sizeof(float) <= kMaxCopyBytes) {
            copy.texels.resize(floats);
            glGetTextureImage(tex.id(), 0, N == 4 ? GL_RGBA : GL_RED, GL_FLOAT,
                              GLsizei(copy.texels.size() * sizeof(float)), copy.texels.data());
        }
        if (!copy.texels.empty()) {
            const std::size_t at =
                ((std::size_t(layer) * std::size_t(targets.height) + std::size_t(row)) *
                     std::size_t(targets.width) +
                 std::size_t(x)) *
                N;
            std::copy_n(&copy.texels[at], N, v.begin());
            return v;
        }
        glGetTextureSubImage(tex.id(), 0, x, row, layer, 1, 1, 1, N == 4 ? GL_RGBA : GL_RED,
                             GL_FLOAT, sizeof v, v.data());
        return v;
    }
    // The proximity of one pixel of layer `layer`: read from the whole image's pass when that is
    // current, else made by the pass over this pixel alone. A cursor over a view whose picture
    // needs no proximity (curvature importance) so waits for one pixel, not for the whole view's
    // pass (seconds at 1400x900 on llvmpipe); the whole pass stays due for a frame that needs it.
    float proximityAt(int layer, int x, int y) {
        if (!(dirty & kStageProximity))
            return readTexel<1>(targets.proximity, layer, x, y)[0];
        const int row = targets.height - 1 - y;
        proximity.run(fieldSlots(), makeCamera(settings.camera, volume->grid(), width, height),
                      settings, plan, targets, std::array<int, 4>{x, row, 1, 1});
        ++counts.proximityPixels;
        copies.erase(targets.proximity.id());  // any copy is of images before this pixel
        float v = 0;
        glGetTextureSubImage(targets.proximity.id(), 0, x, row, layer, 1, 1, 1, GL_RED, GL_FLOAT,
                             sizeof v, &v);
        return v;
    }
    static constexpr int kTexelReadsBeforeCopy = 16;
    static constexpr std::size_t kMaxCopyBytes = std::size_t{64} << 20;  // else texel by texel
    struct CpuCopy {
        std::uint64_t generation = ~std::uint64_t{0};
        int reads = 0;
        std::vector<float> texels;
    };
    std::map<GLuint, CpuCopy> copies;   // by texture name
    std::uint64_t layerGeneration = 0;  // bumped whenever a pass rewrites the layer images
    void newLayerImages() {
        ++layerGeneration;
        copies.clear();
    }
};

Renderer::Renderer(const Luts& luts) {
    requireGl45();
    impl_ = std::make_unique<Impl>(luts);
    // The programs of the default layers, built now: a shader that does not build shows at once.
    Impl& d = *impl_;
    for (FullscreenPass* pass : std::initializer_list<FullscreenPass*>{
             &d.extraction, &d.normals, &d.curvature, &d.proximity, &d.shade, &d.composite})
        pass->prepare(d.settings, d.plan);
}

Renderer::~Renderer() = default;

void Renderer::setVolume(const Volume& volume) {
    std::vector<NoDataSlab> noData = noDataSlabs(volume);
    if (int(noData.size()) > kMaxNoDataSlabs)
        throw UsageError("the volume has " + std::to_string(noData.size()) +
                         " stretches of no data; the renderer shows at most " +
                         std::to_string(kMaxNoDataSlabs));
    impl_->smoothCt.reset();
    // Thick slices: the prefiltered copy is made on other threads while this one uploads the CT.
    std::future<Volume> smooth;
    if (volume.grid.hasThickSlices())
        smooth = std::async(std::launch::async, [&volume] { return smoothingPrefilter(volume); });
    gl::Texture storage = std::move(impl_->reserved);
    if (impl_->reservedDims != volume.grid.dims)
        storage.reset();  // before the new texture is made: never both in memory
    impl_->volume =
        std::make_unique<VolumeTexture>(volume, gl::kSnorm16Max, false, std::move(storage));
    impl_->countSetup(*impl_->volume);
    impl_->values = volume.values;
    if (smooth.valid()) {
        impl_->smoothCt = std::make_unique<VolumeTexture>(smooth.get(), gl::kSnorm16Max, false);
        impl_->countSetup(*impl_->smoothCt);
    }
    impl_->fields.clear();
    impl_->meshes.clear();
    impl_->noData = std::move(noData);
    impl_->plan.noData = impl_->noData;
    impl_->dirty = kStageAll;
}

void Renderer::reserveVolume(const std::array<int, 3>& dims) {
    impl_->reserved = VolumeTexture::makeStorage(dims);
    impl_->reservedDims = dims;
}

void Renderer::prepareLayerImages(int layerCount) {
    impl_->targets.allocate(impl_->width, impl_->height, layerCount);
}

void Renderer::setField(const DataKey& key, const Volume& indicator) {
    impl_->fields[key] = std::make_unique<VolumeTexture>(indicator, 1.0, true);
    impl_->countSetup(*impl_->fields[key]);
    impl_->dirty = kStageAll;
    // A mesh focus's field arriving after its layer: the plan gives it a slot now.
    impl_->plan = impl_->planFor(impl_->settings);
}

bool Renderer::hasField(const DataKey& key) const {
    return impl_->fields.count(key) > 0;
}

void Renderer::setMesh(const DataKey& key, const Mesh& mesh) {
    impl_->meshes[key] = std::make_unique<MeshBuffers>(mesh);
    impl_->dirty = kStageAll;
}

bool Renderer::hasMesh(const DataKey& key) const {
    return impl_->meshes.count(key) > 0;
}

void Renderer::setTransferFunction(const std::string& name, const TransferFunction& tf) {
    const auto it = impl_->transfers.find(name);
    if (it != impl_->transfers.end() && it->second == tf)
        return;
    impl_->transfers[name] = tf;
    // The settings' volume layers sample the table: their rows are uploaded at extraction.
    impl_->dirty = kStageAll;
    impl_->fullComposite = true;
    impl_->plan = impl_->planFor(impl_->settings);
}

bool Renderer::hasTransferFunction(const std::string& name) const {
    return impl_->transfers.count(name) > 0;
}

int Renderer::maxVolumeTextureSize() {
    GLint size = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &size);
    return int(size);
}

bool Renderer::texturesInMainMemory() {
    const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const std::string renderer = name ? name : "";
    for (const char* software : {"llvmpipe", "softpipe", "swrast", "SWR"})
        if (renderer.find(software) != std::string::npos)
            return true;
    return false;
}

bool Renderer::hasVolume() const {
    return impl_->volume != nullptr;
}
const Grid& Renderer::grid() const {
    if (!impl_->volume)
        throw Error("no volume loaded");
    return impl_->volume->grid();
}

void Renderer::setSettings(const ViewSettings& s) {
    LayerPlan plan = impl_->planFor(s);  // values only: no file is read here
    for (const Layer& l : s.layers) {
        if (l.source == LayerSource::Segment && !hasField(l.key()))
            throw UsageError("segment layer \"" + (l.name.empty() ? l.key().text() : l.name) +
                             "\" has no prepared surface");
        if (l.source == LayerSource::Mesh && !hasMesh(l.key()))
            throw UsageError("mesh layer \"" + l.meshPath + "\" has not been loaded");
    }
    Impl& d = *impl_;
    const unsigned stages = invalidatedStages(d.settings, s);
    if (stages == kStageComposite && d.volume && onlyHotspotMoved(d.settings, s)) {
        if (s.hasFocusPoint) {
            const auto before = d.footprint(d.settings), after = d.footprint(s);
            if (before && after)
                d.hotspotRegion = d.hotspotRegion ? d.hotspotRegion->united(before->united(*after))
                                                  : before->united(*after);
            else
                d.fullComposite = true;
        }
    } else if (stages != kStageNone) {
        d.fullComposite = true;
    }
    d.dirty |= stages;
    d.settings = s;
    d.plan = std::move(plan);
}

const ViewSettings& Renderer::settings() const {
    return impl_->settings;
}

void Renderer::setViewport(int width, int height) {
    if (width == impl_->width && height == impl_->height)
        return;
    impl_->width = width;
    impl_->height = height;
    impl_->dirty = kStageAll;
}

int Renderer::width() const {
    return impl_->width;
}
int Renderer::height() const {
    return impl_->height;
}

void Renderer::render(unsigned framebuffer) {
    render(framebuffer, impl_->width, impl_->height);
}

void Renderer::render(unsigned framebuffer, int outputWidth, int outputHeight) {
    gl::SavedGlState saved;
    Impl& d = *impl_;
    d.timings = {};
    if (!d.volume || d.settings.layers.empty()) {
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
        glViewport(0, 0, outputWidth, outputHeight);
        const float a = d.settings.transparentBackground ? 0.0f : 1.0f;
        glClearColor(d.settings.background[0] * a, d.settings.background[1] * a,
                     d.settings.background[2] * a, a);
        gl::setDrawState(false);  // no scissor or colour mask of the caller's on the clear
        glClear(GL_COLOR_BUFFER_BIT);
        d.fullComposite = true;
        return;
    }
    d.updateLayers(d.needsProximity(), true);
    PassTimer timer(d.timing, d.timings.compositeMs);
    if (!d.frame || d.frameWidth != d.width || d.frameHeight != d.height) {
        d.frame = std::make_unique<OffscreenTarget>(d.width, d.height);
        d.frameWidth = d.width;
        d.frameHeight = d.height;
        d.fullComposite = true;
    }
    if (d.fullComposite || d.hotspotRegion || (d.dirty & kStageComposite)) {
        std::optional<std::array<int, 4>> region;
        if (!d.fullComposite && d.hotspotRegion) {
            const PixelRect& r = *d.hotspotRegion;
            region =
                std::array<int, 4>{r.x0, r.y0, std::max(r.x1 - r.x0, 0), std::max(r.y1 - r.y0, 0)};
        }
        d.composite.run(*d.volume, d.values, camera(), d.settings, d.plan, d.targets,
                        d.frame->framebuffer(), region);
        ++d.counts.composite;
    }
    d.fullComposite = false;
    d.hotspotRegion.reset();
    d.dirty &= ~kStageComposite;
    glDisable(GL_SCISSOR_TEST);  // the caller's scissor must not crop the copy
    glBlitNamedFramebuffer(
        d.frame->framebuffer(), framebuffer, 0, 0, d.width, d.height, 0, 0, outputWidth,
        outputHeight, GL_COLOR_BUFFER_BIT,
        outputWidth == d.width && outputHeight == d.height ? GL_NEAREST : GL_LINEAR);
}

void Renderer::finish() {
    glFinish();
}

RgbaImage Renderer::renderImage() {
    OffscreenTarget target(impl_->width, impl_->height);
    render(target.framebuffer());
    RgbaImage image = target.read();
    if (const GLenum err = glGetError(); err != GL_NO_ERROR)
        throw GraphicsError("rendering the image failed (GL error " + std::to_string(err) + ")");
    return image;
}

RgbaImage Renderer::renderRegion(int x, int y, int w, int h) {
    Impl& d = *impl_;
    if (x < 0 || y < 0 || w < 1 || h < 1 || x + w > d.width || y + h > d.height)
        throw UsageError("region " + std::to_string(w) + "x" + std::to_string(h) + " at " +
                         std::to_string(x) + "," + std::to_string(y) + " lies outside the " +
                         std::to_string(d.width) + "x" + std::to_string(d.height) + " image");
    const int glY = d.height - y - h;
    if (x % 2 != 0 || glY % 2 != 0)
        throw UsageError("a region starts on an even pixel column and GL row (2x2 pixel quads)");
    if (!d.volume || d.settings.layers.empty()) {
        OffscreenTarget target(w, h);
        render(target.framebuffer(), w, h);
        return target.read();
    }
    struct Restore {  // whatever happens, the next frame is the whole image again
        Impl& d;
        ~Restore() {
            d.region.reset();
            d.dirty = kStageAll;
            d.fullComposite = true;
        }
    } restore{d};
    gl::SavedGlState saved;
    d.timings = {};
    d.region = std::array<int, 4>{x, glY, w, h};
    d.dirty = kStageAll;
    d.updateLayers(d.needsProximity(), true);
    OffscreenTarget target(w, h);
    {
        PassTimer timer(d.timing, d.timings.compositeMs);
        d.composite.run(*d.volume, d.values, camera(), d.settings, d.plan, d.targets,
                        target.framebuffer(), std::nullopt);
        ++d.counts.composite;
    }
    RgbaImage image = target.read();
    if (const GLenum err = glGetError(); err != GL_NO_ERROR)
        throw GraphicsError("rendering the image failed (GL error " + std::to_string(err) + ")");
    return image;
}

std::optional<Vec3> Renderer::focusHitAt(int x, int y) {
    Impl& d = *impl_;
    if (!d.volume || x < 0 || y < 0 || x >= d.width || y >= d.height)
        return std::nullopt;
    gl::SavedGlState saved;
    d.updateLayers(false, false);
    std::optional<Vec3> nearest;
    float tNearest = 0;
    for (int i = 0; i < int(d.settings.layers.size()); ++i) {
        if (d.settings.layers[std::size_t(i)].role != LayerRole::Focus)
            continue;
        const auto p = d.readTexel<4>(d.targets.position, i, x, y);
        if (p[3] >= 0 && (!nearest || p[3] < tNearest)) {
            nearest = Vec3{p[0], p[1], p[2]};
            tNearest = p[3];
        }
    }
    return nearest;
}

std::optional<Vec3> Renderer::hotspotAt(int x, int y) {
    Impl& d = *impl_;
    if (!d.settings.focusDepthMm)
        return focusHitAt(x, y);
    if (!d.volume || x < 0 || y < 0 || x >= d.width || y >= d.height)
        return std::nullopt;
    gl::SavedGlState saved;
    d.updateLayers(false, false);
    std::optional<float> tFocus, tContext;
    for (int i = 0; i < int(d.settings.layers.size()); ++i) {
        const auto p = d.readTexel<4>(d.targets.position, i, x, y);
        if (p[3] < 0)
            continue;
        std::optional<float>& t =
            d.settings.layers[std::size_t(i)].role == LayerRole::Focus ? tFocus : tContext;
        // A volume context has no surface to measure from; a volume focus starts where it shows.
        if (&t == &tContext && d.plan.layers[std::size_t(i)].kind == LayerKind::Volume)
            continue;
        if (!t || p[3] < *t)
            t = p[3];
    }
    if (!tFocus && !tContext)
        return std::nullopt;
    double t = tFocus ? *tFocus : 1e30;
    if (tContext)
        t = std::min(t, double(*tContext) + std::max(*d.settings.focusDepthMm, 0.0));
    const CameraFrame cam = camera();
    return cam.eye + t * cam.rayDirection(x + 0.5, y + 0.5, d.width, d.height);
}

void Renderer::prepareProbes() {
    if (!impl_->volume)
        return;
    gl::SavedGlState saved;
    impl_->updateLayers(impl_->plan.focusSurface >= 0, false);
}

PixelProbe Renderer::probe(int x, int y) {
    Impl& d = *impl_;
    PixelProbe out;
    out.layers.resize(d.settings.layers.size());
    if (!d.volume || x < 0 || y < 0 || x >= d.width || y >= d.height)
        return out;
    gl::SavedGlState saved;
    d.updateLayers(false, false);  // proximity below, for the one pixel, where it is not current
    int firstContext = -1, nearestFocus = -1;
    for (int i = 0; i < int(d.settings.layers.size()); ++i) {
        const auto p = d.readTexel<4>(d.targets.position, i, x, y);
        if (p[3] < 0)
            continue;
        const auto n = d.readTexel<4>(d.targets.normal, i, x, y);
        PixelProbe::LayerHit& h = out.layers[std::size_t(i)];
        h.hit = true;
        h.lps = {p[0], p[1], p[2]};
        h.normal = {n[0], n[1], n[2]};
        h.t = p[3];
        h.onCut = (d.plan.layers[std::size_t(i)].kind == LayerKind::Surface ||
                   d.plan.layers[std::size_t(i)].kind == LayerKind::Mesh) &&
                  n[3] > 1.5f;
        const bool volumeLayer = d.plan.layers[std::size_t(i)].kind == LayerKind::Volume;
        if (d.settings.layers[std::size_t(i)].role == LayerRole::Context) {
            if (!volumeLayer && (firstContext < 0 || h.t < out.layers[std::size_t(firstContext)].t))
                firstContext = i;
        } else if (nearestFocus < 0 || h.t < out.layers[std::size_t(nearestFocus)].t) {
            nearestFocus = i;
        }
    }
    if (firstContext >= 0 && d.plan.focusSurface >= 0 &&
        !out.layers[std::size_t(firstContext)].onCut) {
        const float dn = d.proximityAt(firstContext, x, y);
        if (dn >= 0)
            out.normalDistanceMm = dn;
        if (nearestFocus >= 0)
            out.viewDistanceMm = std::abs(out.layers[std::size_t(nearestFocus)].t -
                                          out.layers[std::size_t(firstContext)].t);
    }
    return out;
}

CameraFrame Renderer::camera() const {
    if (!impl_->volume)
        return {};
    return makeCamera(impl_->settings.camera, impl_->volume->grid(), impl_->width, impl_->height);
}

const PassCounts& Renderer::passCounts() const {
    return impl_->counts;
}
void Renderer::setProxiesEnabled(bool on) {
    if (on != impl_->proxiesEnabled)
        impl_->dirty = kStageAll;
    impl_->proxiesEnabled = on;
}
void Renderer::setTimingEnabled(bool on) {
    impl_->timing = on;
}
PassTimings Renderer::lastTimings() const {
    return impl_->timings;
}
SetupTimings Renderer::setupTimings() const {
    return impl_->setup;
}

}  // namespace clearview::render
