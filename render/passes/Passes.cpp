#include "render/passes/Passes.h"

#include <algorithm>
#include <string>

namespace cv::render {

namespace {

std::string indexed(const char* name, int i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

gl::Texture uploadLut(const reference::Lut& lut) {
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

// Binds texture array `name[i]` of every layer slot to consecutive units from `firstUnit`;
// slots without a layer get texture 0 (never read: the shaders test uLayerCount).
void bindLayerTextures(const gl::ShaderProgram& p, const char* name,
                       const std::array<gl::Texture, LayerTargets::kMax>& textures, int firstUnit) {
    for (int i = 0; i < LayerTargets::kMax; ++i) {
        glBindTextureUnit(GLuint(firstUnit + i), textures[i].id());
        p.set(indexed(name, i).c_str(), firstUnit + i);
    }
}

}  // namespace

void setCameraUniforms(const gl::ShaderProgram& p, const CameraFrame& c) {
    p.set("uEye", c.eye);
    p.set("uForward", c.forward);
    p.set("uRight", c.right);
    p.set("uUp", c.up);
    glProgramUniform2f(p.id(), p.location("uTanHalf"), float(c.tanHalfX), float(c.tanHalfY));
}

void ExtractionPass::run(const VolumeTexture& volume, const CameraFrame& camera,
                         const ViewSettings& s, LayerTargets& t) {
    std::vector<GLuint> outs(2 * LayerTargets::kMax, 0);
    for (int i = 0; i < t.layers; ++i) {
        outs[std::size_t(i)] = t.position[i].id();
        outs[std::size_t(LayerTargets::kMax + i)] = t.normal[i].id();
    }
    attach(outs);
    volume.bind(program_, 0);
    setCameraUniforms(program_, camera);
    program_.set("uLayerCount", t.layers);
    for (int i = 0; i < t.layers; ++i) program_.set(indexed("uIso", i).c_str(), float(s.layers[i].isoHu));
    program_.set("uStepVoxels", float(s.stepVoxels));
    volume.bindBricks(program_, 1);
    program_.set("uSkipEmpty", s.emptySpaceSkipping ? 1 : 0);
    drawIntoOwnTargets(t.width, t.height);
}

void CurvaturePass::run(LayerTargets& t) {
    std::vector<GLuint> outs(LayerTargets::kMax, 0);
    for (int i = 0; i < t.layers; ++i) outs[std::size_t(i)] = t.curvature[i].id();
    attach(outs);
    program_.set("uLayerCount", t.layers);
    bindLayerTextures(program_, "uNormal", t.normal, 0);
    drawIntoOwnTargets(t.width, t.height);
}

void ProximityPass::run(const VolumeTexture& volume, const ViewSettings& s, LayerTargets& t) {
    std::vector<GLuint> outs(LayerTargets::kMax, 0);
    for (int i = 0; i < t.layers; ++i) outs[std::size_t(i)] = t.proximity[i].id();
    attach(outs);
    volume.bind(program_, 0);
    bindLayerTextures(program_, "uPosition", t.position, 1);
    bindLayerTextures(program_, "uNormal", t.normal, 1 + LayerTargets::kMax);
    program_.set("uLayerCount", t.layers);
    for (int i = 0; i < LayerTargets::kMax; ++i)
        program_.set(indexed("uIsContext", i).c_str(),
                     i < t.layers && s.layers[i].role == LayerRole::Context ? 1 : 0);
    const int focus = s.focusLayerIndex();
    program_.set("uFocusIso", float(focus >= 0 ? s.layers[focus].isoHu : 1e9));
    program_.set("uMaxDistance", float(s.maxProximityMm));
    const Vec3 sp = volume.grid().spacing;
    program_.set("uStepMm", float(0.5 * std::min({sp.x, sp.y, sp.z})));
    drawIntoOwnTargets(t.width, t.height);
}

CompositePass::CompositePass(const Luts& luts)
    : FullscreenPass("composite.frag"), lutSkin_(uploadLut(luts.skin)), lutBone_(uploadLut(luts.bone)) {}

void CompositePass::run(const CameraFrame& camera, const ViewSettings& s, const LayerTargets& t,
                        GLuint framebuffer) {
    const gl::ShaderProgram& p = program_;
    const int kMax = LayerTargets::kMax;
    bindLayerTextures(p, "uPosition", t.position, 0);
    bindLayerTextures(p, "uNormal", t.normal, kMax);
    bindLayerTextures(p, "uCurvature", t.curvature, 2 * kMax);
    bindLayerTextures(p, "uProximity", t.proximity, 3 * kMax);
    glBindTextureUnit(GLuint(4 * kMax), lutSkin_.id());
    glBindTextureUnit(GLuint(4 * kMax + 1), lutBone_.id());
    p.set("uLutSkin", 4 * kMax);
    p.set("uLutBone", 4 * kMax + 1);

    p.set("uLayerCount", t.layers);
    for (int i = 0; i < t.layers; ++i) {
        const Layer& l = s.layers[i];
        p.set(indexed("uIsFocus", i).c_str(), l.role == LayerRole::Focus ? 1 : 0);
        p.set(indexed("uShader", i).c_str(), int(l.shader));
        p.set(indexed("uAlbedo", i).c_str(), Vec3{l.color[0], l.color[1], l.color[2]});
    }
    p.set("uAmbient", float(s.ambient));
    p.set("uEye", camera.eye);
    p.set("uLightOffset", s.lightOffsetMm);
    p.set("uHasFocusPoint", s.hasFocusPoint ? 1 : 0);
    p.set("uFocusPoint", s.focusPoint);
    p.set("uRadius", float(std::max(s.radiusMm, 1e-3)));
    p.set("uContextWeight", float(s.contextWeight));
    p.set("uImportance", int(s.importance));
    p.set("uDistanceScale", float(std::max(s.distanceScaleMm, 1e-3)));
    p.set("uBorder", float(s.border));
    const float a = s.transparentBackground ? 0.0f : 1.0f;
    glProgramUniform4f(p.id(), p.location("uBackground"), s.background[0] * a, s.background[1] * a,
                       s.background[2] * a, a);
    p.set("uDebugView", int(s.debugView));
    p.set("uDebugLayer", s.debugLayer);
    drawInto(framebuffer, t.width, t.height);
}

}  // namespace cv::render
