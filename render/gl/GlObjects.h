// RAII owners for OpenGL objects (textures, buffers, framebuffers, vertex arrays, queries,
// programs and shaders), so that no pass leaks a name when it throws or is rebuilt. The state a
// pass changes is saved and restored by render/gl/GlState.h. Requires a current GL 4.5 core
// context whenever one is created or destroyed.
#pragma once

#include <epoxy/gl.h>

#include <string>
#include <utility>

#include "core/Error.h"

namespace clearview::render::gl {

// Before a w x h image is allocated (a framebuffer's texture, the layers' arrays): throws
// GraphicsError unless it fits this GPU's textures (GL_MAX_TEXTURE_SIZE a side), then clears the
// GL error flags, so that a GL_OUT_OF_MEMORY read after the allocation is the allocation's own.
inline void requireImageSize(int w, int h) {
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
    if (w < 1 || h < 1 || w > maxSize || h > maxSize)
        throw GraphicsError("image size " + std::to_string(w) + "x" + std::to_string(h) +
                            " is outside this GPU's limit of " + std::to_string(maxSize) +
                            " pixels a side");
    while (glGetError() != GL_NO_ERROR) {
    }
}

template <void (*Delete)(GLuint)>
class Handle {
  public:
    Handle() = default;
    explicit Handle(GLuint id) : id_(id) {}
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
    Handle& operator=(Handle&& o) noexcept {
        if (this != &o) {
            reset();
            id_ = std::exchange(o.id_, 0);
        }
        return *this;
    }
    ~Handle() { reset(); }

    GLuint id() const { return id_; }
    explicit operator bool() const { return id_ != 0; }
    void reset() {
        if (id_)
            Delete(id_);
        id_ = 0;
    }

  private:
    GLuint id_ = 0;
};

inline void deleteTexture(GLuint id) {
    glDeleteTextures(1, &id);
}
inline void deleteBuffer(GLuint id) {
    glDeleteBuffers(1, &id);
}
inline void deleteFramebuffer(GLuint id) {
    glDeleteFramebuffers(1, &id);
}
inline void deleteVertexArray(GLuint id) {
    glDeleteVertexArrays(1, &id);
}
inline void deleteQuery(GLuint id) {
    glDeleteQueries(1, &id);
}
inline void deleteProgram(GLuint id) {
    glDeleteProgram(id);
}
inline void deleteShader(GLuint id) {
    glDeleteShader(id);
}

using Texture = Handle<deleteTexture>;
using Buffer = Handle<deleteBuffer>;
using Framebuffer = Handle<deleteFramebuffer>;
using VertexArray = Handle<deleteVertexArray>;
using Query = Handle<deleteQuery>;
using ProgramHandle = Handle<deleteProgram>;
using ShaderHandle = Handle<deleteShader>;

inline Texture createTexture(GLenum target) {
    GLuint id = 0;
    glCreateTextures(target, 1, &id);
    return Texture(id);
}
// A buffer holding `bytes` bytes of `data`, immutable (glNamedBufferStorage with no flags).
inline Buffer createBuffer(GLsizeiptr bytes, const void* data) {
    GLuint id = 0;
    glCreateBuffers(1, &id);
    glNamedBufferStorage(id, bytes, data, 0);
    return Buffer(id);
}
inline Framebuffer createFramebuffer() {
    GLuint id = 0;
    glCreateFramebuffers(1, &id);
    return Framebuffer(id);
}
inline VertexArray createVertexArray() {
    GLuint id = 0;
    glCreateVertexArrays(1, &id);
    return VertexArray(id);
}
inline Query createQuery(GLenum target) {
    GLuint id = 0;
    glCreateQueries(target, 1, &id);
    return Query(id);
}

}  // namespace clearview::render::gl
