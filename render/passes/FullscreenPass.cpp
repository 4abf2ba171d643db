#include "render/passes/FullscreenPass.h"

#include "io/data/Error.h"

namespace cv::render {

FullscreenPass::FullscreenPass(const std::string& fragmentPath)
    : program_("fullscreen.vert", fragmentPath),
      fbo_(gl::createFramebuffer()),
      vao_(gl::createVertexArray()) {}

void FullscreenPass::attach(const std::vector<GLuint>& targets) {
    std::vector<GLenum> buffers(targets.size(), GL_NONE);
    for (std::size_t i = 0; i < targets.size(); ++i) {
        glNamedFramebufferTexture(fbo_.id(), GLenum(GL_COLOR_ATTACHMENT0 + i), targets[i], 0);
        if (targets[i]) buffers[i] = GLenum(GL_COLOR_ATTACHMENT0 + i);
    }
    glNamedFramebufferDrawBuffers(fbo_.id(), GLsizei(buffers.size()), buffers.data());
    const GLenum status = glCheckNamedFramebufferStatus(fbo_.id(), GL_DRAW_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        throw GraphicsError("incomplete framebuffer for a render pass (status 0x" +
                            [status] {
                                char b[16];
                                std::snprintf(b, sizeof b, "%x", status);
                                return std::string(b);
                            }() +
                            ")");
}

void FullscreenPass::drawInto(GLuint framebuffer, int width, int height) const {
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
    glViewport(0, 0, width, height);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_CULL_FACE);
    program_.use();
    glBindVertexArray(vao_.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
}

}  // namespace cv::render
