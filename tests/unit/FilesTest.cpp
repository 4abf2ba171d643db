// Atomic writes, output rules, PNG round trips, NRRD headers and shader preprocessing: the parts
// that need no GL and no data set.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "app/common/OutputPolicy.h"
#include "io/NrrdReader.h"
#include "io/data/AtomicFile.h"
#include "io/data/Error.h"
#include "render/Luts.h"
#include "render/PngImage.h"
#include "render/gl/ShaderProgram.h"

namespace cv {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("clearview-test-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(AtomicFile, WritesWholeFileAndLeavesNoTemporary) {
    const fs::path d = freshDir("atomic");
    writeFileAtomic((d / "a.bin").string(), std::string(100000, 'x'));
    EXPECT_EQ(slurp(d / "a.bin").size(), 100000u);
    EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1);
    EXPECT_THROW(writeFileAtomic((d / "a.bin").string(), "y", false), OutputError);
    EXPECT_EQ(slurp(d / "a.bin").size(), 100000u) << "a refused write leaves the file alone";
    EXPECT_THROW(writeFileAtomic((d / "missing/b.bin").string(), "y"), OutputError);
    fs::remove_all(d);
}

TEST(OutputPolicy, RefusesInputFolderAndExistingFiles) {
    const fs::path d = freshDir("policy");
    fs::create_directories(d / "dicom" / "sub");
    std::ofstream(d / "exists.png") << "x";
    const std::vector<std::string> inputs = {(d / "dicom").string()};
    EXPECT_THROW(app::checkOutputPath((d / "dicom/out.png").string(), inputs, true), OutputError);
    EXPECT_THROW(app::checkOutputPath((d / "dicom/sub/out.png").string(), inputs, true), OutputError);
    EXPECT_THROW(app::checkOutputPath((d / "exists.png").string(), inputs, false), OutputError);
    EXPECT_NO_THROW(app::checkOutputPath((d / "exists.png").string(), inputs, true));
    EXPECT_NO_THROW(app::checkOutputPath((d / "new.png").string(), inputs, false));
    EXPECT_THROW(app::checkOutputPath((d / "nowhere/new.png").string(), inputs, false), OutputError);
    fs::remove_all(d);
}

TEST(Png, RoundTripKeepsEveryByte) {
    const fs::path d = freshDir("png");
    render::RgbaImage img;
    img.width = 7;
    img.height = 5;
    for (int i = 0; i < 7 * 5 * 4; ++i) img.pixels.push_back(uint8_t(i * 37));
    render::writePng((d / "t.png").string(), img);
    const render::RgbaImage back = render::readPng((d / "t.png").string());
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.height, 5);
    EXPECT_EQ(back.pixels, img.pixels);
    std::ofstream(d / "fake.png") << "not a png";
    EXPECT_THROW(render::readPng((d / "fake.png").string()), InputError);
    fs::remove_all(d);
}

TEST(Luts, SkinRunsDarkRedToNearWhiteAndBoneBrownToWhite) {
    const auto& l = render::defaultLuts();
    const auto skin0 = l.skin(0), skin1 = l.skin(1), bone0 = l.bone(0), bone1 = l.bone(1);
    EXPECT_GT(skin0[0], skin0[1] + 0.1) << "dark red-brown";
    EXPECT_LT(skin0[0], 0.5);
    EXPECT_GT(skin1[0] + skin1[1] + skin1[2], 2.8) << "near white";
    EXPECT_LT(bone0[0], 0.3);
    EXPECT_GT(bone0[0], bone0[2]) << "brown";
    EXPECT_GT(bone1[2], 0.97);
    // Lookups interpolate between neighbouring entries.
    const auto mid = l.bone(0.5 / 255.0);
    EXPECT_NEAR(mid[0], 0.5 * (l.bone.entries[0][0] + l.bone.entries[1][0]) / 255.0, 1e-12);
}

TEST(Nrrd, ParsesDetachedHeaderWithNumberedFiles) {
    const io::NrrdHeader h = io::parseNrrdHeader(
        "NRRD0004\ndimension: 3\nsizes: 64 64 93\nspacings: 3.2 3.2 1.5\nendian: little\n"
        "type: short\nencoding: raw\nspace: 3D-left-handed\ndata file: quarter.%d 1 93 1\n\n",
        "q.nhdr");
    EXPECT_EQ(h.sizes[2], 93);
    EXPECT_EQ(h.type, "int16");
    EXPECT_EQ(h.spacing.x, 3.2);
    ASSERT_EQ(h.dataFiles.size(), 93u);
    EXPECT_EQ(h.dataFiles.front(), "quarter.1");
    EXPECT_EQ(h.dataFiles.back(), "quarter.93");
}

TEST(Nrrd, SpaceDirectionsGiveSpacingAndOrientation) {
    const io::NrrdHeader h = io::parseNrrdHeader(
        "NRRD0005\ndimension: 3\nsizes: 2 3 4\ntype: uchar\nencoding: gzip\n"
        "space: right-anterior-superior\nspace directions: (-0.5,0,0) (0,0.7,0) (0,0,2)\n"
        "space origin: (10,20,30)\n\n",
        "x.nrrd");
    EXPECT_NEAR(h.spacing.x, 0.5, 1e-12);
    EXPECT_NEAR(h.direction.m[0][0], -1, 1e-12);
    EXPECT_TRUE(h.rasSpace);
    EXPECT_EQ(h.origin.z, 30);
}

TEST(Nrrd, RejectsHostileHeaders) {
    const char* bad[] = {
        "NRRD0004\ndimension: 3\nsizes: 100000000 100000 100000\ntype: short\nencoding: raw\n\n",
        "NRRD0004\ndimension: 3\nsizes: 4 4 4\ntype: quaternion\nencoding: raw\n\n",
        "NRRD0004\ndimension: 3\nsizes: 4 4 4\ntype: short\nencoding: bzip2\n\n",
        "NRRD0004\ndimension: 2\nsizes: 4 4\ntype: short\nencoding: raw\n\n",
        "NRRD0004\ndimension: 3\nsizes: 4 4 4\ntype: short\nencoding: raw\nspacings: 1 0 1\n\n",
        "NRRD0004\ndimension: 3\nsizes: 4 4 4\ntype: short\nencoding: raw\nspacings: 1 nan 1\n\n",
        "P6 not a nrrd",
    };
    for (const char* text : bad) EXPECT_THROW(io::parseNrrdHeader(text, "bad.nhdr"), InputError) << text;
}

TEST(Nrrd, DataFilePatternsAreNeverFormatStrings) {
    // Found by fuzzing: "data file: quarter.%t ..." went to snprintf as a format string.
    for (const char* pattern : {"quarter.%t 1 3 1", "x%s 1 3 1", "x%d%d 1 3 1", "x%n 1 3 1"}) {
        const std::string header = std::string("NRRD0004\ndimension: 3\nsizes: 2 2 3\ntype: short\nencoding: raw\n"
                                               "data file: ") + pattern + "\n\n";
        EXPECT_THROW(io::parseNrrdHeader(header, "x.nhdr"), InputError) << pattern;
    }
    const io::NrrdHeader h = io::parseNrrdHeader(
        "NRRD0004\ndimension: 3\nsizes: 2 2 3\ntype: short\nencoding: raw\ndata file: s%03d.raw 8 12 2\n\n", "x.nhdr");
    EXPECT_EQ(h.dataFiles, (std::vector<std::string>{"s008.raw", "s010.raw", "s012.raw"}));
}

TEST(ShaderSource, IncludesAreExpandedWithLineMapping) {
    const render::gl::PreprocessedSource src = render::gl::preprocessShader("extract.frag");
    ASSERT_GE(src.files.size(), 3u);
    EXPECT_EQ(src.files[0], "extract.frag");
    EXPECT_EQ(src.text.find("#include"), std::string::npos);
    EXPECT_EQ(src.text.rfind("// Stage 1", 0), 0u) << "the file's opening comment stays first";
    EXPECT_NE(src.text.find("float fieldAtIndex"), std::string::npos);
    EXPECT_NE(src.text.find("#line 1 1"), std::string::npos);
}

TEST(ShaderSource, DriverLogsNameTheOriginalFile) {
    const std::vector<std::string> files = {"composite.frag", "lib/shading.glsl"};
    EXPECT_EQ(render::gl::mapInfoLog("1:42(7): error: syntax error\n", files),
              "lib/shading.glsl:42(7): error: syntax error\n");
    EXPECT_EQ(render::gl::mapInfoLog("0(12) : error C1008: undefined\n", files),
              "composite.frag:12 : error C1008: undefined\n");
}

}  // namespace
}  // namespace cv
