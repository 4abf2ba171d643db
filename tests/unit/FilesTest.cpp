// The outputs of a run (staged, all or none, never onto inputs, devices or each other), PNG round
// trips, NRRD headers, DICOM Series Numbers and shader preprocessing: the parts that need no GL
// and no data set.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <type_traits>
#include <vector>

#include "../support/Messages.h"
#include "app/common/OutputPolicy.h"
#include "app/common/PngFile.h"
#include "app/common/Presets.h"
#include "core/AtomicFile.h"
#include "core/Error.h"
#include "io/NrrdReader.h"
#include "io/SeriesSummary.h"
#include "io/VolumeReaders.h"
#include "render/Luts.h"
#include "render/gl/ShaderProgram.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;
using test::messageOf;

fs::path freshDir(const std::string& name) {
    fs::path d =
        fs::temp_directory_path() / ("clearview-test-" + name + "-" + std::to_string(::getpid()));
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

std::size_t entries(const fs::path& d) {
    return std::size_t(std::distance(fs::directory_iterator(d), fs::directory_iterator()));
}

// A pid that no process has any more: a child that has exited and been reaped.
pid_t deadPid() {
    const pid_t child = ::fork();
    if (child == 0)
        ::_exit(0);
    ::waitpid(child, nullptr, 0);
    return child;
}

TEST(AtomicFile, ALegalNameOf254CharactersWorks) {
    // The temporaries live in a staging folder of a short name: the target's length never adds up.
    const fs::path d = freshDir("longname");
    const std::string name = std::string(250, 'n') + ".png";
    ASSERT_EQ(name.size(), 254u);
    writeFileAtomic((d / name).string(), "png bytes", false);
    EXPECT_EQ(slurp(d / name), "png bytes");
    EXPECT_EQ(entries(d), 1u);
    fs::remove_all(d);
}

TEST(OutputFiles, AnUnnamedTemporaryHasNoNameUntilTheCommit) {
    const fs::path d = freshDir("unnamed");
    {
        OutputFiles out(false);
        const std::string tmp = out.stage((d / "a.png").string());
        if (tmp.rfind("/proc/self/fd/", 0) != 0)
            GTEST_SKIP() << "the file system of " << d << " has no unnamed files (O_TMPFILE)";
        out.write((d / "a.png").string(),
                  [](const std::string& t) { std::ofstream(t) << "image"; });
        EXPECT_EQ(entries(d), 0u)
            << "written, and nothing named in the folder (kill -9 leaves none)";
        out.commit();
    }
    EXPECT_EQ(slurp(d / "a.png"), "image");
    EXPECT_EQ(entries(d), 1u);
    {
        // Replacing: named in a staging folder for the exchange only, which goes with it.
        OutputFiles out(true);
        out.stage((d / "a.png").string());
        out.write((d / "a.png").string(),
                  [](const std::string& t) { std::ofstream(t) << "newer"; });
        EXPECT_EQ(entries(d), 1u);
        out.commit();
    }
    EXPECT_EQ(slurp(d / "a.png"), "newer");
    EXPECT_EQ(entries(d), 1u);
    {
        // Dropped: nothing is left; a writer that writes through writeFileAtomic writes straight.
        OutputFiles out(false);
        out.stage((d / "b.json").string());
        out.write((d / "b.json").string(), [](const std::string& t) { writeFileAtomic(t, "{}"); });
    }
    EXPECT_EQ(entries(d), 1u);
    OutputFiles out(false);
    out.stage((d / "b.json").string());
    out.write((d / "b.json").string(), [](const std::string& t) { writeFileAtomic(t, "{}"); });
    out.commit();
    EXPECT_EQ(slurp(d / "b.json"), "{}");
    EXPECT_EQ(entries(d), 2u);
    fs::remove_all(d);
}

TEST(AtomicFile, BytesWrittenByAStdioWriterAreWhatItWrote) {
    const std::string bytes = bytesWrittenBy("x.stl", [](const std::string& path) {
        std::FILE* f = std::fopen(path.c_str(), "wb");
        ASSERT_TRUE(f);
        std::fputs("solid? no: binary", f);
        std::fclose(f);
    });
    EXPECT_EQ(bytes, "solid? no: binary");
    const std::string m = messageOf([] {
        bytesWrittenBy("x.stl", [](const std::string&) { throw OutputError("x.stl: refused"); });
    });
    EXPECT_EQ(m, "x.stl: refused");
}

TEST(OutputFiles, NothingAppearsUnlessEveryOutputWasWritten) {
    const fs::path d = freshDir("allornone");
    fs::create_directories(d / "sub");
    {
        OutputFiles out(false);
        const std::string a = out.stage((d / "a.png").string(), "--out");
        out.stage((d / "sub/b.json").string(), "--save-session");
        out.write((d / "a.png").string(),
                  [](const std::string& tmp) { std::ofstream(tmp) << "image"; });
        EXPECT_TRUE(fs::exists(a)) << "staged";
        EXPECT_FALSE(fs::exists(d / "a.png")) << "not visible before commit";
        // The second output fails: the run ends with an exception, no commit.
    }
    EXPECT_FALSE(fs::exists(d / "a.png"));
    EXPECT_FALSE(fs::exists(d / "sub/b.json"));
    EXPECT_EQ(entries(d), 1u) << "only sub/: no temporary left";
    EXPECT_EQ(entries(d / "sub"), 0u);

    OutputFiles out(false);
    out.stage((d / "a.png").string());
    out.stage((d / "sub/b.json").string());
    EXPECT_THROW(out.commit(), OutputError) << "an output that was never written";
    out.write((d / "a.png").string(),
              [](const std::string& tmp) { std::ofstream(tmp) << "image"; });
    out.write((d / "sub/b.json").string(),
              [](const std::string& tmp) { std::ofstream(tmp) << "{}"; });
    out.commit();
    EXPECT_EQ(slurp(d / "a.png"), "image");
    EXPECT_EQ(slurp(d / "sub/b.json"), "{}");
    EXPECT_EQ(entries(d), 2u);
    EXPECT_EQ(entries(d / "sub"), 1u);
    fs::remove_all(d);
}

TEST(OutputFiles, AFileMadeMeanwhileByAnotherRunIsNotReplacedAndTheOthersAreTakenBack) {
    const fs::path d = freshDir("race");
    OutputFiles out(false);
    for (const char* n : {"a.png", "b.dcm"}) {
        out.stage((d / n).string());
        out.write((d / n).string(), [](const std::string& tmp) { std::ofstream(tmp) << "ours"; });
    }
    std::ofstream(d / "b.dcm") << "theirs";  // another run was quicker
    const std::string m = messageOf([&] { out.commit(); });
    EXPECT_NE(m.find("b.dcm: the file exists already"), std::string::npos) << m;
    EXPECT_FALSE(fs::exists(d / "a.png")) << "a.png was placed first and is taken back";
    EXPECT_EQ(slurp(d / "b.dcm"), "theirs");
    fs::remove_all(d);
}

TEST(OutputFiles, ReplacingKeepsThePermissionsAndTakesBackOnFailure) {
    const fs::path d = freshDir("replace");
    std::ofstream(d / "a.png") << "old a";
    fs::permissions(d / "a.png",
                    fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
    {
        OutputFiles out(true);
        out.stage((d / "a.png").string());
        out.write((d / "a.png").string(),
                  [](const std::string& tmp) { std::ofstream(tmp) << "new a"; });
        out.commit();
    }
    EXPECT_EQ(slurp(d / "a.png"), "new a");
    EXPECT_EQ(fs::status(d / "a.png").permissions() & fs::perms::all,
              fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
    // Replacing two, the second of which turns into a folder meanwhile: the first is restored.
    std::ofstream(d / "b.png") << "old b";
    OutputFiles out(true);
    for (const char* n : {"a.png", "b.png"}) {
        out.stage((d / n).string());
        out.write((d / n).string(), [](const std::string& tmp) { std::ofstream(tmp) << "newer"; });
    }
    fs::remove(d / "b.png");
    fs::create_directory(d / "b.png");
    EXPECT_THROW(out.commit(), OutputError);
    EXPECT_EQ(slurp(d / "a.png"), "new a") << "restored";
    EXPECT_TRUE(fs::is_directory(d / "b.png")) << "a folder is never replaced";
    fs::remove_all(d);
}

TEST(OutputFiles, NeverOntoANonRegularFileEvenWithOverwrite) {
    const fs::path d = freshDir("nonregular");
    ASSERT_EQ(::mkfifo((d / "pipe").c_str(), 0600), 0);
    fs::create_directory(d / "folder");
    fs::create_symlink("/dev/null", d / "to-null");
    for (const std::string& target :
         {std::string("/dev/null"), (d / "pipe").string(), (d / "folder").string(),
          (d / "to-null").string(), (d / "folder/").string()}) {
        OutputFiles out(true);
        const std::string m = messageOf([&] { out.stage(target); });
        EXPECT_NE(m.find(target), std::string::npos) << m;
        EXPECT_TRUE(m.find("not a regular file") != std::string::npos ||
                    m.find("names a folder") != std::string::npos)
            << m;
    }
    struct stat st {};
    ASSERT_EQ(::lstat((d / "pipe").c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the pipe is still a pipe";
    ASSERT_EQ(::stat("/dev/null", &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
    EXPECT_EQ(entries(d), 3u) << "no staging folder left";
    fs::remove_all(d);
}

TEST(OutputFiles, TwoOutputsNamingOneFileAreRefused) {
    const fs::path d = freshDir("twice");
    std::ofstream(d / "x.png") << "keep";
    fs::create_symlink(d / "x.png", d / "link.png");
    fs::create_hard_link(d / "x.png", d / "hard.png");
    for (const fs::path& second :
         {d / "x.png", d / "link.png", d / "hard.png", d / "." / "x.png"}) {
        OutputFiles out(true);
        out.stage((d / "x.png").string(), "--out");
        const std::string m = messageOf([&] { out.stage(second.string(), "--save-session"); });
        EXPECT_NE(m.find("named by two outputs of this run (--out and --save-session)"),
                  std::string::npos)
            << m;
    }
    EXPECT_EQ(slurp(d / "x.png"), "keep");
    fs::remove_all(d);
}

TEST(OutputFiles, InputsAreProtectedByPathAndIdentity) {
    const fs::path d = freshDir("inputs");
    fs::create_directories(d / "dicom/sub");
    std::ofstream(d / "ct.mha") << "volume";
    std::ofstream(d / "mesh.ply") << "mesh";
    fs::create_hard_link(d / "mesh.ply", d / "mesh-alias.ply");
    fs::create_symlink(d / "ct.mha", d / "ct-link.mha");
    ProtectedPaths p;
    p.files = {{(d / "ct.mha").string(), "the volume"},
               {(d / "mesh.ply").string(), "the mesh file of a layer"}};
    p.folders = {{(d / "dicom").string(), "the DICOM folder"}};
    struct Case {
        fs::path target;
        const char* says;
    };
    for (const Case& c :
         {Case{d / "ct.mha", "is the volume of this run"}, Case{d / "ct-link.mha", "is the volume"},
          Case{d / "mesh-alias.ply", "is the mesh file of a layer"},
          Case{d / "dicom/out.png", "refusing to write into the DICOM folder"},
          Case{d / "dicom/sub/out.png", "refusing to write into the DICOM folder"},
          Case{d / "dicom/sub/../out.png", "refusing to write into the DICOM folder"}}) {
        const std::string m = messageOf([&] { checkOutputFile(c.target.string(), true, p); });
        EXPECT_NE(m.find(c.says), std::string::npos) << c.target << ": " << m;
    }
    EXPECT_EQ(slurp(d / "ct.mha"), "volume");
    // The volume file's folder is not protected, nor a folder beside the DICOM folder.
    fs::create_directories(d / "renders");
    fs::create_directories(d / "dicom-renders");
    EXPECT_NO_THROW(checkOutputFile((d / "a.png").string(), false, p));
    EXPECT_NO_THROW(checkOutputFile((d / "renders/a.png").string(), false, p));
    EXPECT_NO_THROW(checkOutputFile((d / "dicom-renders/a.png").string(), false, p));
    fs::remove_all(d);
}

TEST(OutputFiles, LeftoversOfAKilledRunAreRemovedAndThoseOfARunningOneKept) {
    const fs::path d = freshDir("leftovers");
    const fs::path dead =
        d / (std::string(kTemporaryPrefix) + std::to_string(deadPid()) + "-AbC123");
    const fs::path alive =
        d / (std::string(kTemporaryPrefix) + std::to_string(::getppid()) + "-XyZ789");
    for (const fs::path& f : {dead, alive}) {
        fs::create_directory(f);
        std::ofstream(f / "0.png") << "partial";
    }
    std::ofstream(d / ".clearview-tmp-notapid") << "not ours";
    writeFileAtomic((d / "new.png").string(), "whole", false);
    EXPECT_FALSE(fs::exists(dead)) << "the killed run's staging folder is gone";
    EXPECT_TRUE(fs::exists(alive / "0.png")) << "a running process's is left alone";
    EXPECT_TRUE(fs::exists(d / ".clearview-tmp-notapid"));
    EXPECT_EQ(slurp(d / "new.png"), "whole");
    EXPECT_EQ(removeStaleTemporaries(d.string()), 0);
    fs::remove_all(d);
}

TEST(OutputFiles, MessagesNameTheTargetNotItsTemporary) {
    const fs::path d = freshDir("messages");
    OutputFiles out(false);
    const std::string tmp = out.stage((d / "view.png").string());
    const std::string m = messageOf([&] {
        out.write((d / "view.png").string(), [](const std::string& t) {
            throw OutputError(t + ": writing failed (disk full)");
        });
    });
    EXPECT_NE(m.find((d / "view.png").string() + ": writing failed (disk full)"), std::string::npos)
        << m;
    EXPECT_EQ(m.find(kTemporaryPrefix), std::string::npos) << m;
    fs::remove_all(d);
}

TEST(OutputFiles, AFolderOneMayNotWriteIntoIsRefusedNamingTheFile) {
    if (::geteuid() == 0)
        GTEST_SKIP() << "running as root: permissions do not keep root out";
    const fs::path d = freshDir("readonly");
    fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
    OutputFiles out(false);
    const std::string m = messageOf([&] { out.stage((d / "a.png").string()); });
    fs::permissions(d, fs::perms::owner_all);
    EXPECT_EQ(m.rfind((d / "a.png").string() + ": cannot create a file in the folder", 0), 0u) << m;
    fs::remove_all(d);
}

TEST(OutputPolicy, RunInputsProtectEveryFileReadButNotAVolumesFolder) {
    const fs::path d = freshDir("policy");
    fs::create_directories(d / "renders");
    std::ofstream(d / "ct.mhd")
        << "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_SHORT\n"
           "ElementDataFile = ct.raw\n";
    std::ofstream(d / "ct.raw") << std::string(16, '\0');
    std::ofstream(d / "names.tsv") << "1\tliver\n";
    std::ofstream(d / "tf.json") << "{}";
    std::ofstream(d / "s.json") << "{}";
    app::StudyRequest r;
    r.volumeFile = (d / "ct.mhd").string();
    r.labelNames = (d / "names.tsv").string();
    render::ViewSettings v = app::skinBonePreset();
    render::Layer tf;
    tf.source = render::LayerSource::Volume;
    tf.transferFunction = (d / "tf.json").string();
    v.layers.push_back(tf);
    const ProtectedPaths p =
        app::runInputs(r, nullptr, v, {{(d / "s.json").string(), "the session file"}});
    for (const char* n : {"ct.mhd", "ct.raw", "names.tsv", "tf.json", "s.json"})
        EXPECT_THROW(app::checkOutputPath((d / n).string(), p, true), OutputError) << n;
    EXPECT_NO_THROW(app::checkOutputPath((d / "a.png").string(), p, false));
    EXPECT_NO_THROW(app::checkOutputPath((d / "renders/a.png").string(), p, false));
    EXPECT_THROW(app::checkOutputPath((d / "nowhere/new.png").string(), p, false), OutputError);
    // A DICOM folder is protected as a tree.
    app::StudyRequest dicom;
    dicom.dicomFolder = (d / "renders").string();
    EXPECT_THROW(app::checkOutputPath((d / "renders/a.png").string(),
                                      app::runInputs(dicom, nullptr, v), true),
                 OutputError);
    fs::remove_all(d);
}

TEST(OutputPolicy, DetachedHeadersNameTheirDataFiles) {
    const fs::path d = freshDir("datafiles");
    std::ofstream(d / "list.mhd") << "NDims = 3\nElementDataFile = LIST\ns1.raw\ns2.raw s3.raw\n";
    std::ofstream(d / "pattern.nhdr")
        << "NRRD0004\ndimension: 3\ndata file: q.%03d 1 5 2\n\nignored: x\n";
    std::ofstream(d / "fmt.nhdr") << "NRRD0004\ndata file: q.%s%n 1 3 1\n\n";
    std::ofstream(d / "attached.nrrd") << "NRRD0004\ndimension: 3\n\n";
    const auto names = [&](const char* f) {
        std::vector<std::string> out;
        for (const std::string& p : app::volumeDataFiles((d / f).string()))
            out.push_back(fs::path(p).filename().string());
        return out;
    };
    EXPECT_EQ(names("list.mhd"), (std::vector<std::string>{"s1.raw", "s2.raw", "s3.raw"}));
    EXPECT_EQ(names("pattern.nhdr"), (std::vector<std::string>{"q.001", "q.003", "q.005"}));
    EXPECT_TRUE(names("fmt.nhdr").empty()) << "never a format string";
    EXPECT_TRUE(names("attached.nrrd").empty());
    EXPECT_TRUE(app::volumeDataFiles("/dev/zero").empty()) << "only regular files are read";
    fs::remove_all(d);
}

TEST(Png, RoundTripKeepsEveryByte) {
    const fs::path d = freshDir("png");
    render::RgbaImage img;
    img.width = 7;
    img.height = 5;
    for (int i = 0; i < 7 * 5 * 4; ++i)
        img.pixels.push_back(uint8_t(i * 37));
    app::writePng((d / "t.png").string(), img);
    const render::RgbaImage back = app::readPng((d / "t.png").string());
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.height, 5);
    EXPECT_EQ(back.pixels, img.pixels);
    std::ofstream(d / "fake.png") << "not a png";
    EXPECT_THROW(app::readPng((d / "fake.png").string()), InputError);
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

// A raw NRRD of 4x3x2 voxels of type T holding `values` (cycled), in either byte order.
template <class T>
fs::path writeRawNrrd(const std::string& name, const char* type, bool bigEndian,
                      const std::vector<double>& values) {
    fs::path file = fs::path(testing::TempDir()) / name;
    std::ofstream out(file, std::ios::binary);
    out << "NRRD0004\ndimension: 3\nsizes: 4 3 2\ntype: " << type
        << "\nencoding: raw\nendian: " << (bigEndian ? "big" : "little")
        << "\nspace: left-posterior-superior\nspace directions: (1,0,0) (0,1,0) (0,0,1)\n"
           "space origin: (0,0,0)\n\n";
    for (int n = 0; n < 24; ++n) {
        const T x = T(values[std::size_t(n) % values.size()]);
        unsigned char b[sizeof(T)];
        std::memcpy(b, &x, sizeof(T));
        if (bigEndian)
            std::reverse(b, b + sizeof(T));
        out.write(reinterpret_cast<const char*>(b), sizeof(T));
    }
    return file;
}

template <class T>
void expectEveryValueRead(const char* type, std::vector<double> values) {
    values.erase(std::remove_if(values.begin(), values.end(),
                                [](double v) {
                                    return v < double(std::numeric_limits<T>::lowest()) ||
                                           v > double(std::numeric_limits<T>::max()) ||
                                           (std::is_integral_v<T> && v != std::floor(v));
                                }),
                 values.end());
    for (const bool big : {false, true}) {
        const Volume v = io::readVolumeFile(
            writeRawNrrd<T>(std::string("types-") + type + (big ? "-big" : "") + ".nrrd", type, big,
                            values)
                .string());
        ASSERT_EQ(v.voxels.size(), 24u) << type;
        for (std::size_t n = 0; n < 24; ++n) {
            const double x = double(T(values[n % values.size()]));
            // Clamped to 16 bits, then rounded half away from zero.
            const auto want = int16_t(std::lround(std::clamp(x, -32768.0, 32767.0)));
            EXPECT_EQ(v.voxels[n], want) << type << (big ? " big" : " little") << " value " << x;
        }
    }
}

TEST(VolumeFile, EveryVoxelTypeInEitherByteOrderReadsItsValues) {
    // The types a NRRD may hold (our reader takes no 64-bit integers from it), little and big.
    const std::vector<double> values{0,     1,      -1,    127,    -128,  255,   300,  -300,
                                     32767, -32768, 40000, -40000, 65535, 2.5,   -2.5, 0.49999,
                                     -0.5,  1e6,    -7,    1000,   12.25, 99.75, 3,    -3000};
    expectEveryValueRead<int8_t>("signed char", values);
    expectEveryValueRead<uint8_t>("uchar", values);
    expectEveryValueRead<int16_t>("short", values);
    expectEveryValueRead<uint16_t>("ushort", values);
    expectEveryValueRead<int32_t>("int", values);
    expectEveryValueRead<uint32_t>("uint", values);
    expectEveryValueRead<float>("float", values);
    expectEveryValueRead<double>("double", values);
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
    for (const char* text : bad)
        EXPECT_THROW(io::parseNrrdHeader(text, "bad.nhdr"), InputError) << text;
}

TEST(Nrrd, DataFilePatternsAreNeverFormatStrings) {
    // Found by fuzzing: "data file: quarter.%t ..." went to snprintf as a format string.
    for (const char* pattern : {"quarter.%t 1 3 1", "x%s 1 3 1", "x%d%d 1 3 1", "x%n 1 3 1"}) {
        const std::string header =
            std::string(
                "NRRD0004\ndimension: 3\nsizes: 2 2 3\ntype: short\nencoding: raw\n"
                "data file: ") +
            pattern + "\n\n";
        EXPECT_THROW(io::parseNrrdHeader(header, "x.nhdr"), InputError) << pattern;
    }
    const io::NrrdHeader h = io::parseNrrdHeader(
        "NRRD0004\ndimension: 3\nsizes: 2 2 3\ntype: short\nencoding: raw\ndata file: s%03d.raw 8 "
        "12 2\n\n",
        "x.nhdr");
    EXPECT_EQ(h.dataFiles, (std::vector<std::string>{"s008.raw", "s010.raw", "s012.raw"}));
}

// A Series Number is a DICOM IS (PS3.5): spaces around it, a sign, digits, 32 bits; anything
// else is no number, never a number read up to the garbage.
TEST(SeriesNumber, ParsesAnIsAndNothingElse) {
    EXPECT_EQ(io::parseSeriesNumber("201"), 201);
    EXPECT_EQ(io::parseSeriesNumber("  12 "), 12);
    EXPECT_EQ(io::parseSeriesNumber("+7"), 7);
    EXPECT_EQ(io::parseSeriesNumber("-3"), -3);
    EXPECT_EQ(io::parseSeriesNumber("0001"), 1);
    EXPECT_EQ(io::parseSeriesNumber("2147483647"), 2147483647);
    EXPECT_EQ(io::parseSeriesNumber("-2147483648"), -2147483647 - 1);
    for (const char* none : {"", "   ", "1.5", "99999999999", "2147483648", "-2147483649", "12a",
                             "a12", "1 2", "1\\2", "+", "-", "+-3", "--3", "\t12", "1e3"})
        EXPECT_EQ(io::parseSeriesNumber(none), std::nullopt) << '"' << none << '"';
}

TEST(SeriesNumber, ShownAsItsDigitsAndEmptyWhenAbsent) {
    EXPECT_EQ(io::seriesNumberText(201), "201");
    EXPECT_EQ(io::seriesNumberText(-3), "-3");
    EXPECT_EQ(io::seriesNumberText(io::parseSeriesNumber(" +0007 ")), "7");
    EXPECT_EQ(io::seriesNumberText(std::nullopt), "");
}

// By number, those without one last; the order they came in among equals (an archive's).
TEST(SeriesNumber, SortsByNumberStablyThoseWithoutOneLast) {
    std::vector<io::SeriesSummary> series;
    for (const auto& [uid, number] : std::vector<std::pair<std::string, std::optional<int>>>{
             {"a", std::nullopt}, {"b", 10}, {"c", 2}, {"d", std::nullopt}, {"e", 2}, {"f", -1}})
        series.push_back({uid, "CT", "", number});
    io::sortBySeriesNumber(series);
    std::string order;
    for (const io::SeriesSummary& s : series)
        order += s.seriesUid;
    EXPECT_EQ(order, "fcebad");
    // A number beyond what a placeholder for "none" could be still comes before none.
    std::vector<io::SeriesSummary> large = {{"none", "", "", std::nullopt},
                                            {"max", "", "", 2147483647}};
    io::sortBySeriesNumber(large);
    EXPECT_EQ(large.front().seriesUid, "max");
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
}  // namespace clearview
