#include "render/passes/Passes.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <tuple>

#include "core/Error.h"
#include "core/MeshTopology.h"
#include "render/Clipping.h"
#include "render/ScreenScale.h"
#include "render/gl/GlState.h"
#include "render/gl/ShaderConstants.h"

namespace clearview::render {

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

gl::Mat4f viewProjection(const CameraFrame& c, const LayerTargets& t, double zNear, double zFar) {
    // Perspective projection of the ray-caster's camera: x_ndc = (d.r) / (z tanX), likewise y.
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
    return m;
}

namespace {

// The eye in a field's index space.
Vec3 eyeInIndex(const Grid& g, const CameraFrame& camera) {
    return inverse(g.indexToLpsMatrix()) * (camera.eye - g.origin);
}

// The corners of a field's cells as the proxies draw them: [-0.5, dims - 0.5] widened by a voxel.
std::array<Vec3, 8> proxyCorners(const Grid& g) {
    std::array<Vec3, 8> c;
    for (int n = 0; n < 8; ++n)
        c[std::size_t(n)] =
            g.indexToLps({(n & 1) ? g.dims[0] + 0.5 : -1.5, (n & 2) ? g.dims[1] + 0.5 : -1.5,
                          (n & 4) ? g.dims[2] + 0.5 : -1.5});
    return c;
}

}  // namespace

ProxyPass::ProxyPass() : program_("proxy.vert", "proxy.frag"), fbo_(gl::createFramebuffer()) {}

bool ProxyPass::applies(const FieldSlots& fields, const CameraFrame& camera, const ViewSettings& s,
                        const LayerPlan& plan) {
    if (!s.emptySpaceSkipping)
        return false;
    bool any = false;
    for (const LayerPlan::Entry& e : plan.layers) {
        if (e.kind != LayerKind::Surface)
            continue;
        any = true;
        // The eye against the field's cells widened by the voxel the faces are moved out and two
        // millimetres: no face lies at or behind the eye, none before the near plane.
        const Grid& g = fields[std::size_t(e.field)]->grid();
        const Vec3 o = eyeInIndex(g, camera);
        bool outside = false;
        for (int a = 0; a < 3; ++a) {
            const double gap = 1.5 + 2.0 / std::max(g.spacing[a], 1e-6);
            outside = outside || o[a] < -gap || o[a] > g.dims[a] - 1 + gap;
        }
        if (!outside)
            return false;
    }
    return any;
}

const ProxyPass::Faces& ProxyPass::faces(const VolumeTexture& field, float iso) {
    const auto key = std::pair{field.serial(), iso};
    if (const auto it = faces_.find(key); it != faces_.end())
        return it->second;
    if (faces_.size() >= 32)
        faces_.clear();  // fields and iso-values of the past
    const std::vector<float>& maxima = field.coarseMaxima();
    const std::array<int, 3> cells = field.coarseDims();
    const Grid& g = field.grid();
    const double side = double(gl::kBrick << gl::kCoarseLevel);
    auto occupied = [&](std::array<int, 3> c) {
        for (int a = 0; a < 3; ++a)
            if (c[std::size_t(a)] < 0 || c[std::size_t(a)] >= cells[std::size_t(a)])
                return false;
        return maxima[(std::size_t(c[2]) * std::size_t(cells[1]) + std::size_t(c[1])) *
                          std::size_t(cells[0]) +
                      std::size_t(c[0])] >= iso;
    };
    // Cell c spans [side c - 0.5, side (c + 1) - 0.5) in index space (shaders/extract.frag),
    // the last one on to the grid's end (the march clamps beyond it); no sample outside
    // [-0.5, dims - 0.5] reaches an iso-value, so the cells are cut to that, then widened by a
    // voxel: a ray that meets a cell meets its widened faces, whatever the rasteriser rounds.
    auto bound = [&](int a, int c, bool upper) {
        double v = upper ? (c + 1 == cells[std::size_t(a)] ? g.dims[std::size_t(a)] - 0.5
                                                           : side * (c + 1) - 0.5)
                         : side * c - 0.5;
        v = std::clamp(v, -0.5, g.dims[std::size_t(a)] - 0.5);
        return upper ? v + 1.0 : v - 1.0;
    };
    // The faces grouped by the plane they lie in, each group by axis and way out, then by the
    // plane's place: which faces a ray enters by is then a range of groups (run()).
    std::map<std::tuple<int, int, double>, std::vector<float>> byPlane;
    for (int k = 0; k < cells[2]; ++k)
        for (int j = 0; j < cells[1]; ++j)
            for (int i = 0; i < cells[0]; ++i) {
                const std::array<int, 3> c{i, j, k};
                if (!occupied(c))
                    continue;
                for (int axis = 0; axis < 3; ++axis)
                    for (int way : {-1, 1}) {
                        std::array<int, 3> n = c;
                        n[std::size_t(axis)] += way;
                        if (occupied(n))
                            continue;  // inside: no ray enters or leaves there
                        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
                        const double plane = bound(axis, c[std::size_t(axis)], way > 0);
                        const double u0 = bound(u, c[std::size_t(u)], false),
                                     u1 = bound(u, c[std::size_t(u)], true),
                                     v0 = bound(v, c[std::size_t(v)], false),
                                     v1 = bound(v, c[std::size_t(v)], true);
                        const double corners[6][2] = {{u0, v0}, {u1, v0}, {u1, v1},
                                                      {u0, v0}, {u1, v1}, {u0, v1}};
                        std::vector<float>& out = byPlane[{axis, way, plane}];
                        for (const auto& uv : corners) {
                            Vec3 idx;
                            idx[axis] = plane;
                            idx[u] = uv[0];
                            idx[v] = uv[1];
                            const Vec3 p = g.indexToLps(idx);
                            for (double x : {p.x, p.y, p.z})
                                out.push_back(float(x));
                        }
                    }
            }
    Faces& f = faces_[key];
    std::vector<float> vertices;
    for (const auto& [group, positions] : byPlane) {
        f.groups.push_back({std::get<0>(group), std::get<1>(group), std::get<2>(group),
                            GLint(vertices.size() / 3), GLsizei(positions.size() / 3)});
        vertices.insert(vertices.end(), positions.begin(), positions.end());
    }
    if (vertices.empty())
        return f;
    f.vertices = gl::createBuffer(GLsizeiptr(vertices.size() * sizeof(float)), vertices.data());
    f.vao = gl::createVertexArray();
    glVertexArrayVertexBuffer(f.vao.id(), 0, f.vertices.id(), 0, 3 * sizeof(float));
    glEnableVertexArrayAttrib(f.vao.id(), 0);
    glVertexArrayAttribFormat(f.vao.id(), 0, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(f.vao.id(), 0, 0);
    return f;
}

ProxyPass::Depths ProxyPass::run(const FieldSlots& fields, const CameraFrame& camera,
                                 const LayerPlan& plan, LayerTargets& t) {
    // Near and far planes about the surface layers' fields (their corners' depths bound every
    // face's): the depth buffer's precision is spent on them.
    double lo = 1e30, hi = 0;
    for (const LayerPlan::Entry& e : plan.layers)
        if (e.kind == LayerKind::Surface)
            for (const Vec3& c : proxyCorners(fields[std::size_t(e.field)]->grid())) {
                const double z = dot(c - camera.eye, camera.forward);
                lo = std::min(lo, z);
                hi = std::max(hi, z);
            }
    Depths depths;
    depths.nearMm = std::max(1.0, 0.99 * lo - 1.0);
    depths.farMm = std::max(depths.nearMm + 1.0, 1.01 * hi + 1.0);
    program_.set("uViewProjection", viewProjection(camera, t, depths.nearMm, depths.farMm));
    program_.use();
    gl::setDrawState(true);
    glDepthMask(GL_TRUE);
    for (int i = 0; i < int(plan.layers.size()); ++i) {
        const LayerPlan::Entry& e = plan.layers[std::size_t(i)];
        if (e.kind != LayerKind::Surface)
            continue;
        const Faces& f = faces(*fields[std::size_t(e.field)], e.iso);
        const Vec3 o = eyeInIndex(fields[std::size_t(e.field)]->grid(), camera);
        // Layer 2i: the nearest face a ray enters occupied cells by (the eye on its outer side),
        // layer 2i + 1: the farthest it leaves them by. A perspective camera's rays all cross a
        // plane the same way: the side of the eye decides.
        for (int exit = 0; exit < 2; ++exit) {
            glNamedFramebufferTextureLayer(fbo_.id(), GL_DEPTH_ATTACHMENT, t.proxy.id(), 0,
                                           2 * i + exit);
            glNamedFramebufferDrawBuffer(fbo_.id(), GL_NONE);
            glClearNamedFramebufferfv(fbo_.id(), GL_DEPTH, 0, exit ? &kFarthest : &kNearest);
            glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_.id());
            glViewport(0, 0, t.width, t.height);
            glDepthFunc(exit ? GL_GREATER : GL_LESS);
            if (f.groups.empty())
                continue;
            glBindVertexArray(f.vao.id());
            for (const Faces::Group& g : f.groups) {
                const bool eyeOutside = g.way * (o[g.axis] - g.plane) > 0;
                if (eyeOutside != (exit == 0))
                    continue;
                glDrawArrays(GL_TRIANGLES, g.first, g.count);
            }
        }
    }
    glDepthFunc(GL_LESS);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
    return depths;
}

ExtractionPass::ExtractionPass() : FullscreenPass("extract.frag") {}

void ExtractionPass::run(const FieldSlots& fields, const CameraFrame& camera, const ViewSettings& s,
                         const LayerPlan& plan, LayerTargets& t,
                         const std::optional<ProxyPass::Depths>& proxies) {
    const gl::ShaderProgram& p = program(definesFor(plan, proxies.has_value()));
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
    if (proxies) {
        bindInput(p, "uProxy", t.proxy, kFirstInputUnit + 1);
        p.set("uProxyNearFar", gl::Vec2f{float(proxies->nearMm), float(proxies->farMm)});
    }
    // Column centres: the first and last column sit at kHuMin and kHuMax.
    const double halfColumn = 0.5 * (TransferFunction::kHuMax - TransferFunction::kHuMin) /
                              (TransferFunction::kColumns - 1);
    p.set("uTransferRange", gl::Vec2f{float(TransferFunction::kHuMin - halfColumn),
                                      float(TransferFunction::kHuMax + halfColumn)});
    p.set("uTransferRows", float(rows));
    drawForImageStores(p, t.width, t.height);
}

std::string ExtractionPass::definesFor(const LayerPlan& plan, bool proxies) {
    return shaderDefines(plan) + "#define CV_PROXY " + (proxies ? "1" : "0") + "\n";
}

std::string ExtractionPass::defines(const ViewSettings&, const LayerPlan& plan) const {
    return definesFor(plan, true);
}

void NormalsPass::run(const FieldSlots& fields, const VolumeTexture* smoothCt,
                      const CameraFrame& camera, const ViewSettings& s, const LayerPlan& plan,
                      LayerTargets& t) {
    // Coarse CT: its iso-surfaces' normals from its smooth reconstruction (compiled in only then).
    const bool smooth = s.smoothThickSlices && smoothCt && fields[0]->grid().hasThickSlices();
    const gl::ShaderProgram& p = program(definesFor(plan, smooth));
    bindImageForWriting(gl::kImageNormals, t.normal.id(), GL_RGBA16F);
    bindFields(p, fields);
    setLayerUniforms(p, plan);
    bindInput(p, "uPositions", t.position, kFirstInputUnit);
    if (smooth)
        smoothCt->bindAs(p, "uSmoothCt", kFirstInputUnit + 1);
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
                        const LayerPlan& plan, LayerTargets& t,
                        const std::optional<std::array<int, 4>>& pixels) {
    const gl::ShaderProgram& p = program(defines(s, plan));
    bindImageForWriting(gl::kImageProximity, t.proximity.id(), GL_R32F);
    bindFields(p, fields);
    setLayerUniforms(p, plan);
    setClipUniforms(p, s, camera, plan.noData);
    bindInput(p, "uPositions", t.position, kFirstInputUnit);
    bindInput(p, "uNormals", t.normal, kFirstInputUnit + 1);
    p.set("uMaxDistance", plan.focusSurface >= 0 ? float(s.maxProximityMm) : 0.0f);
    p.set("uStepMm", float(proximityStepMm(fields, plan)));
    drawForImageStores(p, t.width, t.height, pixels);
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

MeshBuffers::MeshBuffers(const Mesh& mesh) : outward_(outwardNormalSign(mesh)) {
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
    program_.set("uViewProjection", viewProjection(c, t, 1.0, 1e5));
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

std::string CompositePass::defines(const ViewSettings& s, const LayerPlan& plan) const {
    return shaderDefines(plan) + "#define CV_INNER_CONTEXT " + (s.innerContext ? "1" : "0") + "\n";
}

void CompositePass::run(const VolumeTexture& ct, const ValueScale& values,
                        const CameraFrame& camera, const ViewSettings& s, const LayerPlan& plan,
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
    if (s.innerContext) {  // docs/RENDERING.md, 7.9
        ct.bind(p, 0);
        p.set("uInnerOpacity", float(std::clamp(s.innerContextOpacity, 0.0, 1.0)));
        // The window in HU, as the volume's values (10.4).
        const double perValue = values.hounsfield ? 1.0 : std::max(values.huPerValue, 1e-9);
        p.set("uInnerWindow", gl::Vec2f{float(s.innerContextWindow / perValue),
                                        float(values.fromHu(s.innerContextLevel))});
    }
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

}  // namespace clearview::render
