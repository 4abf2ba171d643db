#include "render/passes/Passes.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "io/data/Error.h"
#include "io/data/MeshTopology.h"
#include "render/Clipping.h"
#include "render/ScreenScale.h"
#include "render/gl/GlState.h"
#include "render/gl/ShaderConstants.h"

namespace cv::render {

namespace {

// Texture units: the fields use 0..2 * kMaxFields - 1 (two per slot, VolumeTexture::bind); a
// pass's inputs follow from here (render/gl/ShaderConstants.h).
using gl::kFirstInputUnit;

void bindInput(const gl::ShaderProgram& p, const char* name, const gl::Texture& t, int unit) {
    glBindTextureUnit(GLuint(unit), t.id());
    p.set(name, unit);
}

void setBackground(const gl::ShaderProgram& p, const ViewSettings& s) {
    const float a = s.transparentBackground ? 0.0f : 1.0f;
    p.set("uBackground",
          gl::Vec4f{s.background[0] * a, s.background[1] * a, s.background[2] * a, a});
}

}  // namespace

gl::Texture uploadLut(const Lut& lut) {
    const gl::SavedPixelStore savedPixelStore;
    gl::Texture t = gl::createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(t.id(), 1, GL_RGB8, 256, 1);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(t.id(), 0, 0, 0, 256, 1, GL_RGB, GL_UNSIGNED_BYTE, lut.entries.data());
    glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return t;
}

void setClipUniforms(const gl::ShaderProgram& p, const ViewSettings& s, const CameraFrame& camera,
                     const std::vector<NoDataSlab>& noData) {
    if (!noData.empty()) {
        std::vector<gl::Vec4f> slabs;
        std::vector<float> to;
        for (const NoDataSlab& n : noData) {
            slabs.push_back(
                {float(n.normal.x), float(n.normal.y), float(n.normal.z), float(n.fromMm)});
            to.push_back(float(n.toMm));
        }
        p.set("uNoData", std::span<const gl::Vec4f>(slabs));
        p.set("uNoDataTo", std::span<const float>(to));
    }
    p.set("uCropOn", s.cropLps ? 1 : 0);
    if (s.cropLps) {
        p.set("uCropMin", s.cropLps->min);
        p.set("uCropMax", s.cropLps->max);
    }
    const std::vector<ClipPlane> planes = activeClipPlanes(s, camera);
    p.set("uClipPlaneCount", int(planes.size()));
    std::vector<gl::Vec4f> halfSpaces;  // (n, w): dot(n, P) + w >= 0 is kept
    halfSpaces.reserve(planes.size());
    for (const ClipPlane& c : planes)
        halfSpaces.push_back({float(c.normal.x), float(c.normal.y), float(c.normal.z),
                              float(-dot(c.normal, c.point))});
    if (!halfSpaces.empty())
        p.set("uClipPlanes", std::span<const gl::Vec4f>(halfSpaces));
}

void setCameraUniforms(const gl::ShaderProgram& p, const CameraFrame& c, const LayerTargets& t) {
    p.set("uEye", c.eye);
    p.set("uForward", c.forward);
    p.set("uRight", c.right);
    p.set("uUp", c.up);
    p.set("uTanHalf", gl::Vec2f{float(c.tanHalfX), float(c.tanHalfY)});
    p.set("uPixelOffset", gl::Vec2f{float(t.originX), float(t.originY)});
    p.set("uImageSize", gl::Vec2f{float(t.imageWidth), float(t.imageHeight)});
}

void setLayerUniforms(const gl::ShaderProgram& p, const LayerPlan& plan) {
    std::vector<float> iso;
    for (const LayerPlan::Entry& e : plan.layers)
        iso.push_back(e.iso);
    if (!iso.empty())
        p.set("uLayerIso", std::span<const float>(iso));
}

void bindFields(const gl::ShaderProgram& p, const FieldSlots& fields) {
    // Unused slots get the CT so every sampler is complete.
    for (int slot = 0; slot < LayerPlan::kMaxFields; ++slot)
        fields[std::size_t(slot) < fields.size() ? std::size_t(slot) : 0]->bind(p, slot);
}

ExtractionPass::ExtractionPass() : FullscreenPass("extract.frag") {}

void ExtractionPass::run(const FieldSlots& fields, const CameraFrame& camera, const ViewSettings& s,
                         const LayerPlan& plan, LayerTargets& t) {
    const gl::ShaderProgram& p = program(defines(s, plan));
    std::vector<int> rowOf;
    for (const LayerPlan::Entry& e : plan.layers)
        rowOf.push_back(std::max(e.transferRow, 0));
    if (!rowOf.empty())
        p.set("uTransferRow", std::span<const int>(rowOf));
    bindImageForWriting(gl::kImagePositions, t.position.id(), GL_RGBA32F);
    bindImageForWriting(gl::kImageNormals, t.normal.id(), GL_RGBA16F);
    bindFields(p, fields);
    setCameraUniforms(p, camera, t);
    setClipUniforms(p, s, camera, plan.noData);
    setLayerUniforms(p, plan);
    p.set("uStepVoxels", float(s.stepVoxels));
    p.set("uSkipEmpty", s.emptySpaceSkipping ? 1 : 0);

    // Transfer functions, one row per volume layer.
    const int rows = std::max(int(plan.transfers.size()), 1);
    std::vector<float> table;
    for (const TransferFunction& tf : plan.transfers) {
        const auto row = tf.table();
        table.insert(table.end(), row.begin(), row.end());
    }
    table.resize(std::size_t(rows) * TransferFunction::kColumns * 4, 0.0f);
    transfer_ = gl::createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(transfer_.id(), 1, GL_RGBA32F, TransferFunction::kColumns, rows);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);  // rows of floats; the caller's SavedGlState restores it
    glTextureSubImage2D(transfer_.id(), 0, 0, 0, TransferFunction::kColumns, rows, GL_RGBA,
                        GL_FLOAT, table.data());
    glTextureParameteri(transfer_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(transfer_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(transfer_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(transfer_.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    bindInput(p, "uTransfer", transfer_, kFirstInputUnit);
    // Column centres: the first and last column sit at kHuMin and kHuMax.
    const double halfColumn = 0.5 * (TransferFunction::kHuMax - TransferFunction::kHuMin) /
                              (TransferFunction::kColumns - 1);
    p.set("uTransferRange", gl::Vec2f{float(TransferFunction::kHuMin - halfColumn),
                                      float(TransferFunction::kHuMax + halfColumn)});
    p.set("uTransferRows", float(rows));
    drawForImageStores(p, t.width, t.height);
}

void NormalsPass::run(const FieldSlots& fields, const CameraFrame& camera, const ViewSettings& s,
                      const LayerPlan& plan, LayerTargets& t) {
    // Coarse CT: its iso-surfaces' normals from its B-spline approximation (compiled in only then).
    const bool smooth = s.smoothThickSlices && fields[0]->grid().hasThickSlices();
    const gl::ShaderProgram& p = program(definesFor(plan, smooth));
    bindImageForWriting(gl::kImageNormals, t.normal.id(), GL_RGBA16F);
    bindFields(p, fields);
    setLayerUniforms(p, plan);
    bindInput(p, "uPositions", t.position, kFirstInputUnit);
    setCameraUniforms(p, camera, t);
    setClipUniforms(p, s, camera, plan.noData);
    drawForImageStores(p, t.width, t.height);
}

std::string NormalsPass::definesFor(const LayerPlan& plan, bool smoothCt) {
    return shaderDefines(plan) + "#define CV_SMOOTH_CT " + (smoothCt ? "1" : "0") + "\n";
}

std::string NormalsPass::defines(const ViewSettings&, const LayerPlan& plan) const {
    return definesFor(plan, false);
}

void CurvaturePass::run(const LayerPlan& plan, LayerTargets& t) {
    const gl::ShaderProgram& p = program(shaderDefines(plan));
    bindImageForWriting(gl::kImageCurvature, t.curvature.id(), GL_R32F);
    bindInput(p, "uNormals", t.normal, kFirstInputUnit);
    p.set("uScalePx", float(curvatureScalePx(t.imageHeight)));
    drawForImageStores(p, t.width, t.height);
}

void ProximityPass::run(const FieldSlots& fields, const CameraFrame& camera, const ViewSettings& s,
                        const LayerPlan& plan, LayerTargets& t) {
    const gl::ShaderProgram& p = program(defines(s, plan));
    bindImageForWriting(gl::kImageProximity, t.proximity.id(), GL_R32F);
    bindFields(p, fields);
    setLayerUniforms(p, plan);
    setClipUniforms(p, s, camera, plan.noData);
    bindInput(p, "uPositions", t.position, kFirstInputUnit);
    bindInput(p, "uNormals", t.normal, kFirstInputUnit + 1);
    p.set("uMaxDistance", plan.focusSurface >= 0 ? float(s.maxProximityMm) : 0.0f);
    p.set("uStepMm", float(proximityStepMm(fields, plan)));
    drawForImageStores(p, t.width, t.height);
}

double proximityStepMm(const FieldSlots& fields, const LayerPlan& plan) {
    double step = 1e30;
    for (const LayerPlan::Entry& e : plan.layers)
        if (e.focus &&
            (e.kind == LayerKind::Surface || (e.kind == LayerKind::Mesh && e.field > 0))) {
            const Vec3 sp = fields[std::size_t(e.field)]->grid().spacing;
            step = std::min(step, 0.5 * std::min({sp.x, sp.y, sp.z}));
        }
    return step < 1e30 ? step : 1.0;
}

MeshBuffers::MeshBuffers(const Mesh& mesh) : outward_(io::outwardNormalSign(mesh)) {
    std::vector<float> interleaved;
    interleaved.reserve(mesh.vertices.size() * 6);
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        const Vec3 p = mesh.vertices[i];
        const Vec3 n = i < mesh.normals.size() ? mesh.normals[i] : Vec3{};
        for (double v : {p.x, p.y, p.z, n.x, n.y, n.z})
            interleaved.push_back(float(v));
    }
    vertices_ =
        gl::createBuffer(GLsizeiptr(interleaved.size() * sizeof(float)), interleaved.data());
    indices_ = gl::createBuffer(GLsizeiptr(mesh.triangles.size() * sizeof(mesh.triangles[0])),
                                mesh.triangles.data());
    indexCount_ = GLsizei(mesh.triangles.size() * 3);
    vao_ = gl::createVertexArray();
    glVertexArrayVertexBuffer(vao_.id(), 0, vertices_.id(), 0, 6 * sizeof(float));
    glVertexArrayElementBuffer(vao_.id(), indices_.id());
    for (GLuint a = 0; a < 2; ++a) {
        glEnableVertexArrayAttrib(vao_.id(), a);
        glVertexArrayAttribFormat(vao_.id(), a, 3, GL_FLOAT, GL_FALSE,
                                  GLuint(a * std::size_t{3} * sizeof(float)));
        glVertexArrayAttribBinding(vao_.id(), a, 0);
    }
}

void MeshBuffers::draw() const {
    glBindVertexArray(vao_.id());
    glDrawElements(GL_TRIANGLES, indexCount_, GL_UNSIGNED_INT, nullptr);
}

MeshPass::MeshPass() : program_("mesh.vert", "mesh.frag"), fbo_(gl::createFramebuffer()) {}

void MeshPass::run(const std::map<DataKey, std::unique_ptr<MeshBuffers>>& meshes,
                   const CameraFrame& c, const ViewSettings& s, const LayerPlan& plan,
                   LayerTargets& t) {
    setClipUniforms(program_, s, c);
    // Perspective projection of the ray-caster's camera: x_ndc = (d.r) / (z tanX), likewise y.
    const double zNear = 1.0, zFar = 1e5;
    const double a = (zFar + zNear) / (zFar - zNear), b = -2 * zFar * zNear / (zFar - zNear);
    // A region of the image (LayerTargets' origin): its own NDC, x_t = x_ndc W / w + (W - 2 ox) / w
    // - 1, likewise y.
    const double sx = double(t.imageWidth) / t.width, sy = double(t.imageHeight) / t.height;
    const double bx = double(t.imageWidth - 2 * t.originX) / t.width - 1,
                 by = double(t.imageHeight - 2 * t.originY) / t.height - 1;
    const Vec3 f = c.forward;
    const Vec3 r = c.right * (sx / c.tanHalfX) + f * bx, u = c.up * (sy / c.tanHalfY) + f * by;
    // Rows of the 4x4 clip matrix acting on (P - eye).
    const Vec3 rows[4] = {r, u, f * a, f};
    const double offsets[4] = {-dot(r, c.eye), -dot(u, c.eye), -a * dot(f, c.eye) + b,
                               -dot(f, c.eye)};
    gl::Mat4f m;
    for (std::size_t row = 0; row < 4; ++row) {  // column-major: column c at 4c + row
        m.columnMajor[row] = float(rows[row].x);
        m.columnMajor[4 + row] = float(rows[row].y);
        m.columnMajor[8 + row] = float(rows[row].z);
        m.columnMajor[12 + row] = float(offsets[row]);
    }
    program_.set("uViewProjection", m);
    program_.set("uEye", c.eye);
    // The clears below honour the scissor test and the depth mask too: the state first.
    gl::setDrawState(true);
    for (int i = 0; i < int(plan.layers.size()); ++i) {
        const LayerPlan::Entry& e = plan.layers[std::size_t(i)];
        if (e.kind != LayerKind::Mesh)
            continue;
        attachLayers(fbo_.id(), {{t.position.id(), i}, {t.normal.id(), i}}, t.depth.id());
        const float miss[4] = {0, 0, 0, -1}, zero[4] = {0, 0, 0, 0};
        glClearNamedFramebufferfv(fbo_.id(), GL_COLOR, 0, miss);
        glClearNamedFramebufferfv(fbo_.id(), GL_COLOR, 1, zero);
        glClearNamedFramebufferfi(fbo_.id(), GL_DEPTH_STENCIL, 0, 1.0f, 0);
        const auto it = meshes.find(e.dataKey);
        if (it == meshes.end())
            continue;
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_.id());
        glViewport(0, 0, t.width, t.height);
        program_.set("uOutward", float(it->second->outward()));
        program_.use();
        it->second->draw();
    }
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
}

ShadePass::ShadePass(const Luts& luts)
    : FullscreenPass("shade.frag"),
      lutSkin_(uploadLut(luts.skin)),
      lutBone_(uploadLut(luts.bone)) {}

std::string ShadePass::defines(const ViewSettings& s, const LayerPlan& plan) const {
    std::vector<int> shaders;
    for (const Layer& l : s.layers)
        shaders.push_back(int(l.shader));
    return shaderDefines(plan) + "#define CV_LAYER_SHADERS " + glslLayerList(shaders) +
           "\n#define CV_IMPORTANCE " + std::to_string(int(s.importance)) + "\n";
}

void ShadePass::run(const FieldSlots& fields, const CameraFrame& camera, const ViewSettings& s,
                    const LayerPlan& plan, LayerTargets& t) {
    const gl::ShaderProgram& p = program(defines(s, plan));
    bindImageForWriting(gl::kImageShaded, t.shaded.id(), GL_RGBA32UI);
    bindFields(p, fields);  // cut faces show the CT
    p.set("uCutWindowLevel", gl::Vec2f{float(std::max(s.cutWindow, 1.0)), float(s.cutLevel)});
    int unit = kFirstInputUnit;
    bindInput(p, "uPositions", t.position, unit++);
    bindInput(p, "uNormals", t.normal, unit++);
    bindInput(p, "uCurvature", t.curvature, unit++);
    bindInput(p, "uProximity", t.proximity, unit++);
    bindInput(p, "uLutSkin", lutSkin_, unit++);
    bindInput(p, "uLutBone", lutBone_, unit++);
    std::vector<gl::Vec3f> albedo;
    for (const Layer& l : s.layers)
        albedo.push_back({float(l.color[0]), float(l.color[1]), float(l.color[2])});
    if (!albedo.empty())
        p.set("uAlbedo", std::span<const gl::Vec3f>(albedo));
    p.set("uAmbient", float(s.ambient));
    p.set("uEye", camera.eye);
    p.set("uLight", lightPosition(camera, s.lightAzimuthDeg, s.lightElevationDeg, s.lightOffsetMm));
    p.set("uDistanceScale", float(std::max(s.distanceScaleMm, 1e-3)));
    drawForImageStores(p, t.width, t.height);
}

void CompositePass::run(const CameraFrame& camera, const ViewSettings& s, const LayerPlan& plan,
                        const LayerTargets& t, GLuint framebuffer,
                        const std::optional<std::array<int, 4>>& region) {
    if (s.debugView != DebugView::Off) {
        debug_.run(s, plan, t, framebuffer);
        return;
    }
    const gl::ShaderProgram& p = program(defines(s, plan));
    bindInput(p, "uShaded", t.shaded, kFirstInputUnit);
    setCameraUniforms(p, camera, t);
    p.set("uHasFocusPoint", s.hasFocusPoint ? 1 : 0);
    p.set("uFocusPoint", s.focusPoint);
    p.set("uRadius", float(std::max(s.radiusMm, 1e-3)));
    p.set("uContextWeight", float(s.contextWeight));
    p.set("uBorder", float(s.border));
    p.set("uBorderWidthPx", float(borderWidthPx(t.imageHeight)));
    p.set("uLens", s.hotspotShape == HotspotShape::Lens ? 1 : 0);
    p.set("uPixelAngle", float(2 * camera.tanHalfY / std::max(t.imageHeight, 1)));
    std::vector<float> opacity;
    for (const Layer& l : s.layers)
        opacity.push_back(std::clamp(l.opacity, 0.0f, 1.0f));
    if (!opacity.empty())
        p.set("uOpacity", std::span<const float>(opacity));
    setBackground(p, s);
    drawInto(p, framebuffer, t.width, t.height, region);
}

void CompositePass::DebugViewPass::run(const ViewSettings& s, const LayerPlan& plan,
                                       const LayerTargets& t, GLuint framebuffer) {
    const gl::ShaderProgram& p = program(defines(s, plan));
    int unit = kFirstInputUnit;
    bindInput(p, "uPositions", t.position, unit++);
    bindInput(p, "uNormals", t.normal, unit++);
    bindInput(p, "uCurvature", t.curvature, unit++);
    bindInput(p, "uShaded", t.shaded, unit++);
    p.set("uDebugView", int(s.debugView));
    p.set("uDebugLayer", s.debugLayer);
    setBackground(p, s);
    drawInto(p, framebuffer, t.width, t.height);
}

}  // namespace cv::render
