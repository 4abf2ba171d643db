// Base of the image-space passes: one fragment program drawn over the viewport with a full-screen
// triangle, into textures attached to the pass's own framebuffer or into a caller's framebuffer.
#pragma once

#include <string>
#include <vector>

#include "render/gl/GlObjects.h"
#include "render/gl/ShaderProgram.h"

namespace cv::render {

class FullscreenPass {
public:
    const gl::ShaderProgram& program() const { return program_; }

protected:
    explicit FullscreenPass(const std::string& fragmentPath);

    // Attaches targets[i] as colour attachment i (0 leaves it unattached, drawing to GL_NONE) and
    // checks completeness. Throws GraphicsError on an incomplete framebuffer.
    void attach(const std::vector<GLuint>& targets);
    void drawInto(GLuint framebuffer, int width, int height) const;
    void drawIntoOwnTargets(int width, int height) const { drawInto(fbo_.id(), width, height); }

    gl::ShaderProgram program_;

private:
    gl::Framebuffer fbo_;
    gl::VertexArray vao_;
};

}  // namespace cv::render
