// The ClearView renderer: owns the volume on the GPU and the passes, and draws into a framebuffer
// that someone else owns (the window's 3D view's, or an offscreen one headless). Needs a current
// OpenGL 4.5 core context for its whole life; every call leaves that context's state as it found
// it (render/gl/GlState.h).
//
// Setters only mark stages dirty (render/Stages.h); render() decides what to re-run: a camera,
// viewport or layer change re-extracts, a hotspot, radius, weight or shading change re-composites.
#pragma once

#include <memory>
#include <optional>

#include "core/Mesh.h"
#include "core/Volume.h"
#include "render/Camera.h"
#include "render/DataKey.h"
#include "render/Luts.h"
#include "render/PngImage.h"
#include "render/TransferFunction.h"
#include "render/ViewSettings.h"

namespace clearview::render {

// How many times each pass has run since construction (tests count them).
struct PassCounts {
    int proxy = 0, extraction = 0, normals = 0, mesh = 0, curvature = 0, proximity = 0, shading = 0,
        composite = 0;
    int proximityPixels = 0;  // proximity made for one probed pixel alone (Renderer::probe)
};

// GPU time of each pass in the last frame rendered (GL timer queries), in milliseconds; 0 for a
// pass that frame did not need to run (a hotspot move runs compositing alone).
struct PassTimings {
    double extractionMs = 0, curvatureMs = 0, proximityMs = 0, shadingMs = 0, compositeMs = 0;
    // What a camera move costs in all: every pass of the frame.
    double frameMs() const {
        return extractionMs + curvatureMs + proximityMs + shadingMs + compositeMs;
    }
};

// Wall-clock milliseconds spent putting data on the GPU since construction: voxels (the CT and
// the segments' fields) copied into textures, and their brick maximum grids computed and
// uploaded. Programs built are counted by gl::ProgramCache (render/gl/ProgramCache.h).
struct SetupTimings {
    double uploadMs = 0, brickMaximaMs = 0;
};

// What lies under one pixel: every layer's hit and the proximity distances a surgeon reads off.
struct PixelProbe {
    struct LayerHit {
        bool hit = false;
        Vec3 lps;            // mm
        Vec3 normal;         // outward, unit
        double t = 0;        // mm from the eye along the ray
        bool onCut = false;  // on a cut face (crop box, clip plane, the CT's own edge)
    };
    std::vector<LayerHit> layers;  // one per settings layer, front to back
    // Both empty where the first context hit lies on a cut face (no surface of the patient there).
    std::optional<double> normalDistanceMm;  // first context hit -> nearest focus surface along -N
    std::optional<double> viewDistanceMm;  // first context hit -> nearest focus hit, along the ray
};

class Renderer {
  public:
    // Builds the programs. Throws GraphicsError (no GL 4.5, a shader that does not build).
    explicit Renderer(const Luts& luts = defaultLuts());
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // GL_MAX_3D_TEXTURE_SIZE of the current context: the largest volume side setVolume takes.
    static int maxVolumeTextureSize();
    // Whether the current context's GL keeps textures in main memory (a software renderer:
    // Mesa's llvmpipe, softpipe, swrast): a volume texture then costs its bytes a second time.
    static bool texturesInMainMemory();

    // Uploads a new volume (re-extracts); forgets the fields and meshes of the previous one.
    // Throws GraphicsError if it does not fit the GPU.
    void setVolume(const Volume& volume);
    // Allocates now the GPU storage of a volume of dims[0] x dims[1] x dims[2] voxels, which the
    // next setVolume() of a volume of those dims fills; one of other dims discards it. A software
    // GL zeroes the memory of a new texture, page by page: seconds for a large CT, which a caller
    // can spend on another thread while the volume is still being read (RendererStartup). Dims
    // beyond the GPU's limits, or memory it has not, reserve nothing (setVolume then says why).
    void reserveVolume(const std::array<int, 3>& dims);
    // Allocates now the per-layer images of the viewport for `layerCount` layers, which the first
    // frame would otherwise make (zeroed page by page by a software GL: 0.1 s at 800x600). Throws
    // GraphicsError where a frame of that size would.
    void prepareLayerImages(int layerCount);
    // A segment layer's smoothed indicator (int16, 0..32767 for 0..1, on its own cropped grid in
    // LPS) under its Layer::key(), or a mesh focus's field under meshFieldKey (LayerPlan.h).
    void setField(const DataKey& key, const Volume& indicator);
    bool hasField(const DataKey& key) const;
    // A mesh layer's triangles (LPS mm), under its Layer::key().
    void setMesh(const DataKey& key, const Mesh& mesh);
    bool hasMesh(const DataKey& key) const;
    // A volume layer's transfer function under its Layer::transferFunction (a preset's name or a
    // file's path), as the application read it (app/common/TransferFunctions.h): the renderer
    // reads no files. A different table under a name already given re-renders everything.
    void setTransferFunction(const std::string& name, const TransferFunction& tf);
    bool hasTransferFunction(const std::string& name) const;
    bool hasVolume() const;
    const Grid& grid() const;

    // Throws UsageError for layers beyond one pass's capacity (ViewSettings::kMaxLayers layers,
    // LayerPlan::kMaxFields - 1 = nine distinct segment surfaces), or whose field, mesh or
    // transfer function was not provided.
    void setSettings(const ViewSettings& settings);
    const ViewSettings& settings() const;
    // Output size in physical pixels.
    void setViewport(int width, int height);
    int width() const;
    int height() const;

    // Runs the dirty stages, composites into the renderer's own frame and copies that into
    // `framebuffer` (a GL framebuffer name). The frame is kept: after a change of the hotspot
    // alone only the pixels its sphere covers, before and after, are composited again.
    void render(unsigned framebuffer);
    // The same, shown at outputWidth x outputHeight pixels of `framebuffer`: when that differs from
    // the viewport (a reduced resolution while the camera moves) the frame is scaled up linearly.
    void render(unsigned framebuffer, int outputWidth, int outputHeight);

    // Waits until the GL has drawn everything asked of it (glFinish): a frame's time, not the
    // time to queue its commands.
    static void finish();

    // The frame at the viewport's size, offscreen, read back top row first with straight alpha
    // (exports at any size up to the GPU's texture limit). Throws GraphicsError.
    RgbaImage renderImage();
    // Pixels [x, x + w) x [y, y + h) (origin top-left) of the image renderImage() makes at the
    // viewport's size, as they are there: the same rays, curvature neighbours and border ring
    // (screen scales of the whole image). Pixels whose screen-space neighbours lie outside the
    // region differ (they look render::screenReachPx(height) pixels away, ScreenScale.h): a tiled
    // export renders overlapping regions and keeps their inner parts. x and the GL row
    // (height - y - h) must be even, so 2x2 pixel quads fall as in the whole image; otherwise, or
    // outside the image, throws UsageError. Re-extracts the region; the next render() re-extracts
    // the whole view. Throws GraphicsError.
    RgbaImage renderRegion(int x, int y, int w, int h);

    // Focus layer hit under pixel (x, y), origin top-left; empty where the focus layer misses.
    // Re-extracts first if the layers are out of date. One texel is read back.
    std::optional<Vec3> focusHitAt(int x, int y);
    // Where the focus point goes for the cursor at pixel (x, y), origin top-left (LPS mm): with
    // settings().focusDepthMm = m, the nearest focus hit moved along its ray to at most m behind
    // the first context surface hit (and m behind that hit where no focus surface lies beneath
    // it, so the hotspot follows the cursor anywhere on the body); without m, focusHitAt.
    // Empty where the ray meets neither.
    std::optional<Vec3> hotspotAt(int x, int y);
    // Everything under pixel (x, y), origin top-left. Its proximity comes from the view's
    // proximity pass where the frame made it, else from the pass over this one pixel, so a probe
    // costs one pixel's march, not the view's.
    PixelProbe probe(int x, int y);
    // Runs the proximity pass over the whole view where it is due: before many probes of one view
    // (a distance scale measured over hundreds of pixels), one pass instead of one per pixel.
    void prepareProbes();

    // Occupancy proxies (docs/RENDERING.md, 3.2): on by default. The layers' hits are the same
    // bits either way (tests/gl/RendererTest.cpp); off is for comparing and measuring.
    void setProxiesEnabled(bool on);

    CameraFrame camera() const;
    const PassCounts& passCounts() const;
    // Enables GL timer queries per pass (a small stall at the end of each frame).
    void setTimingEnabled(bool on);
    PassTimings lastTimings() const;
    SetupTimings setupTimings() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace clearview::render
