// The passes of the ClearView pipeline (docs/RENDERING.md, sections 3-7), each with declared
// inputs and outputs that are named textures of LayerTargets. Image-space passes write their
// results with image stores (through the image units of render/gl/ShaderConstants.h), so any
// number of layers fits one pass.
//  - ProxyPass: fields' coarse maxima + camera + layers -> proxy (surface layers)
//  - ExtractionPass: fields + camera + layers + cuts (+ proxy) -> position (all ray-cast layers),
//    normal (volume colour)
//  - MeshPass: meshes + camera -> position, normal (mesh layers)
//  - NormalsPass: fields + position + cuts -> normal (surface layers; w = 2 on a cut face)
//  - CurvaturePass: normal -> curvature
//  - ProximityPass: fields + position + normal -> proximity
//  - ShadePass: position + normal + curvature + proximity + shading settings -> shaded
//  - CompositePass: shaded + hotspot -> a framebuffer (the renderer's kept frame), or one layer's
//    intermediate images there (the debug views)
// Each compiles its program for the layer plan (LayerPlan.h: shaderDefines), and sets the GL
// state it draws with (gl::setDrawState); the Renderer's gl::SavedGlState puts back the caller's.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>

#include "core/Mesh.h"
#include "render/Camera.h"
#include "render/Luts.h"
#include "render/VolumeTexture.h"
#include "render/passes/FullscreenPass.h"
#include "render/passes/LayerPlan.h"
#include "render/passes/LayerTargets.h"

namespace clearview::render {

// The fields of a plan's slots, in slot order (slot 0: the CT).
using FieldSlots = std::vector<const VolumeTexture*>;

// The camera, and where `targets` lie in the whole image (shaders/lib/camera.glsl).
void setCameraUniforms(const gl::ShaderProgram& p, const CameraFrame& camera,
                       const LayerTargets& targets);
// The crop box and the clip planes in force (render/Clipping.h; shaders/lib/clip.glsl), and the
// slabs of no data of programs compiled with them (LayerPlan::noData).
void setClipUniforms(const gl::ShaderProgram& p, const ViewSettings& settings,
                     const CameraFrame& camera, const std::vector<NoDataSlab>& noData = {});
// A 256x1 RGB8 texture of a LUT, linearly filtered (the twin of Lut's lookup).
gl::Texture uploadLut(const Lut& lut);
// The layers' iso-values (the rest of the plan is compiled in).
void setLayerUniforms(const gl::ShaderProgram& p, const LayerPlan& plan);
void bindFields(const gl::ShaderProgram& p, const FieldSlots& fields);

// The projection of the ray-caster's camera onto `targets` (LPS -> clip space) with near and far
// planes (mm along the view), for what is rasterised into them (meshes, occupancy proxies).
gl::Mat4f viewProjection(const CameraFrame& camera, const LayerTargets& targets, double zNear,
                         double zFar);

// Occupancy proxies (docs/RENDERING.md, 3.2): for every ray-cast surface layer, the faces that
// part the coarse cells of its field that may reach its iso-value (their maximum does) from those
// that cannot, widened by a voxel, rasterised depth only into targets.proxy: per pixel the depth of
// the nearest face a ray enters such cells by (layer 2i) and of the farthest it leaves them by
// (layer 2i + 1). The extraction's march takes only the samples that can meet the surface. The
// faces of a field and iso-value are made once and kept, grouped by their plane.
class ProxyPass {
  public:
    // The depth range the proxies were drawn with: depth d (0..1) lies d_ndc = 2d - 1 of a
    // perspective projection from nearMm to farMm (viewProjection).
    struct Depths {
        double nearMm = 1, farMm = 1e5;
    };
    ProxyPass();
    // Whether proxies hold for this camera: the eye two millimetres or more outside every
    // surface layer's field (a face at or behind the eye is not rasterised), empty-space skipping
    // on.
    static bool applies(const FieldSlots& fields, const CameraFrame& camera,
                        const ViewSettings& settings, const LayerPlan& plan);
    Depths run(const FieldSlots& fields, const CameraFrame& camera, const LayerPlan& plan,
               LayerTargets& targets);

  private:
    struct Faces {
        struct Group {
            int axis, way;  // the faces' axis in index space, +1 or -1 from occupied to empty
            double plane;   // their coordinate on it
            GLint first;
            GLsizei count;  // vertices
        };
        std::vector<Group> groups;
        gl::Buffer vertices;
        gl::VertexArray vao;
    };
    const Faces& faces(const VolumeTexture& field, float iso);
    static constexpr float kNearest = 1.0f, kFarthest = 0.0f;  // the clears: no face

    gl::ShaderProgram program_;
    gl::Framebuffer fbo_;
    std::map<std::pair<std::uint64_t, float>, Faces> faces_;  // by field serial and iso-value
};

class ExtractionPass : public FullscreenPass {
  public:
    ExtractionPass();
    // With `proxies`, targets.proxy holds the layers' occupancy proxies (ProxyPass) drawn so.
    void run(const FieldSlots& fields, const CameraFrame& camera, const ViewSettings& settings,
             const LayerPlan& plan, LayerTargets& targets,
             const std::optional<ProxyPass::Depths>& proxies = std::nullopt);

  protected:
    // What prepare() builds: the variant that reads proxies (a camera outside the volume's).
    std::string defines(const ViewSettings& settings, const LayerPlan& plan) const override;

  private:
    static std::string definesFor(const LayerPlan& plan, bool proxies);
    gl::Texture transfer_;
};

class NormalsPass : public FullscreenPass {
  public:
    NormalsPass() : FullscreenPass("normals.frag") {}
    // `smoothCt`: the CT's prefiltered copy (smoothingPrefilter), made where its grid has thick
    // slices; with settings.smoothThickSlices the CT's normals come from it (4.2).
    void run(const FieldSlots& fields, const VolumeTexture* smoothCt, const CameraFrame& camera,
             const ViewSettings& settings, const LayerPlan& plan, LayerTargets& targets);

  protected:
    // What prepare() builds: the variant without smooth CT normals, the one run() takes for a
    // CT of thin slices (a coarse CT's variant is built at its first frame).
    std::string defines(const ViewSettings& settings, const LayerPlan& plan) const override;

  private:
    static std::string definesFor(const LayerPlan& plan, bool smoothCt);
};

class CurvaturePass : public FullscreenPass {
  public:
    CurvaturePass() : FullscreenPass("curvature.frag") {}
    void run(const LayerPlan& plan, LayerTargets& targets);
};

class ProximityPass : public FullscreenPass {
  public:
    ProximityPass() : FullscreenPass("proximity.frag") {}
    // Every pixel, or those of `pixels` (x, y, width, height in the targets' rows, bottom-up):
    // each pixel's distance depends on its own layer hits alone.
    void run(const FieldSlots& fields, const CameraFrame& camera, const ViewSettings& settings,
             const LayerPlan& plan, LayerTargets& targets,
             const std::optional<std::array<int, 4>>& pixels = std::nullopt);
};

// The proximity march's step (mm): half the finest voxel of the focus surfaces' fields.
double proximityStepMm(const FieldSlots& fields, const LayerPlan& plan);

// A mesh uploaded once: positions and normals interleaved, triangle indices, and the vertex
// array that reads them (attribute 0 the position, 1 the normal).
class MeshBuffers {
  public:
    explicit MeshBuffers(const Mesh& mesh);
    void draw() const;
    // +1 or -1: the sign that turns the normals out of a closed mesh; 0 for an open one, which
    // has no inside to cap where a cut opens it (core/MeshTopology.h).
    int outward() const { return outward_; }

  private:
    gl::Buffer vertices_, indices_;
    gl::VertexArray vao_;
    int outward_ = 0;
    GLsizei indexCount_ = 0;
};

class MeshPass {
  public:
    MeshPass();
    void run(const std::map<DataKey, std::unique_ptr<MeshBuffers>>& meshes,
             const CameraFrame& camera, const ViewSettings& settings, const LayerPlan& plan,
             LayerTargets& targets);

  private:
    gl::ShaderProgram program_;
    gl::Framebuffer fbo_;
};

class ShadePass : public FullscreenPass {
  public:
    explicit ShadePass(const Luts& luts);
    void run(const FieldSlots& fields, const CameraFrame& camera, const ViewSettings& settings,
             const LayerPlan& plan, LayerTargets& targets);

  protected:
    // The plan, each layer's shader and the importance measure.
    std::string defines(const ViewSettings& settings, const LayerPlan& plan) const override;

  private:
    gl::Texture lutSkin_, lutBone_;
};

class CompositePass : public FullscreenPass {
  public:
    CompositePass() : FullscreenPass("composite.frag") {}
    // Draws the final premultiplied RGBA image into `framebuffer` over the targets' size, or only
    // into `region` (x, y, w, h, origin bottom-left) of it.
    // `ct`: the CT, which the inner context samples (settings.innerContext); `values`: how its
    // values relate to HU (the inner context's window is in HU).
    void run(const VolumeTexture& ct, const ValueScale& values, const CameraFrame& camera,
             const ViewSettings& settings, const LayerPlan& plan, const LayerTargets& targets,
             GLuint framebuffer, const std::optional<std::array<int, 4>>& region = std::nullopt);

  protected:
    // With the inner context, its code is compiled in (CV_INNER_CONTEXT).
    std::string defines(const ViewSettings& settings, const LayerPlan& plan) const override;

  private:
    class DebugViewPass : public FullscreenPass {
      public:
        DebugViewPass() : FullscreenPass("debug.frag") {}
        void run(const ViewSettings& settings, const LayerPlan& plan, const LayerTargets& targets,
                 GLuint framebuffer);
    };
    DebugViewPass debug_;
};

}  // namespace clearview::render
