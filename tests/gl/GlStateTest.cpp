// The renderer leaves a caller's GL state as it found it (render/gl/GlState.h): a context set up
// the way no pass wants it (scissor, depth, blending, culling, stencil, masks, bound program,
// vertex array, textures, image units, pixel store) goes through every Renderer call that
// touches GL, and every piece of that state reads back the same. The picture drawn under that
// state is the picture drawn under GL's defaults.
#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include <map>
#include <string>
#include <vector>

#include "GlTestEnvironment.h"
#include "Phantom.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "render/gl/GlObjects.h"
#include "render/gl/ShaderConstants.h"
#include "render/gl/ShaderProgram.h"

namespace clearview::test {
namespace {

constexpr int kW = 96, kH = 72;
constexpr int kDrawBuffers = 8;

// Every piece of state SavedGlState promises to keep, read with GL's own queries, by name.
using GlStateSnapshot = std::map<std::string, std::vector<double>>;

GlStateSnapshot readState() {
    GlStateSnapshot s;
    auto ints = [&](const std::string& name, GLenum what, int n = 1) {
        std::vector<GLint> v(static_cast<std::size_t>(std::max(n, 4)));
        glGetIntegerv(what, v.data());
        s[name].assign(v.begin(), v.begin() + n);
    };
    auto floats = [&](const std::string& name, GLenum what, int n) {
        std::vector<GLfloat> v(static_cast<std::size_t>(n));
        glGetFloatv(what, v.data());
        s[name].assign(v.begin(), v.end());
    };
    auto enabled = [&](const std::string& name, GLenum cap) {
        s[name] = {double(glIsEnabled(cap))};
    };
    ints("draw framebuffer", GL_DRAW_FRAMEBUFFER_BINDING);
    ints("read framebuffer", GL_READ_FRAMEBUFFER_BINDING);
    ints("viewport", GL_VIEWPORT, 4);
    enabled("scissor test", GL_SCISSOR_TEST);
    ints("scissor box", GL_SCISSOR_BOX, 4);
    enabled("depth test", GL_DEPTH_TEST);
    ints("depth mask", GL_DEPTH_WRITEMASK);
    ints("depth func", GL_DEPTH_FUNC);
    enabled("cull face", GL_CULL_FACE);
    ints("cull face mode", GL_CULL_FACE_MODE);
    enabled("stencil test", GL_STENCIL_TEST);
    for (int i = 0; i < kDrawBuffers; ++i) {
        s["blend " + std::to_string(i)] = {double(glIsEnabledi(GL_BLEND, GLuint(i)))};
        GLboolean m[4];
        glGetBooleani_v(GL_COLOR_WRITEMASK, GLuint(i), m);
        s["colour mask " + std::to_string(i)] = {double(m[0]), double(m[1]), double(m[2]),
                                                 double(m[3])};
    }
    ints("blend src rgb", GL_BLEND_SRC_RGB);
    ints("blend dst rgb", GL_BLEND_DST_RGB);
    ints("blend src alpha", GL_BLEND_SRC_ALPHA);
    ints("blend dst alpha", GL_BLEND_DST_ALPHA);
    ints("blend equation rgb", GL_BLEND_EQUATION_RGB);
    ints("blend equation alpha", GL_BLEND_EQUATION_ALPHA);
    floats("clear colour", GL_COLOR_CLEAR_VALUE, 4);
    ints("program", GL_CURRENT_PROGRAM);
    ints("vertex array", GL_VERTEX_ARRAY_BINDING);
    ints("active texture", GL_ACTIVE_TEXTURE);
    ints("pack alignment", GL_PACK_ALIGNMENT);
    ints("unpack alignment", GL_UNPACK_ALIGNMENT);
    GLint active = 0;
    glGetIntegerv(GL_ACTIVE_TEXTURE, &active);
    for (int u = 0; u < render::gl::kTextureUnitCount; ++u) {
        glActiveTexture(GLenum(GL_TEXTURE0 + u));
        const std::string unit = " on unit " + std::to_string(u);
        ints("2D texture" + unit, GL_TEXTURE_BINDING_2D);
        ints("2D array texture" + unit, GL_TEXTURE_BINDING_2D_ARRAY);
        ints("3D texture" + unit, GL_TEXTURE_BINDING_3D);
    }
    glActiveTexture(GLenum(active));
    for (int u = 0; u < render::gl::kImageUnitCount; ++u) {
        std::vector<double>& v = s["image unit " + std::to_string(u)];
        for (GLenum what :
             {GL_IMAGE_BINDING_NAME, GL_IMAGE_BINDING_LEVEL, GL_IMAGE_BINDING_LAYERED,
              GL_IMAGE_BINDING_LAYER, GL_IMAGE_BINDING_ACCESS, GL_IMAGE_BINDING_FORMAT}) {
            GLint x = 0;
            glGetIntegeri_v(what, GLuint(u), &x);
            v.push_back(x);
        }
    }
    return s;
}

void expectSameState(const GlStateSnapshot& before, const std::string& call) {
    const GlStateSnapshot after = readState();
    for (const auto& [name, value] : before)
        EXPECT_EQ(after.at(name), value) << call << " changed the " << name;
}

// What a widget toolkit might have left: nothing as GL's defaults or as the passes draw.
struct HostileState {
    render::OffscreenTarget caller{kW, kH}, callerRead{8, 8};
    render::gl::Texture texture2d, texture3d, textureArray, image;
    render::gl::VertexArray vao = render::gl::createVertexArray();
    render::gl::ShaderProgram program;

    HostileState()
        : program("fullscreen.vert",
                  render::gl::preprocessShaderText("caller.frag",
                                                   "#version 450 core\nout vec4 o;\n"
                                                   "void main() { o = vec4(1); }\n")) {
        texture2d = render::gl::createTexture(GL_TEXTURE_2D);
        glTextureStorage2D(texture2d.id(), 1, GL_RGBA8, 4, 4);
        texture3d = render::gl::createTexture(GL_TEXTURE_3D);
        glTextureStorage3D(texture3d.id(), 1, GL_R8, 4, 4, 4);
        textureArray = render::gl::createTexture(GL_TEXTURE_2D_ARRAY);
        glTextureStorage3D(textureArray.id(), 1, GL_RGBA8, 4, 4, 2);
        image = render::gl::createTexture(GL_TEXTURE_2D_ARRAY);
        glTextureStorage3D(image.id(), 1, GL_R32F, 4, 4, 3);
    }

    void apply() {
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, caller.framebuffer());
        glBindFramebuffer(GL_READ_FRAMEBUFFER, callerRead.framebuffer());
        glViewport(3, 4, 50, 40);
        glEnable(GL_SCISSOR_TEST);
        glScissor(1, 2, 10, 12);
        glEnable(GL_DEPTH_TEST);
        glDepthMask(GL_FALSE);
        glDepthFunc(GL_GREATER);
        glEnable(GL_CULL_FACE);
        glCullFace(GL_FRONT_AND_BACK);
        glEnable(GL_STENCIL_TEST);
        glEnablei(GL_BLEND, 0);
        glEnablei(GL_BLEND, 1);
        glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_DST_ALPHA);
        glBlendEquationSeparate(GL_FUNC_SUBTRACT, GL_MAX);
        glColorMaski(0, GL_TRUE, GL_FALSE, GL_TRUE, GL_FALSE);
        glColorMaski(1, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        glClearColor(0.3f, 0.2f, 0.1f, 0.5f);
        program.use();
        glBindVertexArray(vao.id());
        glBindTextureUnit(0, texture2d.id());
        glBindTextureUnit(3, texture3d.id());
        glBindTextureUnit(GLuint(render::gl::kFirstInputUnit), textureArray.id());
        glBindTextureUnit(GLuint(render::gl::kTextureUnitCount - 1), texture2d.id());
        glBindImageTexture(2, image.id(), 0, GL_FALSE, 1, GL_READ_ONLY, GL_R32F);
        glActiveTexture(GL_TEXTURE5);
        glPixelStorei(GL_PACK_ALIGNMENT, 8);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 2);
    }
};

// GL's defaults, as a fresh context has them.
void applyDefaults() {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_DEPTH_TEST);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glDisable(GL_STENCIL_TEST);
    glDisable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ZERO);
    glBlendEquation(GL_FUNC_ADD);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glClearColor(0, 0, 0, 0);
    glUseProgram(0);
    glBindVertexArray(0);
    for (int u = 0; u < render::gl::kTextureUnitCount; ++u) {
        glActiveTexture(GLenum(GL_TEXTURE0 + u));
        for (GLenum target : {GL_TEXTURE_2D, GL_TEXTURE_2D_ARRAY, GL_TEXTURE_3D})
            glBindTexture(target, 0);
    }
    glActiveTexture(GL_TEXTURE0);
    for (int u = 0; u < render::gl::kImageUnitCount; ++u)
        glBindImageTexture(GLuint(u), 0, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
}

// A sphere mesh in LPS mm with outward normals.
Mesh sphereMesh(Vec3 centre, double radius) {
    Mesh m;
    const int rings = 10, segments = 16;
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const double th = 3.14159265358979 * r / rings,
                         ph = 2 * 3.14159265358979 * s / segments;
            const Vec3 n{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
            m.vertices.push_back(centre + radius * n);
            m.normals.push_back(n);
        }
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const uint32_t a = uint32_t(r * segments + s),
                           b = uint32_t(r * segments + (s + 1) % segments);
            const uint32_t c = a + uint32_t(segments), d = b + uint32_t(segments);
            m.triangles.push_back({a, c, b});
            m.triangles.push_back({b, c, d});
        }
    return m;
}

class RendererGlState : public ::testing::Test {
  protected:
    void SetUp() override {
        REQUIRE_GL();
        phantom = makeBallPhantom();
        mesh = sphereMesh(phantom.centre + Vec3{3, 0, -2}, 5);
        transfer.name = "test soft tissue";
        transfer.points = {{-600, {0.8f, 0.5f, 0.4f}, 0.0f}, {-200, {0.9f, 0.6f, 0.5f}, 0.02f}};
    }
    void TearDown() override { applyDefaults(); }

    // Every pass: a volume context over a CT skin, the CT's bone and a mesh as focus, distance
    // importance (the proximity pass), a crop box and a clip plane, the hotspot.
    render::ViewSettings everything() const {
        render::ViewSettings s = render::skinBonePreset();
        s.layers[1].isoHu = 350;
        render::Layer volume;
        volume.source = render::LayerSource::Volume;
        volume.transferFunction = transfer.name;
        render::Layer m;
        m.role = render::LayerRole::Focus;
        m.source = render::LayerSource::Mesh;
        m.meshPath = "sphere";
        m.shader = render::SurfaceShader::Gooch;
        s.layers = {volume, s.layers[0], s.layers[1], m};
        s.importance = render::ImportanceMode::Distance;
        s.cropLps =
            render::CropBox{phantom.centre - Vec3{14, 14, 14}, phantom.centre + Vec3{14, 14, 14}};
        s.clipPlanes = {{phantom.centre + Vec3{0, 0, 9}, {0, 0, -1}}};
        s.hasFocusPoint = true;
        s.focusPoint = phantom.centre - Vec3{0, phantom.outerRadius, 0};
        s.radiusMm = 8;
        return s;
    }

    std::unique_ptr<render::Renderer> makeRenderer() const {
        auto r = std::make_unique<render::Renderer>();
        r->setVolume(phantom.volume);
        r->setMesh(render::DataKey::mesh("sphere"), mesh);
        r->setTransferFunction(transfer.name, transfer);
        r->setViewport(kW, kH);
        r->setSettings(everything());
        return r;
    }

    BallPhantom phantom;
    Mesh mesh;
    render::TransferFunction transfer;
};

TEST_F(RendererGlState, EveryCallLeavesTheCallersStateAsItFoundIt) {
    HostileState hostile;
    hostile.apply();
    const GlStateSnapshot before = readState();
    ASSERT_EQ(before.at("depth mask"),
              std::vector<double>{0});  // the state is really not GL's default
    ASSERT_EQ(before.at("scissor test"), std::vector<double>{1});

    const std::unique_ptr<render::Renderer> r = makeRenderer();
    expectSameState(before, "making the renderer and giving it data");
    r->render(hostile.caller.framebuffer());
    expectSameState(before, "render (every pass)");
    render::ViewSettings moved = everything();
    moved.focusPoint = moved.focusPoint + Vec3{2, 0, 1};
    r->setSettings(moved);
    r->render(hostile.caller.framebuffer(), kW / 2, kH / 2);
    expectSameState(before, "render (the hotspot's footprint, scaled output)");
    (void)r->focusHitAt(kW / 2, kH / 2);
    expectSameState(before, "focusHitAt");
    (void)r->hotspotAt(kW / 2, kH / 2);
    expectSameState(before, "hotspotAt");
    (void)r->probe(kW / 2, kH / 2);
    expectSameState(before, "probe");
    (void)r->renderImage();
    expectSameState(before, "renderImage");
    moved.debugView = render::DebugView::Curvature;
    r->setSettings(moved);
    r->render(hostile.caller.framebuffer());
    expectSameState(before, "render (a debug view)");
    r->setVolume(phantom.volume);
    r->setMesh(render::DataKey::mesh("sphere"), mesh);
    expectSameState(before, "setVolume and setMesh");
    render::Renderer empty;
    empty.render(hostile.caller.framebuffer());
    expectSameState(before, "render without a volume");
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

TEST_F(RendererGlState, TheCallersStateDoesNotChangeThePicture) {
    applyDefaults();
    render::OffscreenTarget plain(kW, kH);
    makeRenderer()->render(plain.framebuffer());
    const render::RgbaImage expected = plain.read();

    HostileState hostile;
    hostile.apply();
    const std::unique_ptr<render::Renderer> r = makeRenderer();
    r->render(hostile.caller.framebuffer());
    applyDefaults();  // to read back (the pack alignment)
    const render::RgbaImage got = hostile.caller.read();
    ASSERT_EQ(got.pixels.size(), expected.pixels.size());
    int differing = 0, distinct = 0;
    for (std::size_t i = 0; i < got.pixels.size(); ++i)
        differing += got.pixels[i] != expected.pixels[i];
    for (std::size_t i = 0; i + 4 < expected.pixels.size(); i += 4)
        distinct += expected.pixels[i] != expected.pixels[i + 4];
    EXPECT_GT(distinct, 100) << "the frame must show the scene";
    EXPECT_EQ(differing, 0) << "bytes that differ from the frame drawn under GL's defaults";

    // Without a volume the frame is the background, over the whole frame despite the scissor.
    hostile.apply();
    render::Renderer empty;
    render::ViewSettings s = empty.settings();
    s.background = {0.25f, 0.5f, 0.75f};
    empty.setSettings(s);
    empty.render(hostile.caller.framebuffer());
    applyDefaults();
    const render::RgbaImage background = hostile.caller.read();
    for (std::size_t i = 0; i < background.pixels.size(); i += 4)
        ASSERT_EQ(background.pixels[i + 2], 191)
            << "pixel " << i / 4 << " is not the background's blue";
}

}  // namespace
}  // namespace clearview::test
