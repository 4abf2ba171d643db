#include "render/gl/ShaderProgram.h"

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <regex>
#include <sstream>

#include "core/Error.h"
#include "render/Diagnostics.h"
#include "render/Embedded.h"
#include "render/gl/ProgramCache.h"
#include "render/gl/ShaderConstants.h"

namespace clearview::render::gl {

namespace {

std::string readShaderFile(const std::string& path) {
    if (const char* dir = std::getenv("CLEARVIEW_SHADER_DIR"); dir && *dir) {
        std::ifstream f(std::string(dir) + "/" + path);
        if (!f)
            throw GraphicsError("shader " + path + " not found in CLEARVIEW_SHADER_DIR=" + dir);
        return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
    }
    const embedded::File* f = embedded::shaders().find(path);
    if (!f)
        throw GraphicsError("shader " + path + " is missing from this build");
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
        if (depth > 8)
            throw GraphicsError("shader " + file + ": #include nested too deeply");
        const int index = int(out.files.size());
        out.files.push_back(file);
        std::istringstream in(depth == 0 ? rootText : readShaderFile(file));
        std::string line;
        int lineNo = 0;
        bool versionSeen = depth > 0;  // only the top file carries #version
        if (depth > 0)
            out.text += "#line 1 " + std::to_string(index) + "\n";
        while (std::getline(in, line)) {
            ++lineNo;
            std::smatch m;
            if (std::regex_match(line, m, includeLine)) {
                expand(m[1].str(), depth + 1);
                out.text +=
                    "#line " + std::to_string(lineNo + 1) + " " + std::to_string(index) + "\n";
                continue;
            }
            out.text += line + "\n";
            if (!versionSeen && line.rfind("#version", 0) == 0) {
                versionSeen = true;
                out.text += shaderConstantDefines();
                out.text += defines;
                if (!defines.empty() && defines.back() != '\n')
                    out.text += "\n";
                out.text +=
                    "#line " + std::to_string(lineNo + 1) + " " + std::to_string(index) + "\n";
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
    name_ = vertexPath + " + " + fragment.files.front();
    declared_ = declaredUniforms(vertex.text);
    declared_.merge(declaredUniforms(fragment.text));
    // The whole program as the driver sees it: the key of its binary on disk (ProgramCache.h).
    const std::string source =
        "vertex\n" + vertex.text + std::string(1, '\0') + "fragment\n" + fragment.text;
    ProgramCache& cache = ProgramCache::instance();
    program_ = cache.load(source);
    if (program_)
        return;
    const auto t0 = std::chrono::steady_clock::now();
    const ShaderHandle vs = compile(GL_VERTEX_SHADER, vertex);
    const ShaderHandle fs = compile(GL_FRAGMENT_SHADER, fragment);
    program_ = ProgramHandle(glCreateProgram());
    glProgramParameteri(program_.id(), GL_PROGRAM_BINARY_RETRIEVABLE_HINT, GL_TRUE);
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
        throw GraphicsError("shaders " + vertexPath + " + " + fragment.files.front() +
                            " do not link:\n" + log);
    }
    cache.store(program_.id(), source);
    cache.countCompiled(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
}

GLint ShaderProgram::location(const char* name) const {
    if (const auto it = locations_.find(std::string_view(name)); it != locations_.end())
        return it->second;
    const GLint loc = glGetUniformLocation(program_.id(), name);
    locations_.emplace(name, loc);
    if (loc >= 0)
        return loc;
    const std::string_view whole(name);
    const std::string_view base = whole.substr(0, whole.find('['));
    if (declared_.find(base) != declared_.end())
        return loc;  // optimised away: nothing to set
    const std::string message =
        "shaders " + name_ + " have no uniform \"" + std::string(name) + "\"";
#ifdef NDEBUG
    diagnostic(message + " (the value is not set)");
#else
    throw GraphicsError(message);
#endif
    return loc;
}

std::set<std::string, std::less<>> declaredUniforms(const std::string& source) {
    // Comments out, then every "uniform ... ;" outside a block: its declarators, split at the
    // commas between them, each "name", "name[n]" or "name = value".
    std::string text;
    text.reserve(source.size());
    for (std::size_t i = 0; i < source.size(); ++i) {
        if (source.compare(i, 2, "//") == 0) {
            i = std::min(source.find('\n', i), source.size()) - 1;
            text += ' ';
        } else if (source.compare(i, 2, "/*") == 0) {
            i = std::min(source.find("*/", i + 2), source.size() - 2) + 1;
            text += ' ';
        } else {
            text += source[i];
        }
    }
    static const std::regex declaration(R"(\buniform\b([^;{]*);)");
    static const std::regex identifier(R"([A-Za-z_]\w*)");
    std::set<std::string, std::less<>> names;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), declaration);
         it != std::sregex_iterator(); ++it) {
        // Array sizes and initialisers hold no names; what is left is "qualifiers type a, b, c".
        std::string flat;
        int depth = 0;
        bool initialiser = false;
        for (const char c : (*it)[1].str()) {
            if (c == '[' || c == '(')
                ++depth;
            if (depth == 0 && c == '=')
                initialiser = true;
            if (depth == 0 && c == ',')
                initialiser = false;
            if (depth == 0 && !initialiser)
                flat += c;
            if (c == ']' || c == ')')
                --depth;
        }
        std::stringstream declarators(flat);
        for (std::string declarator; std::getline(declarators, declarator, ',');) {
            std::string last;  // a declarator's last word is its name
            for (auto w = std::sregex_iterator(declarator.begin(), declarator.end(), identifier);
                 w != std::sregex_iterator(); ++w)
                last = w->str();
            if (!last.empty())
                names.insert(last);
        }
    }
    return names;
}

Mat3f mat3(const Mat3& m) {
    Mat3f out;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            out.columnMajor[std::size_t(c * 3 + r)] = float(m.m[std::size_t(r)][std::size_t(c)]);
    return out;
}

}  // namespace clearview::render::gl
