// GL failures are honest (docs/CLI.md, Exit status): no GL 4.5, a shader that does not compile, a
// missing shader, an image beyond the GPU's limits, GPU memory running out. Each ends with exit
// status 4, a message saying what failed (shader errors name the original file and line) and no
// output file: never a black image reported as success.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/ImageCompare.h"
#include "support/RunCli.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;

class GraphicsFailure : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::path(test::outputDir()) / "gl-failure" /
              ::testing::UnitTest::GetInstance()->current_test_info()->name();
        fs::remove_all(dir);
        fs::create_directories(dir);
        out = dir / "out.png";
    }
    std::vector<std::string> renderArgs(std::vector<std::string> extra = {}) const {
        std::vector<std::string> a = {"--dicom", std::string(CLEARVIEW_SAMPLE_DIR) + "/head",
                                      "--out",   out.string(),
                                      "--size",  "200x150"};
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
    }
    void expectGraphicsFailure(const test::CliResult& r, const std::string& mustSay) {
        EXPECT_EQ(r.status, 4) << r.err;
        EXPECT_NE(r.err.find("graphics failure"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(mustSay), std::string::npos)
            << "the message should say " << mustSay << ": " << r.err;
        EXPECT_FALSE(fs::exists(out)) << "no output file after a graphics failure";
    }
    // A copy of the shader sources with `file`'s line `line` (1-based; 0: the line after #version,
    // returned in `line`) replaced by `text`.
    fs::path shadersWith(const std::string& file, int& line, const std::string& text) {
        fs::path copy = dir / "shaders";
        fs::copy(CLEARVIEW_SHADER_SOURCE_DIR, copy, fs::copy_options::recursive);
        std::ifstream in(copy / file);
        std::vector<std::string> lines;
        for (std::string l; std::getline(in, l);)
            lines.push_back(l);
        in.close();
        for (std::size_t i = 0; line == 0 && i < lines.size(); ++i)
            if (lines[i].rfind("#version", 0) == 0)
                line = int(i) + 2;
        EXPECT_LE(line, int(lines.size()));
        lines[std::size_t(line - 1)] = text;
        std::ofstream o(copy / file, std::ios::trunc);
        for (const auto& l : lines)
            o << l << "\n";
        return copy;
    }
    fs::path dir, out;
};

TEST_F(GraphicsFailure, TheUnchangedShaderCopyRenders) {
    // The control for the cases below: a faithful copy of the sources renders normally.
    const fs::path copy = dir / "shaders";
    fs::copy(CLEARVIEW_SHADER_SOURCE_DIR, copy, fs::copy_options::recursive);
    const auto r = test::runCli(renderArgs(), {"CLEARVIEW_SHADER_DIR=" + copy.string()});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::exists(out));
}

TEST_F(GraphicsFailure, ShaderThatDoesNotCompileNamesItsFileAndLine) {
    int line = 0;
    const fs::path copy = shadersWith("composite.frag", line, "this is not GLSL;");
    const auto r = test::runCli(renderArgs(), {"CLEARVIEW_SHADER_DIR=" + copy.string()});
    expectGraphicsFailure(r, "composite.frag:" + std::to_string(line));
}

TEST_F(GraphicsFailure, ErrorInAnIncludedFileNamesThatFile) {
    int line = 20;
    const fs::path copy = shadersWith("lib/shading.glsl", line, "float broken = ;");
    const auto r = test::runCli(renderArgs(), {"CLEARVIEW_SHADER_DIR=" + copy.string()});
    expectGraphicsFailure(r, "lib/shading.glsl:20");
}

TEST_F(GraphicsFailure, MissingShaderFile) {
    const fs::path copy = dir / "shaders";
    fs::copy(CLEARVIEW_SHADER_SOURCE_DIR, copy, fs::copy_options::recursive);
    fs::remove(copy / "extract.frag");
    const auto r = test::runCli(renderArgs(), {"CLEARVIEW_SHADER_DIR=" + copy.string()});
    expectGraphicsFailure(r, "extract.frag");
}

TEST_F(GraphicsFailure, NoOpenGl45) {
    // Mesa can be told to offer only GL 3.3; other drivers ignore the variable.
    const auto r = test::runCli(renderArgs(), {"MESA_GL_VERSION_OVERRIDE=3.3"});
    if (r.status == 0)
        GTEST_SKIP() << "this GL driver is not Mesa; it ignores MESA_GL_VERSION_OVERRIDE";
    expectGraphicsFailure(r, "OpenGL 4.5");
}

TEST_F(GraphicsFailure, MetadataNeedsNoGl) {
    const auto r = test::runCli({"--dicom", CLEARVIEW_SAMPLE_DIR "/head", "--info"},
                                {"MESA_GL_VERSION_OVERRIDE=3.3"});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("\"dims\""), std::string::npos);
}

TEST_F(GraphicsFailure, ImageBeyondTheGpuLimit) {
    const auto r = test::runCli(renderArgs({"--size", "40000x100"}));
    expectGraphicsFailure(r, "limit");
}

TEST_F(GraphicsFailure, GpuMemoryRunsOut) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    GTEST_SKIP() << "sanitizer shadow memory does not fit an address-space limit";
#else
    // Under a 3 GB address-space limit the layer images of a 6000x6000 frame cannot be allocated
    // (llvmpipe keeps GPU memory in ours).
    const auto r =
        test::runCli(renderArgs({"--size", "6000x6000"}), {}, {.addressSpaceBytes = 3'072'000'000});
    if (r.status == 0)
        GTEST_SKIP() << "this GPU's memory lies outside the process: nothing ran out";
    expectGraphicsFailure(r, "memory");
#endif
}

}  // namespace
}  // namespace clearview
