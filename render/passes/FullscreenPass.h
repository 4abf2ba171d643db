// Base of the image-space passes: one fragment program drawn over the viewport with a full-screen
// triangle, either into the pass's own framebuffer without attachments, the program writing its
// array-texture layers with image stores (drawForImageStores), or into a given framebuffer
// (drawInto: compositing, the debug views). The program is compiled per set of #defines (the
// layer plan, LayerPlan.h: shaderDefines) on first use and kept, so a plan seen before costs no
// compile.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "render/gl/GlObjects.h"
#include "render/gl/ShaderProgram.h"

namespace clearview::render {

// One colour attachment: a layer of a 2D array texture, or nothing (texture 0).
struct Attachment {
    GLuint texture = 0;
    int layer = 0;
};

struct LayerPlan;
struct ViewSettings;

class FullscreenPass {
  public:
    virtual ~FullscreenPass() = default;
    // Builds the program these settings need now rather than at the first frame (a broken shader
    // shows when the renderer is made). Throws GraphicsError.
    void prepare(const ViewSettings& settings, const LayerPlan& plan) {
        program(defines(settings, plan));
    }

  protected:
    explicit FullscreenPass(std::string fragmentPath);

    // What the pass compiles in: the plan (shaderDefines), and what else a pass adds.
    virtual std::string defines(const ViewSettings& settings, const LayerPlan& plan) const;
    // The pass's program built with `defines`. Throws GraphicsError when it does not compile.
    const gl::ShaderProgram& program(const std::string& defines);
    // Draws over width x height pixels of `framebuffer`; only inside `scissor` (x, y, w, h, GL's
    // origin bottom-left) when given. Sets the state it draws with (gl::setDrawState) and leaves
    // it: the caller's SavedGlState (render/gl/GlState.h) puts back what was there before.
    void drawInto(const gl::ShaderProgram& program, GLuint framebuffer, int width, int height,
                  const std::optional<std::array<int, 4>>& scissor = std::nullopt) const;
    // Draws over width x height pixels into a framebuffer without attachments: the program writes
    // its results with image stores, only inside `scissor` (x, y, width, height, origin
    // bottom-left) when given: the scissor test comes before the fragment shader. A memory barrier
    // makes them visible to later passes.
    void drawForImageStores(const gl::ShaderProgram& program, int width, int height,
                            const std::optional<std::array<int, 4>>& scissor = std::nullopt);

  private:
    static constexpr std::size_t kMaxPrograms = 24;  // variants kept per pass

    std::string fragmentPath_;
    std::map<std::string, gl::ShaderProgram> programs_;
    gl::Framebuffer fbo_;
    gl::VertexArray vao_;
};

// Binds layer array `texture` as image unit `unit` for writing in `format`.
void bindImageForWriting(GLuint unit, GLuint texture, GLenum format);

// Attaches colour attachments to `fbo` (0 leaves one unused) and checks completeness.
void attachLayers(GLuint fbo, const std::vector<Attachment>& targets, GLuint depthTexture = 0);

}  // namespace clearview::render
