// The program-binary cache (render/gl/ProgramCache.h): a second renderer of the same plan links
// every program from the cache and draws the same pixels; corrupt, truncated, foreign-driver and
// unlinkable entries, and pipes or devices in their place, are ignored (compiled from source,
// pixels unchanged, the entry rewritten); a folder that cannot be written costs nothing but the
// cache. Each test points the cache at a temporary folder of its own, never at the user's.
#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "GlTestEnvironment.h"
#include "Phantom.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "render/gl/ProgramCache.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;
using render::gl::ProgramCache;
using render::gl::ProgramCacheStats;

constexpr int kW = 96, kH = 72;

std::string readAll(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void writeAll(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

// An entry of this driver taken apart. Header: magic(8) version(4) format(4) three lengths(24)
// checksum(8), then the driver, the source and the binary.
struct Entry {
    bool valid = false;  // the file names this driver
    GLenum format = 0;
    std::string source, binary;
};

Entry readEntry(const fs::path& p) {
    const std::string bytes = readAll(p);
    const std::string driver = render::gl::driverIdentity();
    const std::size_t at = bytes.find(driver);
    Entry e;
    if (bytes.size() < 48 || at == std::string::npos)
        return e;
    std::uint64_t sourceBytes = 0;
    std::memcpy(&e.format, bytes.data() + 12, sizeof e.format);
    std::memcpy(&sourceBytes, bytes.data() + 24, sizeof sourceBytes);
    e.source = bytes.substr(at + driver.size(), sourceBytes);
    e.binary = bytes.substr(at + driver.size() + sourceBytes);
    e.valid = true;
    return e;
}

class ProgramCacheTest : public ::testing::Test {
  protected:
    void SetUp() override {
        REQUIRE_GL();
        GLint formats = 0;
        glGetIntegerv(GL_NUM_PROGRAM_BINARY_FORMATS, &formats);
        if (formats < 1)
            GTEST_SKIP() << "the driver offers no program binary format (GL_NUM_PROGRAM_BINARY_"
                            "FORMATS = 0; Mesa with its shader cache disabled)";
        folder = fs::temp_directory_path() /
                 ("cv-program-cache-" + std::to_string(::getpid()) + "-" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(folder);
        previous = ProgramCache::instance().folder();
        ProgramCache::instance().setFolder(folder.string());
        phantom = test::makeBallPhantom();
    }
    void TearDown() override {
        ProgramCache::instance().setFolder(previous);
        std::error_code ec;
        fs::remove_all(folder, ec);
    }

    // A whole frame of the phantom (skin and bone) by a renderer made now, and what building its
    // programs did.
    render::RgbaImage draw(ProgramCacheStats& stats) {
        ProgramCache::instance().resetStats();
        render::Renderer renderer;
        renderer.setVolume(phantom.volume);
        renderer.setViewport(kW, kH);
        render::ViewSettings s = render::skinBonePreset();
        s.layers[0].isoHu = -500;
        s.layers[1].isoHu = 350;
        s.hasFocusPoint = true;
        s.focusPoint = phantom.centre;
        s.radiusMm = 10;
        renderer.setSettings(s);
        render::RgbaImage image = renderer.renderImage();
        stats = ProgramCache::instance().stats();
        return image;
    }

    std::vector<fs::path> entries() const {
        std::vector<fs::path> out;
        for (const auto& e : fs::directory_iterator(folder))
            if (e.path().extension() == ".glbin")
                out.push_back(e.path());
        return out;
    }

    // Fills the cache with a first renderer's programs; returns its image.
    render::RgbaImage fill() {
        ProgramCacheStats stats;
        render::RgbaImage image = draw(stats);
        EXPECT_GT(stats.compiled, 0);
        EXPECT_EQ(stats.loaded, 0);
        EXPECT_EQ(stats.stored, stats.compiled);
        EXPECT_EQ(int(entries().size()), stats.stored);
        return image;
    }

    // Damages every entry with `damage`, then expects a renderer to ignore them all, compile
    // from source, draw `expected` and write the entries anew (a fourth renderer loads them).
    template <typename Damage>
    void expectIgnored(const render::RgbaImage& expected, Damage damage) {
        const std::vector<fs::path> files = entries();
        ASSERT_FALSE(files.empty());
        for (const fs::path& f : files)
            damage(f);
        ProgramCacheStats stats;
        const render::RgbaImage image = draw(stats);
        EXPECT_EQ(stats.loaded, 0);
        EXPECT_EQ(stats.rejected, int(files.size()));
        EXPECT_EQ(stats.compiled, int(files.size()));
        EXPECT_EQ(stats.stored, int(files.size()));
        EXPECT_EQ(image.pixels, expected.pixels);
        const render::RgbaImage again = draw(stats);
        EXPECT_EQ(stats.compiled, 0);
        EXPECT_EQ(stats.loaded, int(files.size()));
        EXPECT_EQ(again.pixels, expected.pixels);
    }

    fs::path folder;
    std::string previous;
    test::BallPhantom phantom;
};

TEST_F(ProgramCacheTest, SecondRendererLinksEveryProgramFromTheCacheWithTheSamePixels) {
    const render::RgbaImage first = fill();
    ProgramCacheStats stats;
    const render::RgbaImage second = draw(stats);
    EXPECT_EQ(stats.compiled, 0) << "a second start of the same plan compiles nothing";
    EXPECT_EQ(stats.loaded, int(entries().size()));
    EXPECT_EQ(stats.rejected, 0);
    EXPECT_EQ(stats.stored, 0);
    ASSERT_EQ(second.pixels.size(), first.pixels.size());
    EXPECT_EQ(second.pixels, first.pixels);
    // The image is a real frame: the phantom covers the centre, the corners are background.
    const uint8_t* c = first.at(kW / 2, kH / 2);
    const uint8_t* corner = first.at(0, 0);
    EXPECT_NE(std::vector<uint8_t>(c, c + 3), std::vector<uint8_t>(corner, corner + 3));
}

TEST_F(ProgramCacheTest, CorruptEntriesAreIgnored) {
    const render::RgbaImage expected = fill();
    expectIgnored(expected, [](const fs::path& f) {
        std::string bytes = readAll(f);
        bytes[bytes.size() - 7] = char(bytes[bytes.size() - 7] ^ 0x5a);  // inside the binary
        writeAll(f, bytes);
    });
}

TEST_F(ProgramCacheTest, TruncatedEntriesAreIgnored) {
    const render::RgbaImage expected = fill();
    expectIgnored(expected, [](const fs::path& f) {
        const std::string bytes = readAll(f);
        writeAll(f, bytes.substr(0, bytes.size() / 2));
    });
}

TEST_F(ProgramCacheTest, EmptyAndGarbageFilesAreIgnored) {
    const render::RgbaImage expected = fill();
    int n = 0;
    expectIgnored(expected, [&n](const fs::path& f) {
        writeAll(f, ++n % 2 ? std::string() : std::string(4096, 'x'));
    });
}

TEST_F(ProgramCacheTest, PipesAndDevicesPlantedAsEntriesAreIgnoredWithoutWaiting) {
    // A named pipe with no writer would block a plain open() forever, /dev/zero would never end:
    // the cache reads regular files only, so each is an entry ignored and written anew.
    const render::RgbaImage expected = fill();
    int n = 0;
    expectIgnored(expected, [&n](const fs::path& f) {
        fs::remove(f);
        if (++n % 2)
            ASSERT_EQ(::mkfifo(f.c_str(), 0600), 0) << f;
        else
            fs::create_symlink("/dev/zero", f);
    });
}

TEST_F(ProgramCacheTest, EntriesOfAnotherDriverAreIgnored) {
    // Well-formed entries (valid header and checksum) that name another driver: as if the GPU,
    // its driver or Mesa had been replaced since they were written.
    const render::RgbaImage expected = fill();
    expectIgnored(expected, [](const fs::path& f) {
        const Entry e = readEntry(f);
        ASSERT_TRUE(e.valid);
        writeAll(f, render::gl::encodeProgramEntry("Another Vendor\nAnother GPU\n4.6", e.source,
                                                   e.format, e.binary));
    });
}

TEST_F(ProgramCacheTest, BinariesTheDriverRefusesAreCompiledAndRewritten) {
    // Header, driver, source and checksum all right, the binary itself garbage: glProgramBinary
    // fails to link, and the program is compiled from source instead.
    const render::RgbaImage expected = fill();
    expectIgnored(expected, [](const fs::path& f) {
        const Entry e = readEntry(f);
        ASSERT_TRUE(e.valid);
        writeAll(f, render::gl::encodeProgramEntry(render::gl::driverIdentity(), e.source, e.format,
                                                   std::string(2000, '\x17')));
    });
}

TEST_F(ProgramCacheTest, AFolderThatCannotBeWrittenCostsOnlyTheCache) {
    // The cache folder's parent is a plain file: nothing can be created there, whoever runs it.
    fs::create_directories(folder);
    writeAll(folder / "plain-file", "not a folder\n");
    ProgramCache::instance().setFolder((folder / "plain-file" / "programs").string());
    ProgramCacheStats stats;
    const render::RgbaImage first = draw(stats);
    EXPECT_GT(stats.compiled, 0);
    EXPECT_EQ(stats.stored, 0);
    EXPECT_EQ(stats.loaded, 0);
    const render::RgbaImage second = draw(stats);
    EXPECT_GT(stats.compiled, 0);
    EXPECT_EQ(stats.loaded, 0);
    EXPECT_EQ(second.pixels, first.pixels);
    // And with no cache at all, the same pixels again.
    ProgramCache::instance().setFolder("");
    const render::RgbaImage uncached = draw(stats);
    EXPECT_EQ(stats.loaded + stats.stored, 0);
    EXPECT_EQ(uncached.pixels, first.pixels);
}

}  // namespace
}  // namespace clearview
