#include "render/passes/FullscreenPass.h"

#include <cstdio>

#include "core/Error.h"
#include "render/gl/GlState.h"
#include "render/passes/LayerPlan.h"

namespace clearview::render {

void attachLayers(GLuint fbo, const std::vector<Attachment>& targets, GLuint depthTexture) {
    GLint maxBuffers = 0;
    glGetIntegerv(GL_MAX_DRAW_BUFFERS, &maxBuffers);
    if (int(targets.size()) > maxBuffers)
        throw GraphicsError("a pass needs " + std::to_string(targets.size()) +
                            " render targets; this GPU draws to " + std::to_string(maxBuffers));
    std::vector<GLenum> buffers(targets.size(), GL_NONE);
    for (std::size_t i = 0; i < targets.size(); ++i) {
        const GLenum point = GLenum(GL_COLOR_ATTACHMENT0 + i);
        if (targets[i].texture) {
            glNamedFramebufferTextureLayer(fbo, point, targets[i].texture, 0, targets[i].layer);
            buffers[i] = point;
        } else {
            glNamedFramebufferTexture(fbo, point, 0, 0);
        }
    }
    glNamedFramebufferTexture(fbo, GL_DEPTH_ATTACHMENT, depthTexture, 0);
    if (buffers.empty()) {
        glNamedFramebufferDrawBuffer(fbo, GL_NONE);
    } else {
        glNamedFramebufferDrawBuffers(fbo, GLsizei(buffers.size()), buffers.data());
    }
    const GLenum status = glCheckNamedFramebufferStatus(fbo, GL_DRAW_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        char code[16];
        std::snprintf(code, sizeof code, "%x", status);
        throw GraphicsError(std::string("incomplete framebuffer for a render pass (status 0x") +
                            code + ")");
    }
}

FullscreenPass::FullscreenPass(std::string fragmentPath)
    : fragmentPath_(std::move(fragmentPath)),
      fbo_(gl::createFramebuffer()),
      vao_(gl::createVertexArray()) {}

std::string FullscreenPass::defines(const ViewSettings&, const LayerPlan& plan) const {
    return shaderDefines(plan);
}

const gl::ShaderProgram& FullscreenPass::program(const std::string& defines) {
    if (const auto it = programs_.find(defines); it != programs_.end())
        return it->second;
    gl::ShaderProgram built("fullscreen.vert", fragmentPath_, defines);
    if (programs_.size() >= kMaxPrograms)
        programs_.clear();
    return programs_.emplace(defines, std::move(built)).first->second;
}

void bindImageForWriting(GLuint unit, GLuint texture, GLenum format) {
    glBindImageTexture(unit, texture, 0, GL_TRUE, 0, GL_WRITE_ONLY, format);
}

void FullscreenPass::drawForImageStores(const gl::ShaderProgram& program, int width, int height,
                                        const std::optional<std::array<int, 4>>& scissor) {
    glNamedFramebufferParameteri(fbo_.id(), GL_FRAMEBUFFER_DEFAULT_WIDTH, width);
    glNamedFramebufferParameteri(fbo_.id(), GL_FRAMEBUFFER_DEFAULT_HEIGHT, height);
    attachLayers(fbo_.id(), {});
    drawInto(program, fbo_.id(), width, height, scissor);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                    GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
}

void FullscreenPass::drawInto(const gl::ShaderProgram& program, GLuint framebuffer, int width,
                              int height, const std::optional<std::array<int, 4>>& scissor) const {
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
    glViewport(0, 0, width, height);
    gl::setDrawState(false, scissor);
    program.use();
    glBindVertexArray(vao_.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

}  // namespace clearview::render
