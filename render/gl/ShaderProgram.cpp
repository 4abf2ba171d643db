#include "render/gl/ShaderProgram.h"

#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <regex>
#include <sstream>

#include "io/data/Error.h"
#include "render/Embedded.h"

namespace cv::render::gl {

namespace {

std::string readShaderFile(const std::string& path) {
    if (const char* dir = std::getenv("CLEARVIEW_SHADER_DIR"); dir && *dir) {
        std::ifstream f(std::string(dir) + "/" + path);
        if (!f) throw GraphicsError("shader " + path + " not found in CLEARVIEW_SHADER_DIR=" + dir);
        return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
    }
    const embedded::File* f = embedded::shaders().find(path);
    if (!f) throw GraphicsError("shader " + path + " is missing from this build");
    return std::string(f->text());
}

}  // namespace

PreprocessedSource preprocessShader(const std::string& path, const std::string& defines) {
    return preprocessShaderText(path, readShaderFile(path), defines);
}

PreprocessedSource preprocessShaderText(const std::string& name, const std::string& rootText,
                                        const std::string& defines) {
    PreprocessedSource out;
    static const std::regex includeLine(R"(^\s*#\s*include\s+"([^"]+)\"\s*$)");
    std::function<void(const std::string&, int)> expand = [&](const std::string& file, int depth) {
        if (depth > 8) throw GraphicsError("shader " + file + ": #include nested too deeply");
        const int index = int(out.files.size());
        out.files.push_back(file);
        std::istringstream in(depth == 0 ? rootText : readShaderFile(file));
        std::string line;
        int lineNo = 0;
        bool versionSeen = depth > 0;  // only the top file carries #version
        if (depth > 0) out.text += "#line 1 " + std::to_string(index) + "\n";
        while (std::getline(in, line)) {
            ++lineNo;
            std::smatch m;
            if (std::regex_match(line, m, includeLine)) {
                expand(m[1].str(), depth + 1);
                out.text += "#line " + std::to_string(lineNo + 1) + " " + std::to_string(index) + "\n";
                continue;
            }
            out.text += line + "\n";
            if (!versionSeen && line.rfind("#version", 0) == 0) {
                versionSeen = true;
                out.text += defines;
                if (!defines.empty() && defines.back() != '\n') out.text += "\n";
                out.text += "#line " + std::to_string(lineNo + 1) + " " + std::to_string(index) + "\n";
            }
        }
    };
    expand(name, 0);
    return out;
}

std::string mapInfoLog(const std::string& log, const std::vector<std::string>& files) {
    // Mesa writes "N:LINE(COL): ...", NVIDIA "N(LINE) : ..."; N is the #line source number.
    static const std::regex mesa(R"(^(\d+):(\d+)\((\d+)\))");
    static const std::regex nvidia(R"(^(\d+)\((\d+)\))");
    std::istringstream in(log);
    std::string line, out;
    while (std::getline(in, line)) {
        std::smatch m;
        auto name = [&](const std::string& n) {
            const std::size_t i = std::stoul(n);
            return i < files.size() ? files[i] : n;
        };
        if (std::regex_search(line, m, mesa))
            line = name(m[1]) + ":" + m[2].str() + "(" + m[3].str() + ")" + m.suffix().str();
        else if (std::regex_search(line, m, nvidia))
            line = name(m[1]) + ":" + m[2].str() + m.suffix().str();
        out += line + "\n";
    }
    return out;
}

namespace {

ShaderHandle compile(GLenum type, const PreprocessedSource& src) {
    const std::string& path = src.files.front();
    ShaderHandle shader(glCreateShader(type));
    const char* text = src.text.c_str();
    glShaderSource(shader.id(), 1, &text, nullptr);
    glCompileShader(shader.id());
    GLint ok = 0;
    glGetShaderiv(shader.id(), GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetShaderiv(shader.id(), GL_INFO_LOG_LENGTH, &len);
        std::string log(std::size_t(std::max(len, 1)), '\0');
        glGetShaderInfoLog(shader.id(), len, nullptr, log.data());
        throw GraphicsError("shader " + path + " does not compile:\n" + mapInfoLog(log, src.files));
    }
    return shader;
}

}  // namespace

ShaderProgram::ShaderProgram(const std::string& vertexPath, const std::string& fragmentPath,
                             const std::string& defines)
    : ShaderProgram(vertexPath, preprocessShader(fragmentPath, defines)) {}

ShaderProgram::ShaderProgram(const std::string& vertexPath, const PreprocessedSource& fragment) {
    const PreprocessedSource vertex = preprocessShader(vertexPath);
    const ShaderHandle vs = compile(GL_VERTEX_SHADER, vertex);
    const ShaderHandle fs = compile(GL_FRAGMENT_SHADER, fragment);
    program_ = ProgramHandle(glCreateProgram());
    glAttachShader(program_.id(), vs.id());
    glAttachShader(program_.id(), fs.id());
    glLinkProgram(program_.id());
    // Linked: the shader objects go when their handles do (they are only flagged while attached).
    glDetachShader(program_.id(), vs.id());
    glDetachShader(program_.id(), fs.id());
    GLint ok = 0;
    glGetProgramiv(program_.id(), GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetProgramiv(program_.id(), GL_INFO_LOG_LENGTH, &len);
        std::string log(std::size_t(std::max(len, 1)), '\0');
        glGetProgramInfoLog(program_.id(), len, nullptr, log.data());
        throw GraphicsError("shaders " + vertexPath + " + " + fragment.files.front() + " do not link:\n" + log);
    }
}

}  // namespace cv::render::gl
