// GLSL programs built from the files in shaders/ (embedded at build time), with a tiny #include
// step. Compile errors name the original file and line. Setting CLEARVIEW_SHADER_DIR to a source
// tree's shaders/ folder reads the files from there instead (edit and reload while developing).
#pragma once

#include <string>
#include <vector>

#include "io/data/Math.h"
#include "render/gl/GlObjects.h"

namespace cv::render::gl {

// Shader source with includes resolved and #line directives that map back to `files`.
struct PreprocessedSource {
    std::string text;
    std::vector<std::string> files;  // index = the source-string number used in #line
};

// Reads `path` (relative to shaders/) and resolves `#include "lib/x.glsl"`. `defines` (lines of
// #define) go right after the #version line; line numbers in logs still map to the files.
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

class ShaderProgram {
public:
    ShaderProgram() = default;
    // Builds and links; throws GraphicsError with the mapped log on failure.
    ShaderProgram(const std::string& vertexPath, const std::string& fragmentPath, const std::string& defines = {});
    ShaderProgram(const std::string& vertexPath, const PreprocessedSource& fragment);

    GLuint id() const { return program_.id(); }
    void use() const { glUseProgram(program_.id()); }
    GLint location(const char* name) const { return glGetUniformLocation(program_.id(), name); }

    void set(const char* name, int v) const { glProgramUniform1i(id(), location(name), v); }
    void set(const char* name, float v) const { glProgramUniform1f(id(), location(name), v); }
    void set(const char* name, Vec3 v) const {
        glProgramUniform3f(id(), location(name), float(v.x), float(v.y), float(v.z));
    }

private:
    ProgramHandle program_;
};

}  // namespace cv::render::gl
