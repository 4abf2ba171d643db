// The numbers GLSL shares with C++ come from C++ (render/gl/ShaderConstants.h): the shaders see
// the C++ values, and no shader spells one of them by hand. And ShaderProgram's typed uniforms:
// every setter reaches its GLSL type, a uniform the shaders do not declare is reported once,
// and no pass sets one.
#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include <regex>
#include <string>
#include <vector>

#include "GlTestEnvironment.h"
#include "Phantom.h"
#include "core/Error.h"
#include "render/Embedded.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "render/VolumeTexture.h"
#include "render/gl/GlObjects.h"
#include "render/gl/ShaderConstants.h"
#include "render/gl/ShaderProgram.h"
#include "render/passes/LayerPlan.h"

namespace clearview::test {
namespace {

namespace gl = render::gl;

// Draws `main` (GLSL statements writing oResult at pixel p.x) over a width x 1 RGBA32F target
// and returns the texels.
std::vector<float> runProgram(const std::string& declarations, const std::string& main, int width,
                              const std::string& defines = {}) {
    const std::string text =
        "#version 450 core\n" + declarations +
        "out vec4 oResult;\nvoid main() {\n    ivec2 p = ivec2(gl_FragCoord.xy);\n" + main +
        "\n}\n";
    const gl::ShaderProgram program("fullscreen.vert",
                                    gl::preprocessShaderText("constants.frag", text, defines));
    gl::Texture out = gl::createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(out.id(), 1, GL_RGBA32F, width, 1);
    gl::Framebuffer fbo = gl::createFramebuffer();
    glNamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, out.id(), 0);
    gl::VertexArray vao = gl::createVertexArray();
    glBindFramebuffer(GL_FRAMEBUFFER, fbo.id());
    glViewport(0, 0, width, 1);
    program.use();
    glBindVertexArray(vao.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    std::vector<float> result(std::size_t(width) * 4);
    glGetTextureImage(out.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(result.size() * sizeof(float)),
                      result.data());
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glBindVertexArray(0);
    glUseProgram(0);
    return result;
}

TEST(ShaderConstants, TheShadersSeeTheCppValues) {
    REQUIRE_GL();
    // The libraries' own constants (from the injected #defines) and the defines themselves.
    const std::string libs =
        "#include \"lib/fields.glsl\"\n#include \"lib/clip.glsl\"\n#include \"lib/layers.glsl\"\n";
    const std::string main =
        "    if (p.x == 0) oResult = vec4(kMaxLayers, kMaxFields, kMaxClipPlanes, kBrick);\n"
        "    else if (p.x == 1) oResult = vec4(kCoarseLevel, kCoarse, CV_SNORM16_MAX, "
        "CV_IMAGE_POSITIONS);\n"
        "    else if (p.x == 2) oResult = vec4(CV_IMAGE_NORMALS, CV_IMAGE_CURVATURE, "
        "CV_IMAGE_PROXIMITY, CV_IMAGE_SHADED);\n"
        "    else if (p.x == 3) oResult = vec4(kKindSurface, kKindVolume, kKindMesh, "
        "CV_SHADER_SKIN);\n"
        "    else if (p.x == 4) oResult = vec4(CV_SHADER_BONE, CV_SHADER_DIFFUSE, CV_SHADER_GOOCH, "
        "CV_IMPORTANCE_CURVATURE);\n"
        "    else oResult = vec4(CV_IMPORTANCE_DISTANCE, CV_IMPORTANCE_VIEW_DISTANCE, 0, 0);";
    const render::LayerPlan plan = render::planLayers(render::skinBonePreset());
    const std::vector<float> v = runProgram(libs, main, 6, render::shaderDefines(plan));
    const std::vector<float> expected = {float(gl::kMaxLayers),
                                         float(gl::kMaxFields),
                                         float(gl::kMaxClipPlanes),
                                         float(gl::kBrick),
                                         float(gl::kCoarseLevel),
                                         float(gl::kBrick << gl::kCoarseLevel),
                                         float(gl::kSnorm16Max),
                                         float(gl::kImagePositions),
                                         float(gl::kImageNormals),
                                         float(gl::kImageCurvature),
                                         float(gl::kImageProximity),
                                         float(gl::kImageShaded),
                                         float(render::LayerKind::Surface),
                                         float(render::LayerKind::Volume),
                                         float(render::LayerKind::Mesh),
                                         float(render::SurfaceShader::Skin),
                                         float(render::SurfaceShader::Bone),
                                         float(render::SurfaceShader::Diffuse),
                                         float(render::SurfaceShader::Gooch),
                                         float(render::ImportanceMode::Curvature),
                                         float(render::ImportanceMode::Distance),
                                         float(render::ImportanceMode::ViewDistance),
                                         0,
                                         0};
    ASSERT_EQ(v.size(), expected.size());
    for (std::size_t i = 0; i < v.size(); ++i)
        EXPECT_EQ(v[i], expected[i]) << "value " << i;
    // And the C++ that owns each limit agrees with the table.
    EXPECT_EQ(gl::kMaxLayers, render::ViewSettings::kMaxLayers);
    EXPECT_EQ(gl::kMaxFields, render::LayerPlan::kMaxFields);
    EXPECT_EQ(gl::kBrick, render::VolumeTexture::kBrick);
    EXPECT_EQ(gl::kCoarseLevel, render::VolumeTexture::kCoarseLevel);
    EXPECT_EQ(gl::kMaxClipPlanes, render::ViewSettings::kMaxClipPlanes + 1);
}

TEST(ShaderConstants, ThePassesWriteThroughTheCppImageUnits) {
    REQUIRE_GL();
    const std::string plan = render::shaderDefines(render::planLayers(render::skinBonePreset()));
    struct Image {
        const char* shader;
        std::string defines;
        const char* uniform;
        int unit;
    };
    const std::string shading = plan + "#define CV_LAYER_SHADERS " + render::glslLayerList({0, 1}) +
                                "\n#define CV_IMPORTANCE 0\n";
    const Image images[] = {
        {"extract.frag", plan, "uPositionsOut", gl::kImagePositions},
        {"extract.frag", plan, "uColorsOut", gl::kImageNormals},
        {"normals.frag", plan + "#define CV_SMOOTH_CT 0\n", "uNormalsOut", gl::kImageNormals},
        {"curvature.frag", plan, "uCurvatureOut", gl::kImageCurvature},
        {"proximity.frag", plan, "uProximityOut", gl::kImageProximity},
        {"shade.frag", shading, "uShadedOut", gl::kImageShaded}};
    int checked = 0;
    for (const Image& i : images) {
        const gl::ShaderProgram p("fullscreen.vert", i.shader, i.defines);
        const GLint location = glGetUniformLocation(p.id(), i.uniform);
        if (location < 0)
            continue;  // optimised away for this plan: it writes nothing there
        GLint unit = -1;
        glGetUniformiv(p.id(), location, &unit);
        EXPECT_EQ(unit, i.unit) << i.shader << ": " << i.uniform;
        ++checked;
    }
    EXPECT_GE(checked, 5) << "the passes' image uniforms must be there to check";
}

TEST(ShaderConstants, EveryShaderGetsThemAfterItsVersionLine) {
    const gl::PreprocessedSource s = gl::preprocessShader("curvature.frag", "#define CV_EXTRA 1\n");
    const std::size_t version = s.text.find("#version 450 core\n");
    ASSERT_NE(version, std::string::npos);
    const std::size_t constants = s.text.find(gl::shaderConstantDefines());
    ASSERT_NE(constants, std::string::npos) << s.text.substr(0, 400);
    EXPECT_EQ(constants, version + std::string("#version 450 core\n").size());
    EXPECT_GT(s.text.find("#define CV_EXTRA 1"), constants);
}

TEST(ShaderConstants, NoShaderSpellsTheSharedNumbers) {
    // The hand-written copies these constants replaced, in any of their spellings.
    const std::regex handWritten[] = {
        std::regex(R"(binding\s*=\s*[0-9])"),
        std::regex(R"(\b32767)"),
        std::regex(
            R"(\bconst\s+\w+\s+k(MaxLayers|MaxFields|MaxClipPlanes|Brick|CoarseLevel|Coarse)\s*=\s*[-0-9.]+\s*;)"),
        std::regex(R"(\bconst\s+int\s+k(Kind|Shader|Importance)\w+\s*=\s*[-0-9]+\s*;)"),
        std::regex(R"(\[\s*(16|10|7)\s*\])"),
    };
    const embedded::Table& shaders = embedded::shaders();
    ASSERT_GT(shaders.count, 10u);
    for (std::size_t f = 0; f < shaders.count; ++f) {
        const std::string text(shaders.files[f].text());
        for (const std::regex& r : handWritten) {
            std::smatch m;
            EXPECT_FALSE(std::regex_search(text, m, r))
                << shaders.files[f].path << " spells \"" << m.str() << "\"";
        }
    }
}

TEST(ShaderProgram, DeclaredUniformsAreReadFromTheSource) {
    const auto names = gl::declaredUniforms(
        "// uniform float uInComment;\n"
        "/* uniform int uInBlockComment; */\n"
        "uniform sampler2D uA, uB , uC;\n"
        "layout(r32f, binding = CV_IMAGE_CURVATURE) uniform writeonly image2DArray uOut;\n"
        "uniform vec4 uPlanes[kMaxClipPlanes];  // a comment\n"
        "uniform float uWithDefault = 2.0, uAfterDefault;\n"
        "uniform mat4 uMatrices[3], uLast;\n"
        "uniform Block { float uMember; } uBlock;\n"
        "float notAUniform;\n");
    EXPECT_EQ(names, (std::set<std::string, std::less<>>{"uA", "uB", "uC", "uOut", "uPlanes",
                                                         "uWithDefault", "uAfterDefault",
                                                         "uMatrices", "uLast"}));
}

TEST(ShaderProgram, EverySetterReachesItsGlslType) {
    REQUIRE_GL();
    const std::string declarations =
        "uniform int uInt;\nuniform uint uUint;\nuniform float uFloat;\nuniform vec2 uVec2;\n"
        "uniform vec3 uVec3;\nuniform vec3 uVec3d;\nuniform vec4 uVec4;\nuniform ivec2 uIVec2;\n"
        "uniform ivec3 uIVec3;\nuniform ivec4 uIVec4;\nuniform mat3 uMat3;\nuniform mat3 uMat3d;\n"
        "uniform mat4 uMat4;\nuniform float uFloats[3];\nuniform int uInts[2];\nuniform vec3 "
        "uVec3s[2];\n"
        "uniform vec4 uVec4s[2];\n";
    const std::string text =
        "#version 450 core\n" + declarations +
        "out vec4 o;\nvoid main() {\n    o = vec4(float(uInt) + float(uUint) + uFloat) + "
        "vec4(uVec2, uVec3.x, uVec3d.y) + uVec4 + vec4(uIVec2, uIVec3.z, uIVec4.w) + "
        "vec4(uMat3[1], uMat3d[2].z) + uMat4[3] + vec4(uFloats[2], uInts[1], uVec3s[1].y, 0) + "
        "uVec4s[1];\n}\n";
    const gl::ShaderProgram p("fullscreen.vert", gl::preprocessShaderText("setters.frag", text));
    p.set("uInt", -7);
    p.set("uUint", 7u);
    p.set("uFloat", 0.5f);
    p.set("uVec2", gl::Vec2f{1, 2});
    p.set("uVec3", gl::Vec3f{3, 4, 5});
    p.set("uVec3d", Vec3{6, 7, 8});
    p.set("uVec4", gl::Vec4f{9, 10, 11, 12});
    p.set("uIVec2", gl::IVec2{-1, -2});
    p.set("uIVec3", gl::IVec3{-3, -4, -5});
    p.set("uIVec4", gl::IVec4{-6, -7, -8, -9});
    gl::Mat3f m3;
    for (int i = 0; i < 9; ++i)
        m3.columnMajor[std::size_t(i)] = float(i + 1);
    p.set("uMat3", m3);
    Mat3 rowMajor;
    rowMajor.m = {{{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}};
    p.set("uMat3d", gl::mat3(rowMajor));
    gl::Mat4f m4;
    for (int i = 0; i < 16; ++i)
        m4.columnMajor[std::size_t(i)] = float(20 + i);
    p.set("uMat4", m4);
    const std::vector<float> floats{0.25f, 0.5f, 0.75f};
    p.set("uFloats", std::span<const float>(floats));
    const std::vector<int> ints{3, 4};
    p.set("uInts", std::span<const int>(ints));
    const std::vector<gl::Vec3f> vec3s{{1, 2, 3}, {4, 5, 6}};
    p.set("uVec3s", std::span<const gl::Vec3f>(vec3s));
    const std::vector<gl::Vec4f> vec4s{{1, 2, 3, 4}, {5, 6, 7, 8}};
    p.set(std::string("uVec4s"), std::span<const gl::Vec4f>(vec4s));
    ASSERT_EQ(glGetError(), GLenum(GL_NO_ERROR)) << "a setter used the wrong GL call for its type";

    auto floatsOf = [&](const char* name, int n) {
        std::vector<float> v(static_cast<std::size_t>(n));
        glGetUniformfv(p.id(), p.location(name), v.data());
        return v;
    };
    auto intsOf = [&](const char* name, int n) {
        std::vector<int> v(static_cast<std::size_t>(n));
        glGetUniformiv(p.id(), p.location(name), v.data());
        return v;
    };
    GLuint u = 0;
    glGetUniformuiv(p.id(), p.location("uUint"), &u);
    EXPECT_EQ(intsOf("uInt", 1), std::vector<int>{-7});
    EXPECT_EQ(u, 7u);
    EXPECT_EQ(floatsOf("uFloat", 1), std::vector<float>{0.5f});
    EXPECT_EQ(floatsOf("uVec2", 2), (std::vector<float>{1, 2}));
    EXPECT_EQ(floatsOf("uVec3", 3), (std::vector<float>{3, 4, 5}));
    EXPECT_EQ(floatsOf("uVec3d", 3), (std::vector<float>{6, 7, 8}));
    EXPECT_EQ(floatsOf("uVec4", 4), (std::vector<float>{9, 10, 11, 12}));
    EXPECT_EQ(intsOf("uIVec2", 2), (std::vector<int>{-1, -2}));
    EXPECT_EQ(intsOf("uIVec3", 3), (std::vector<int>{-3, -4, -5}));
    EXPECT_EQ(intsOf("uIVec4", 4), (std::vector<int>{-6, -7, -8, -9}));
    EXPECT_EQ(floatsOf("uMat3", 9), (std::vector<float>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
    EXPECT_EQ(floatsOf("uMat3d", 9), (std::vector<float>{1, 4, 7, 2, 5, 8, 3, 6, 9}));  // columns
    EXPECT_EQ(floatsOf("uMat4", 16)[13], 33.0f);
    EXPECT_EQ(floatsOf("uFloats[2]", 1), std::vector<float>{0.75f});
    EXPECT_EQ(intsOf("uInts[1]", 1), std::vector<int>{4});
    EXPECT_EQ(floatsOf("uVec3s[1]", 3), (std::vector<float>{4, 5, 6}));
    EXPECT_EQ(floatsOf("uVec4s[1]", 4), (std::vector<float>{5, 6, 7, 8}));
    // The location is looked up once and kept: the same answer again.
    EXPECT_EQ(p.location("uVec4"), glGetUniformLocation(p.id(), "uVec4"));
}

TEST(ShaderProgram, AnUndeclaredUniformIsReportedOnceAnOptimisedOneIsNot) {
    REQUIRE_GL();
    const gl::ShaderProgram p(
        "fullscreen.vert",
        gl::preprocessShaderText("misspelt.frag",
                                 "#version 450 core\nuniform float uUsed;\n"
                                 "uniform float uUnused[4];  // declared, never read\n"
                                 "out vec4 o;\nvoid main() { o = vec4(uUsed); }\n"));
    testing::internal::CaptureStderr();
    p.set("uUsed", 1.0f);
    p.set("uUnused", 2.0f);  // optimised away: nothing to set, nothing to say
    p.set(gl::uniformName("uUnused", 3), 2.0f);
    EXPECT_EQ(p.location("uUnused"), -1);
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
#ifdef NDEBUG
    testing::internal::CaptureStderr();
    p.set("uUsd", 1.0f);
    p.set("uUsd", 1.0f);
    const std::string said = testing::internal::GetCapturedStderr();
    EXPECT_NE(said.find("misspelt.frag"), std::string::npos) << said;
    EXPECT_NE(said.find("\"uUsd\""), std::string::npos) << said;
    EXPECT_EQ(said.find("uUsd"), said.rfind("uUsd")) << "reported more than once: " << said;
#else
    EXPECT_THROW(p.set("uUsd", 1.0f), GraphicsError);
#endif
}

// A mesh in LPS mm: an octahedron about `centre`.
Mesh octahedron(Vec3 centre, double r) {
    Mesh m;
    const Vec3 axes[6] = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
    for (const Vec3& a : axes) {
        m.vertices.push_back(centre + a);
        m.normals.push_back(normalize(a));
    }
    for (uint32_t x : {0u, 1u})
        for (uint32_t y : {2u, 3u})
            for (uint32_t z : {4u, 5u})
                m.triangles.push_back({x, y, z});
    return m;
}

TEST(ShaderProgram, NoPassSetsAUniformItsShadersLack) {
    REQUIRE_GL();
    const BallPhantom phantom = makeBallPhantom();
    testing::internal::CaptureStderr();
    std::string thrown;
    try {
        render::Renderer r;
        r.setVolume(phantom.volume);
        r.setMesh(render::DataKey::mesh("octahedron"), octahedron(phantom.centre, 6));
        render::TransferFunction tf;
        tf.name = "test";
        tf.points = {{-600, {0.8f, 0.5f, 0.4f}, 0.0f}, {-200, {0.9f, 0.6f, 0.5f}, 0.02f}};
        r.setTransferFunction(tf.name, tf);
        r.setViewport(64, 48);
        render::OffscreenTarget target(64, 48);
        render::ViewSettings s = render::skinBonePreset();
        render::Layer volume, mesh;
        volume.source = render::LayerSource::Volume;
        volume.transferFunction = tf.name;
        mesh.role = render::LayerRole::Focus;
        mesh.source = render::LayerSource::Mesh;
        mesh.meshPath = "octahedron";
        s.layers = {volume, s.layers[0], s.layers[1], mesh};
        s.cropLps =
            render::CropBox{phantom.centre - Vec3{12, 12, 12}, phantom.centre + Vec3{12, 12, 12}};
        s.clipPlanes = {{phantom.centre, {0, 0, -1}}};
        s.hasFocusPoint = true;
        s.focusPoint = phantom.centre;
        s.camera.zoom = 1.5;
        s.stepVoxels = 1;
        for (render::ImportanceMode m :
             {render::ImportanceMode::Curvature, render::ImportanceMode::Distance,
              render::ImportanceMode::ViewDistance}) {
            s.importance = m;
            r.setSettings(s);
            r.render(target.framebuffer());
        }
        for (render::DebugView v : {render::DebugView::Positions, render::DebugView::Normals,
                                    render::DebugView::Curvature, render::DebugView::Importance}) {
            s.debugView = v;
            r.setSettings(s);
            r.render(target.framebuffer());
        }
        (void)r.probe(32, 24);
    } catch (const std::exception& e) {
        thrown = e.what();
    }
    const std::string said = testing::internal::GetCapturedStderr();
    EXPECT_EQ(thrown, "");
    EXPECT_EQ(said.find("have no uniform"), std::string::npos) << said;
}

}  // namespace
}  // namespace clearview::test
