// Base of the image-space passes: one fragment program drawn over the viewport with a full-screen
// triangle, into array-texture layers attached to the pass's own framebuffer or into a caller's
// framebuffer.
#pragma once

#include <string>
#include <vector>

#include "render/gl/GlObjects.h"
#include "render/gl/ShaderProgram.h"

namespace cv::render {

// One colour attachment: a layer of a 2D array texture, or nothing (texture 0).
struct Attachment {
    GLuint texture = 0;
    int layer = 0;
};

class FullscreenPass {
public:
    const gl::ShaderProgram& program() const { return program_; }

protected:
    explicit FullscreenPass(const std::string& fragmentPath);

    // Attaches targets[i] as colour attachment i and checks completeness. Throws GraphicsError on
    // an incomplete framebuffer.
    void attach(const std::vector<Attachment>& targets);
    void drawInto(GLuint framebuffer, int width, int height) const;
    void drawIntoOwnTargets(int width, int height) const { drawInto(fbo_.id(), width, height); }
    // Draws over width x height pixels into a framebuffer without attachments: the program writes
    // its results with image stores. A memory barrier makes them visible to later passes.
    void drawForImageStores(int width, int height);

    gl::ShaderProgram program_;

private:
    gl::Framebuffer fbo_;
    gl::VertexArray vao_;
};

// Binds layer array `texture` as image unit `unit` for writing in `format`.
void bindImageForWriting(GLuint unit, GLuint texture, GLenum format);

// Attaches colour attachments to `fbo` (0 leaves one unused) and checks completeness.
void attachLayers(GLuint fbo, const std::vector<Attachment>& targets, GLuint depthTexture = 0);

}  // namespace cv::render
