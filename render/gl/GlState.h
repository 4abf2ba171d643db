// The GL state the renderer changes, saved and put back: the renderer draws inside a caller's
// context (the window's, whose QPainter keeps its own state) and leaves that context's
// state as it found it. Every public Renderer call that touches GL holds a SavedGlState; a pass
// sets the state it draws with (setDrawState) and never hand-restores anything.
// Requires a current GL 4.5 core context.
#pragma once

#include <epoxy/gl.h>

#include <array>
#include <optional>

#include "render/gl/ShaderConstants.h"

namespace clearview::render::gl {

// GL_PACK_ALIGNMENT and GL_UNPACK_ALIGNMENT, which uploads and read-backs set for their rows.
class SavedPixelStore {
  public:
    SavedPixelStore() {
        glGetIntegerv(GL_PACK_ALIGNMENT, &pack_);
        glGetIntegerv(GL_UNPACK_ALIGNMENT, &unpack_);
    }
    ~SavedPixelStore() {
        glPixelStorei(GL_PACK_ALIGNMENT, pack_);
        glPixelStorei(GL_UNPACK_ALIGNMENT, unpack_);
    }
    SavedPixelStore(const SavedPixelStore&) = delete;
    SavedPixelStore& operator=(const SavedPixelStore&) = delete;

  private:
    GLint pack_ = 4, unpack_ = 4;
};

// Saves on construction and restores on destruction everything a pass changes:
//   framebuffers: the draw and read bindings, the viewport;
//   per fragment: the scissor test and box, depth test, mask and function, blending (enable per
//     draw buffer, functions, equations), face culling and its face, the stencil test, the
//     colour write mask of every draw buffer, the clear colour;
//   the program and the vertex array in use;
//   textures: the active unit and the 2D, 2D array and 3D bindings of units
//     0..kTextureUnitCount - 1 (the fields' and the pass inputs'), the image units
//     0..kImageUnitCount - 1;
//   the pixel store alignments (SavedPixelStore).
// A saved texture, program or vertex array that is gone by the end (deleted meanwhile) is
// restored as 0, which GL itself would have bound.
class SavedGlState {
  public:
    SavedGlState();
    ~SavedGlState();
    SavedGlState(const SavedGlState&) = delete;
    SavedGlState& operator=(const SavedGlState&) = delete;

  private:
    static constexpr int kDrawBuffers = 8;  // GL 4.5's minimum of GL_MAX_DRAW_BUFFERS
    static constexpr GLenum kTextureTargets[3] = {GL_TEXTURE_2D, GL_TEXTURE_2D_ARRAY,
                                                  GL_TEXTURE_3D};
    static constexpr GLenum kTextureBindings[3] = {
        GL_TEXTURE_BINDING_2D, GL_TEXTURE_BINDING_2D_ARRAY, GL_TEXTURE_BINDING_3D};
    struct ImageUnit {
        GLint name = 0, level = 0, layered = 0, layer = 0, access = GL_READ_ONLY, format = GL_R8;
    };

    SavedPixelStore pixelStore_;
    GLint drawFramebuffer_ = 0, readFramebuffer_ = 0;
    std::array<GLint, 4> viewport_{}, scissorBox_{};
    GLboolean scissorTest_ = GL_FALSE, depthTest_ = GL_FALSE, depthMask_ = GL_TRUE;
    GLboolean cullFace_ = GL_FALSE, stencilTest_ = GL_FALSE;
    GLint depthFunc_ = GL_LESS, cullFaceMode_ = GL_BACK;
    std::array<GLboolean, kDrawBuffers> blend_{};
    GLint blendSrcRgb_ = GL_ONE, blendDstRgb_ = GL_ZERO, blendSrcAlpha_ = GL_ONE,
          blendDstAlpha_ = GL_ZERO;
    GLint blendEquationRgb_ = GL_FUNC_ADD, blendEquationAlpha_ = GL_FUNC_ADD;
    std::array<std::array<GLboolean, 4>, kDrawBuffers> colorMask_{};
    std::array<GLfloat, 4> clearColor_{};
    GLint program_ = 0, vertexArray_ = 0, activeTexture_ = GL_TEXTURE0;
    std::array<std::array<GLint, 3>, kTextureUnitCount> textures_{};
    std::array<ImageUnit, kImageUnitCount> images_{};
};

// The fixed-function state a pass draws with, whatever the caller left: no blending, face
// culling or stencil test, every colour channel written; the depth test (GL_LESS, writing depth)
// only with `depthTest`; the scissor test only inside `scissor` (x, y, w, h, origin
// bottom-left) when given. Under a SavedGlState, which puts the caller's state back.
void setDrawState(bool depthTest, const std::optional<std::array<int, 4>>& scissor = std::nullopt);

// Inline definitions: cv_render's sources are listed in render/CMakeLists.txt; this header
// carries its own.

inline SavedGlState::SavedGlState() {
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &drawFramebuffer_);
    glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &readFramebuffer_);
    glGetIntegerv(GL_VIEWPORT, viewport_.data());
    scissorTest_ = glIsEnabled(GL_SCISSOR_TEST);
    glGetIntegerv(GL_SCISSOR_BOX, scissorBox_.data());
    depthTest_ = glIsEnabled(GL_DEPTH_TEST);
    glGetBooleanv(GL_DEPTH_WRITEMASK, &depthMask_);
    glGetIntegerv(GL_DEPTH_FUNC, &depthFunc_);
    cullFace_ = glIsEnabled(GL_CULL_FACE);
    glGetIntegerv(GL_CULL_FACE_MODE, &cullFaceMode_);
    stencilTest_ = glIsEnabled(GL_STENCIL_TEST);
    for (int i = 0; i < kDrawBuffers; ++i) {
        blend_[std::size_t(i)] = glIsEnabledi(GL_BLEND, GLuint(i));
        glGetBooleani_v(GL_COLOR_WRITEMASK, GLuint(i), colorMask_[std::size_t(i)].data());
    }
    glGetIntegerv(GL_BLEND_SRC_RGB, &blendSrcRgb_);
    glGetIntegerv(GL_BLEND_DST_RGB, &blendDstRgb_);
    glGetIntegerv(GL_BLEND_SRC_ALPHA, &blendSrcAlpha_);
    glGetIntegerv(GL_BLEND_DST_ALPHA, &blendDstAlpha_);
    glGetIntegerv(GL_BLEND_EQUATION_RGB, &blendEquationRgb_);
    glGetIntegerv(GL_BLEND_EQUATION_ALPHA, &blendEquationAlpha_);
    glGetFloatv(GL_COLOR_CLEAR_VALUE, clearColor_.data());
    glGetIntegerv(GL_CURRENT_PROGRAM, &program_);
    glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &vertexArray_);
    glGetIntegerv(GL_ACTIVE_TEXTURE, &activeTexture_);
    for (int u = 0; u < kTextureUnitCount; ++u) {
        glActiveTexture(GLenum(GL_TEXTURE0 + u));
        for (std::size_t t = 0; t < 3; ++t)
            glGetIntegerv(kTextureBindings[t], &textures_[std::size_t(u)][t]);
    }
    glActiveTexture(GLenum(activeTexture_));
    for (int u = 0; u < kImageUnitCount; ++u) {
        ImageUnit& i = images_[std::size_t(u)];
        glGetIntegeri_v(GL_IMAGE_BINDING_NAME, GLuint(u), &i.name);
        glGetIntegeri_v(GL_IMAGE_BINDING_LEVEL, GLuint(u), &i.level);
        glGetIntegeri_v(GL_IMAGE_BINDING_LAYERED, GLuint(u), &i.layered);
        glGetIntegeri_v(GL_IMAGE_BINDING_LAYER, GLuint(u), &i.layer);
        glGetIntegeri_v(GL_IMAGE_BINDING_ACCESS, GLuint(u), &i.access);
        glGetIntegeri_v(GL_IMAGE_BINDING_FORMAT, GLuint(u), &i.format);
    }
}

inline SavedGlState::~SavedGlState() {
    auto enable = [](GLenum cap, GLboolean on) { on ? glEnable(cap) : glDisable(cap); };
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(drawFramebuffer_));
    glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(readFramebuffer_));
    glViewport(viewport_[0], viewport_[1], viewport_[2], viewport_[3]);
    enable(GL_SCISSOR_TEST, scissorTest_);
    glScissor(scissorBox_[0], scissorBox_[1], scissorBox_[2], scissorBox_[3]);
    enable(GL_DEPTH_TEST, depthTest_);
    glDepthMask(depthMask_);
    glDepthFunc(GLenum(depthFunc_));
    enable(GL_CULL_FACE, cullFace_);
    glCullFace(GLenum(cullFaceMode_));
    enable(GL_STENCIL_TEST, stencilTest_);
    for (int i = 0; i < kDrawBuffers; ++i) {
        blend_[std::size_t(i)] ? glEnablei(GL_BLEND, GLuint(i)) : glDisablei(GL_BLEND, GLuint(i));
        const auto& m = colorMask_[std::size_t(i)];
        glColorMaski(GLuint(i), m[0], m[1], m[2], m[3]);
    }
    glBlendFuncSeparate(GLenum(blendSrcRgb_), GLenum(blendDstRgb_), GLenum(blendSrcAlpha_),
                        GLenum(blendDstAlpha_));
    glBlendEquationSeparate(GLenum(blendEquationRgb_), GLenum(blendEquationAlpha_));
    glClearColor(clearColor_[0], clearColor_[1], clearColor_[2], clearColor_[3]);
    glUseProgram(program_ && glIsProgram(GLuint(program_)) ? GLuint(program_) : 0);
    glBindVertexArray(vertexArray_ && glIsVertexArray(GLuint(vertexArray_)) ? GLuint(vertexArray_)
                                                                            : 0);
    for (int u = 0; u < kTextureUnitCount; ++u) {
        glActiveTexture(GLenum(GL_TEXTURE0 + u));
        for (std::size_t t = 0; t < 3; ++t) {
            const GLuint name = GLuint(textures_[std::size_t(u)][t]);
            glBindTexture(kTextureTargets[t], name && glIsTexture(name) ? name : 0);
        }
    }
    glActiveTexture(GLenum(activeTexture_));
    for (int u = 0; u < kImageUnitCount; ++u) {
        const ImageUnit& i = images_[std::size_t(u)];
        const GLuint name = i.name && glIsTexture(GLuint(i.name)) ? GLuint(i.name) : 0;
        glBindImageTexture(GLuint(u), name, i.level, GLboolean(i.layered), i.layer,
                           GLenum(i.access), GLenum(i.format));
    }
}

inline void setDrawState(bool depthTest, const std::optional<std::array<int, 4>>& scissor) {
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDisable(GL_STENCIL_TEST);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    if (depthTest) {
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        glDepthMask(GL_TRUE);
    } else {
        glDisable(GL_DEPTH_TEST);
    }
    if (scissor) {
        glEnable(GL_SCISSOR_TEST);
        glScissor((*scissor)[0], (*scissor)[1], (*scissor)[2], (*scissor)[3]);
    } else {
        glDisable(GL_SCISSOR_TEST);
    }
}

}  // namespace clearview::render::gl
