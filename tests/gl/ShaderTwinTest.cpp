// Each GLSL function of shaders/lib is run on a float target and compared with its C++ twin in
// tests/reference/Shading.h.
#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include <algorithm>
#include <functional>
#include <random>
#include <vector>

#include "GlTestEnvironment.h"
#include "core/Error.h"
#include "reference/Shading.h"
#include "render/Luts.h"
#include "render/gl/GlObjects.h"
#include "render/gl/ShaderProgram.h"
#include "render/passes/Passes.h"

namespace clearview::test {
namespace {

using render::reference::Rgb;
constexpr int kSize = 32;  // a 32x32 target: 1024 cases per function

// Evaluates `expression` (GLSL, a vec4 from inputs A, B, C: three vec4 per texel) over kSize^2
// texels and returns the RGBA results.
// With `arrayInput` input A is bound as a one-layer 2D array texture (uA is a sampler2DArray).
std::vector<float> runGlsl(const std::string& includes, const std::string& expression,
                           const std::vector<float>& a, const std::vector<float>& b,
                           const std::vector<float>& c, bool arrayInput = false) {
    const std::string text = "#version 450 core\n" + includes +
                             (arrayInput ? "uniform sampler2DArray uA;\nuniform sampler2D uB, uC;\n"
                                         : "uniform sampler2D uA, uB, uC;\n") +
                             "uniform sampler2D uLutSkin, uLutBone;\n"
                             "out vec4 oResult;\nvoid main() {\n"
                             "    ivec2 p = ivec2(gl_FragCoord.xy);\n" +
                             (arrayInput ? "    vec4 A = texelFetch(uA, ivec3(p, 0), 0);\n"
                                         : "    vec4 A = texelFetch(uA, p, 0);\n") +
                             "    vec4 B = texelFetch(uB, p, 0), C = texelFetch(uC, p, 0);\n"
                             "    oResult = " +
                             expression + ";\n}\n";
    const render::gl::ShaderProgram program("fullscreen.vert",
                                            render::gl::preprocessShaderText("twin.frag", text));
    auto input = [](const std::vector<float>& data) {
        render::gl::Texture t = render::gl::createTexture(GL_TEXTURE_2D);
        glTextureStorage2D(t.id(), 1, GL_RGBA32F, kSize, kSize);
        glTextureSubImage2D(t.id(), 0, 0, 0, kSize, kSize, GL_RGBA, GL_FLOAT, data.data());
        return t;
    };
    render::gl::Texture ta = input(a);
    const render::gl::Texture tb = input(b), tc = input(c);
    if (arrayInput) {
        ta = render::gl::createTexture(GL_TEXTURE_2D_ARRAY);
        glTextureStorage3D(ta.id(), 1, GL_RGBA32F, kSize, kSize, 1);
        glTextureSubImage3D(ta.id(), 0, 0, 0, 0, kSize, kSize, 1, GL_RGBA, GL_FLOAT, a.data());
    }
    const auto& luts = render::defaultLuts();
    const render::gl::Texture skin = render::uploadLut(luts.skin),
                              bone = render::uploadLut(luts.bone);
    render::gl::Texture out = render::gl::createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(out.id(), 1, GL_RGBA32F, kSize, kSize);
    render::gl::Framebuffer fbo = render::gl::createFramebuffer();
    glNamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, out.id(), 0);
    render::gl::VertexArray vao = render::gl::createVertexArray();
    const GLuint units[] = {ta.id(), tb.id(), tc.id(), skin.id(), bone.id()};
    const char* names[] = {"uA", "uB", "uC", "uLutSkin", "uLutBone"};
    for (int i = 0; i < 5; ++i) {
        glBindTextureUnit(GLuint(i), units[i]);
        program.set(names[i], i);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, fbo.id());
    glViewport(0, 0, kSize, kSize);
    program.use();
    glBindVertexArray(vao.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    std::vector<float> result(std::size_t(kSize * kSize * 4));
    glGetTextureImage(out.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(result.size() * sizeof(float)),
                      result.data());
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return result;
}

Vec3 randomUnit(std::mt19937& rng) {
    std::normal_distribution<double> n;
    return normalize(Vec3{n(rng), n(rng), n(rng)});
}

void put(std::vector<float>& v, std::size_t i, Vec3 x, double w = 0) {
    v[4 * i] = float(x.x);
    v[4 * i + 1] = float(x.y);
    v[4 * i + 2] = float(x.z);
    v[4 * i + 3] = float(w);
}
Vec3 get(const std::vector<float>& v, std::size_t i) {
    return {v[4 * i], v[4 * i + 1], v[4 * i + 2]};
}

// Random shading configurations: N facing the viewer, V and L near it, as in deferred shading.
struct ShadingCases {
    std::vector<float> n, v, l;
    ShadingCases() : n(std::size_t(kSize) * kSize * 4), v(n.size()), l(n.size()) {
        std::mt19937 rng(7);
        for (std::size_t i = 0; i < std::size_t(kSize * kSize); ++i) {
            const Vec3 V = randomUnit(rng);
            Vec3 N = randomUnit(rng);
            if (dot(N, V) < 0)
                N = -N;
            const Vec3 L = (i % 3 == 0) ? V : normalize(V + 0.5 * randomUnit(rng));
            put(n, i, N);
            put(v, i, V);
            put(l, i, L);
        }
    }
};

void expectNear(const std::vector<float>& gl, std::size_t i, const Rgb& cpu, double tol,
                const char* what) {
    for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(gl[4 * i + std::size_t(c)], cpu[std::size_t(c)], tol)
            << what << " case " << i << " channel " << c;
}

TEST(ShaderTwin, SkinMatchesCpp) {
    REQUIRE_GL();
    const ShadingCases s;
    const auto out = runGlsl("#include \"lib/shading.glsl\"\n",
                             "vec4(shadeSkin(uLutSkin, A.xyz, B.xyz, C.xyz), 1)", s.n, s.v, s.l);
    const auto& lut = render::defaultLuts().skin;
    for (std::size_t i = 0; i < std::size_t(kSize * kSize); ++i)
        expectNear(out, i, render::reference::shadeSkin(lut, get(s.n, i), get(s.v, i), get(s.l, i)),
                   2.0 / 255, "skin");
}

TEST(ShaderTwin, BoneMatchesCpp) {
    REQUIRE_GL();
    const ShadingCases s;
    const auto out = runGlsl("#include \"lib/shading.glsl\"\n",
                             "vec4(shadeBone(uLutBone, A.xyz, B.xyz, C.xyz), 1)", s.n, s.v, s.l);
    const auto& lut = render::defaultLuts().bone;
    for (std::size_t i = 0; i < std::size_t(kSize * kSize); ++i)
        expectNear(out, i, render::reference::shadeBone(lut, get(s.n, i), get(s.v, i), get(s.l, i)),
                   2.0 / 255, "bone");
}

TEST(ShaderTwin, DiffuseMatchesCpp) {
    REQUIRE_GL();
    const ShadingCases s;
    const auto out =
        runGlsl("#include \"lib/shading.glsl\"\n",
                "vec4(shadeDiffuse(vec3(0.9, 0.6, 0.3), 0.2, A.xyz, C.xyz), 1)", s.n, s.v, s.l);
    for (std::size_t i = 0; i < std::size_t(kSize * kSize); ++i)
        expectNear(out, i,
                   render::reference::shadeDiffuse({0.9, 0.6, 0.3}, 0.2, get(s.n, i), get(s.l, i)),
                   1e-4, "diffuse");
}

TEST(ShaderTwin, GoochMatchesCpp) {
    REQUIRE_GL();
    const ShadingCases s;
    const auto out =
        runGlsl("#include \"lib/shading.glsl\"\n",
                "vec4(shadeGooch(vec3(0.8, 0.3, 0.3), A.xyz, C.xyz), 1)", s.n, s.v, s.l);
    for (std::size_t i = 0; i < std::size_t(kSize * kSize); ++i)
        expectNear(out, i, render::reference::shadeGooch({0.8, 0.3, 0.3}, get(s.n, i), get(s.l, i)),
                   1e-4, "gooch");
}

// Positions P and C within 60 mm, radius s in [5, 45] mm, weight w in [0, 3], importance in [0, 2];
// half the cases with the lens (A.w: mm per pixel, B.w: lens), the lens axis fixed.
struct AlphaCases {
    std::vector<float> p, c, params;
    AlphaCases() : p(std::size_t(kSize) * kSize * 4), c(p.size()), params(p.size()) {
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> u(0, 1);
        for (std::size_t i = 0; i < std::size_t(kSize * kSize); ++i) {
            put(p, i, randomUnit(rng) * (60 * u(rng)) + Vec3{100, -20, 700},
                float(0.05 + 2 * u(rng)));
            put(c, i, Vec3{100, -20, 700}, i % 2 ? 1.0f : 0.0f);
            params[4 * i] = float(5 + 40 * u(rng));  // s
            params[4 * i + 1] = float(3 * u(rng));   // w
            params[4 * i + 2] = float(2 * u(rng));   // I
            params[4 * i + 3] = float(u(rng));       // b
        }
    }
};

const Vec3 kLensAxis = normalize(Vec3{0.3, -0.2, 1});
constexpr double kRingWidthPx = 3;

TEST(ShaderTwin, ContextAlphaMatchesCpp) {
    REQUIRE_GL();
    const AlphaCases a;
    const auto out = runGlsl(
        "#include \"lib/importance.glsl\"\n",
        "vec4(contextAlpha(hotspotDistance(A.xyz, B.xyz, normalize(vec3(0.3, -0.2, 1)), B.w > "
        "0.5), "
        "C.x, C.y, C.z), borderScale(hotspotDistance(A.xyz, B.xyz, normalize(vec3(0.3, -0.2, 1)), "
        "B.w > 0.5), A.w, C.x, C.w, 3.0), 0, 1)",
        a.p, a.c, a.params);
    int clearedInside = 0, opaqueOutside = 0, ring = 0, lensDiffers = 0;
    for (std::size_t i = 0; i < std::size_t(kSize * kSize); ++i) {
        const Vec3 P = get(a.p, i), C = get(a.c, i);
        const bool lens = a.c[4 * i + 3] > 0.5f;
        const double s = a.params[4 * i], w = a.params[4 * i + 1], I = a.params[4 * i + 2],
                     b = a.params[4 * i + 3];
        const double perPx = a.p[4 * i + 3];
        const double dist = render::reference::hotspotDistance(P, C, kLensAxis, lens);
        const double alpha = render::reference::contextAlpha(dist, s, w, I);
        ASSERT_NEAR(out[4 * i], alpha, 1e-4) << "case " << i;
        const double border = render::reference::borderScale(dist, perPx, s, b, kRingWidthPx);
        ASSERT_NEAR(out[4 * i + 1], border, 1e-4) << "case " << i;
        if (lens) {
            // The lens measures across the view ray only: a point along the axis is at distance 0.
            ASSERT_LE(dist, length(P - C) + 1e-9);
            if (length(P - C) - dist > 1)
                ++lensDiffers;
        }
        // The ring: dark within half its width of the edge, untouched a pixel beyond.
        const double px = std::abs(dist - s) / perPx;
        if (px < 0.5 * kRingWidthPx - 0.5) {
            ASSERT_NEAR(border, 1 - b, 1e-9);
            ++ring;
        } else if (px > 0.5 * kRingWidthPx + 1) {
            ASSERT_EQ(border, 1.0);
        }
        if (dist > s) {
            ASSERT_EQ(out[4 * i], 1.0f) << "outside the hotspot the context is opaque";
            ++opaqueOutside;
        } else if (out[4 * i] < 1.0f) {
            ++clearedInside;
        }
    }
    EXPECT_GT(clearedInside, 50);
    EXPECT_GT(opaqueOutside, 50);
    EXPECT_GT(ring, 10);
    EXPECT_GT(lensDiffers, 50);
}

TEST(ShaderTwin, InnerContextMatchesCpp) {
    // Where rays from an eye 400-700 mm away meet the back of a hotspot (sphere, or the lens's
    // plane through C), and the grey of a value at a window: GLSL against the C++ twins.
    REQUIRE_GL();
    std::vector<float> eye(std::size_t(kSize) * kSize * 4), dir(eye.size()), c(eye.size());
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> u(0, 1);
    const Vec3 C{100, -20, 700};
    for (std::size_t i = 0; i < std::size_t(kSize * kSize); ++i) {
        const Vec3 e = C + randomUnit(rng) * (400 + 300 * u(rng));
        // Aimed near C: most rays meet the hotspot, some miss it.
        const Vec3 aim = C + randomUnit(rng) * (60 * u(rng));
        put(eye, i, e, float(5 + 40 * u(rng)));                // s
        put(dir, i, normalize(aim - e), i % 2 ? 1.0f : 0.0f);  // lens
        put(c, i, C, float(-1200 + 2400 * u(rng)));            // a value
    }
    const auto out =
        runGlsl("#include \"lib/importance.glsl\"\n#include \"lib/fields.glsl\"\n",
                "vec4(innerContextDepth(A.xyz, normalize(B.xyz), C.xyz, normalize(C.xyz - "
                "A.xyz), A.w, B.w > 0.5), windowGrey(C.w, 1600.0, -300.0), 0, 1)",
                eye, dir, c);
    int hits = 0, misses = 0, lensHits = 0;
    for (std::size_t i = 0; i < std::size_t(kSize * kSize); ++i) {
        const Vec3 e = get(eye, i), d = normalize(get(dir, i));  // as stored, made unit
        const double s = eye[4 * i + 3];
        const bool lens = dir[4 * i + 3] > 0.5f;
        const Vec3 axis = normalize(C - e);
        const double t = render::reference::innerContextDepth(e, d, C, axis, s, lens);
        // Near the hotspot's rim the float GLSL may fall on either side: leave those out.
        const double a = dot(C - e, d), h = s * s - (dot(C - e, C - e) - a * a);
        const double tPlane = dot(C - e, axis) / dot(d, axis);
        const double rim = render::reference::hotspotDistance(e + tPlane * d, C, axis, true) - s;
        if (lens ? std::abs(rim) < 0.05 : std::abs(h) < 25)
            continue;
        if (t < 0) {
            ASSERT_LT(out[4 * i], 0.0f) << "case " << i;
            ++misses;
        } else {
            ASSERT_NEAR(out[4 * i], t, 0.1) << "case " << i;
            // On the hotspot's back: at its edge for the sphere, at C's depth for the lens.
            const Vec3 P = e + t * d;
            if (lens) {
                ASSERT_NEAR(dot(P - C, axis), 0, 1e-6);
                ++lensHits;
            } else {
                ASSERT_NEAR(length(P - C), s, 1e-6);
                ASSERT_GE(dot(P - C, d), -1e-9) << "the far side, not the near";
            }
            ++hits;
        }
        ASSERT_NEAR(out[4 * i + 1], render::reference::windowGrey(c[4 * i + 3], 1600, -300), 1e-5);
    }
    EXPECT_GT(hits, 200);
    EXPECT_GT(misses, 100);
    EXPECT_GT(lensHits, 100);
}

// Normals of a random field with holes (no hit) and a disc-shaped surface, so silhouettes occur;
// the disc touches the target's left edge, which must not count as a silhouette.
std::vector<float> curvatureCase() {
    std::vector<float> normals(std::size_t(kSize) * kSize * 4);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const std::size_t i = std::size_t(y * kSize + x);
            const double dx = x - 12.5, dy = y - 15.5;
            const bool hole = u(rng) < 0.05 && x >= 4;  // no holes near the edge under test
            const bool hit = dx * dx + dy * dy < 14 * 14 && !hole;
            put(normals, i,
                hit ? normalize(Vec3{dx / 16, dy / 16, 1} + 0.05 * randomUnit(rng)) : Vec3{},
                hit ? 1 : 0);
        }
    return normals;
}

TEST(ShaderTwin, CurvatureMatchesCpp) {
    REQUIRE_GL();
    const std::vector<float> normals = curvatureCase(), unused(normals.size());
    auto inside = [](int x, int y) { return x >= 0 && y >= 0 && x < kSize && y < kSize; };
    auto anywhere = [](int, int) { return true; };  // the old rule: outside the image is a miss
    auto normalAt = [&](int x, int y, Vec3& n) {
        if (!inside(x, y))
            return false;
        const std::size_t i = std::size_t(y * kSize + x);
        n = get(normals, i);
        return normals[4 * i + 3] > 0.5f;
    };
    for (const double scale : {0.5, 1.0, 2.0, 2.5}) {
        const auto out =
            runGlsl("#include \"lib/curvature.glsl\"\n",
                    "vec4(umbrellaCurvature(uA, p, 0, " + std::to_string(scale) + "), 0, 0, 1)",
                    normals, unused, unused, true);
        double maxSilhouette = 0, maxEdge = 0;  // maxEdge: the old rule's excess at the edge
        std::vector<double> interior;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                const double k =
                    render::reference::umbrellaCurvature(normalAt, inside, x, y, scale);
                ASSERT_NEAR(out[4 * std::size_t(y * kSize + x)], k, 1e-4)
                    << x << "," << y << " scale " << scale;
                Vec3 n;
                if (!normalAt(x, y, n))
                    continue;
                const double r = std::hypot(x - 12.5, y - 15.5);
                if (r > 12.5 && x > 3)
                    maxSilhouette = std::max(maxSilhouette, k);
                if (x == 0 && std::abs(y - 15.5) < 4)  // on the disc, at the image's edge
                    maxEdge = std::max(
                        maxEdge,
                        render::reference::umbrellaCurvature(normalAt, anywhere, x, y, scale) - k);
                if (r < 6)
                    interior.push_back(k);
            }
        std::sort(interior.begin(), interior.end());
        const double medianInterior = interior[interior.size() / 2];
        EXPECT_GT(maxSilhouette, 0.45) << "silhouettes must stand out, scale " << scale;
        EXPECT_LT(medianInterior, 0.6 * std::max(scale, 1.0))
            << "a smooth surface has low curvature, scale " << scale;
        // What the old rule would have added there: a silhouette along the image's edge.
        EXPECT_GT(maxEdge, 0.9 * std::min(scale, 1.0))
            << "the image's edge is no silhouette, scale " << scale;
    }
}

TEST(ShaderCompile, ErrorNamesOriginalFileAndLine) {
    REQUIRE_GL();
    const std::string text =
        "#version 450 core\n#include \"lib/shading.glsl\"\nout vec4 o;\n"
        "void main() {\n    o = vec4(undefinedThing);\n}\n";
    try {
        render::gl::ShaderProgram p("fullscreen.vert",
                                    render::gl::preprocessShaderText("broken.frag", text));
        FAIL() << "a broken shader must not build";
    } catch (const GraphicsError& e) {
        EXPECT_NE(std::string(e.what()).find("broken.frag:5"), std::string::npos) << e.what();
    }
}

TEST(HeadlessGl, ContextIsCore45) {
    REQUIRE_GL();
    GLint major = 0, minor = 0, profile = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
    EXPECT_GE(major * 10 + minor, 45);
    EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT);
}

}  // namespace
}  // namespace clearview::test
