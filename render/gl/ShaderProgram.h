// GLSL programs built from the files in shaders/ (embedded at build time), with a tiny #include
// step. Compile errors name the original file and line. Setting CLEARVIEW_SHADER_DIR to a source
// tree's shaders/ folder reads the files from there instead (edit and reload while developing).
// A program linked before, from the same sources under the same driver, is taken from the
// program-binary cache on disk (ProgramCache.h) instead of being compiled again.
#pragma once

#include <array>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/Math.h"
#include "render/gl/GlObjects.h"

namespace clearview::render::gl {

// Shader source with includes resolved and #line directives that map back to `files`.
struct PreprocessedSource {
    std::string text;
    std::vector<std::string> files;  // index = the source-string number used in #line
};

// Reads `path` (relative to shaders/) and resolves `#include "lib/x.glsl"`. `defines` (lines of
// #define) go right after the #version line, after the constants every shader gets
// (ShaderConstants.h: shaderConstantDefines); line numbers in logs still map to the files.
// Throws GraphicsError.
PreprocessedSource preprocessShader(const std::string& path, const std::string& defines = {});
// The same for source text of one's own (`name` is what errors call it); includes come from
// shaders/ as above. Used by tests that run the shader library on float targets.
PreprocessedSource preprocessShaderText(const std::string& name, const std::string& text,
                                        const std::string& defines = {});

// Rewrites a driver's info log so that "0:12(5): error" reads "extract.frag:12(5): error".
std::string mapInfoLog(const std::string& log, const std::vector<std::string>& files);

// "name[i]": the uniform name of element i of a uniform array.
inline std::string uniformName(const char* name, int i) {
    return std::string(name) + "[" + std::to_string(i) + "]";
}

// GLSL's vector and matrix types as ShaderProgram::set takes them; matrices column-major, as
// GLSL stores them.
using Vec2f = std::array<float, 2>;
using Vec3f = std::array<float, 3>;
using Vec4f = std::array<float, 4>;
using IVec2 = std::array<int, 2>;
using IVec3 = std::array<int, 3>;
using IVec4 = std::array<int, 4>;
struct Mat3f {
    std::array<float, 9> columnMajor{};
};
struct Mat4f {
    std::array<float, 16> columnMajor{};
};
inline Vec3f vec3(Vec3 v) {
    return {float(v.x), float(v.y), float(v.z)};
}
// A row-major double matrix (core/Math.h) as a GLSL mat3.
Mat3f mat3(const Mat3& m);

// The names a GLSL source declares as uniforms (block members not included).
std::set<std::string, std::less<>> declaredUniforms(const std::string& source);

class ShaderProgram {
  public:
    ShaderProgram() = default;
    // Builds and links; throws GraphicsError with the mapped log on failure.
    ShaderProgram(const std::string& vertexPath, const std::string& fragmentPath,
                  const std::string& defines = {});
    ShaderProgram(const std::string& vertexPath, const PreprocessedSource& fragment);

    GLuint id() const { return program_.id(); }
    void use() const { glUseProgram(program_.id()); }
    // The uniform's location, looked up once per name and kept. -1 where the program has no
    // active uniform of that name. A name the sources do not declare at all (a misspelling)
    // is reported once on stderr, naming the shaders; in a debug build (NDEBUG not defined) it
    // throws GraphicsError instead. A declared uniform the GLSL compiler optimised away (unused
    // for this layer plan, or an array element past the last one used) is no error: setting it
    // does nothing, as GL does for location -1.
    GLint location(const char* name) const;

    void set(const char* name, int v) const { glProgramUniform1i(id(), location(name), v); }
    void set(const char* name, unsigned v) const { glProgramUniform1ui(id(), location(name), v); }
    void set(const char* name, float v) const { glProgramUniform1f(id(), location(name), v); }
    void set(const char* name, Vec3 v) const { set(name, vec3(v)); }
    void set(const char* name, const Vec2f& v) const {
        glProgramUniform2fv(id(), location(name), 1, v.data());
    }
    void set(const char* name, const Vec3f& v) const {
        glProgramUniform3fv(id(), location(name), 1, v.data());
    }
    void set(const char* name, const Vec4f& v) const {
        glProgramUniform4fv(id(), location(name), 1, v.data());
    }
    void set(const char* name, const IVec2& v) const {
        glProgramUniform2iv(id(), location(name), 1, v.data());
    }
    void set(const char* name, const IVec3& v) const {
        glProgramUniform3iv(id(), location(name), 1, v.data());
    }
    void set(const char* name, const IVec4& v) const {
        glProgramUniform4iv(id(), location(name), 1, v.data());
    }
    void set(const char* name, const Mat3f& m) const {
        glProgramUniformMatrix3fv(id(), location(name), 1, GL_FALSE, m.columnMajor.data());
    }
    void set(const char* name, const Mat4f& m) const {
        glProgramUniformMatrix4fv(id(), location(name), 1, GL_FALSE, m.columnMajor.data());
    }
    // Arrays from element 0 (`name` without brackets); elements past the array's active end are
    // ignored, as GL ignores them.
    void set(const char* name, std::span<const int> v) const {
        glProgramUniform1iv(id(), location(name), GLsizei(v.size()), v.data());
    }
    void set(const char* name, std::span<const float> v) const {
        glProgramUniform1fv(id(), location(name), GLsizei(v.size()), v.data());
    }
    void set(const char* name, std::span<const Vec3f> v) const {
        glProgramUniform3fv(id(), location(name), GLsizei(v.size()), v.data()->data());
    }
    void set(const char* name, std::span<const Vec4f> v) const {
        glProgramUniform4fv(id(), location(name), GLsizei(v.size()), v.data()->data());
    }
    // No silent conversions: a double or a bool says which GLSL type it means first.
    void set(const char* name, double v) const = delete;
    void set(const char* name, bool v) const = delete;

    void set(const std::string& name, const auto& v) const { set(name.c_str(), v); }

  private:
    struct NameHash {
        using is_transparent = void;
        std::size_t operator()(std::string_view s) const {
            return std::hash<std::string_view>{}(s);
        }
    };

    ProgramHandle program_;
    std::string name_;  // "vertex + fragment", for messages
    std::set<std::string, std::less<>> declared_;
    mutable std::unordered_map<std::string, GLint, NameHash, std::equal_to<>> locations_;
};

}  // namespace clearview::render::gl
