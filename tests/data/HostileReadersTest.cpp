// The readers on the hostile corpus (tests/support/HostileCorpus.h): each input refused with an
// InputError whose message names the file and says what is wrong (key words), within seconds and
// before anything large is allocated (the peak resident memory of the test rises by less than
// 64 MB), or accepted (with the warning it must carry). Each group prints its tally.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/Error.h"
#include "support/HostileCorpus.h"
#include "support/ImageCompare.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;
using test::hostile::Tally;

// The peak resident memory (VmHWM) of this process, in bytes; -1 where it cannot be read.
long long peakResidentBytes() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmHWM:", 0) == 0)
            return std::atoll(line.c_str() + 6) * 1024;
    return -1;
}

// Starts the peak over from the present resident memory (Linux: clear_refs 5); false where the
// system does not allow it.
bool restartPeak() {
    std::ofstream clear("/proc/self/clear_refs");
    clear << "5";
    clear.flush();
    return bool(clear) && peakResidentBytes() >= 0;
}

constexpr long long kMostRefusalMemory = 64ll << 20;

class Hostile : public ::testing::Test, public test::hostile::Corpus {
  protected:
    void SetUp() override {
        dir = fs::path(test::outputDir()) / "hostile-readers" /
              ::testing::UnitTest::GetInstance()->current_test_info()->name();
        fs::remove_all(dir);
        fs::create_directories(dir);
    }

    // The call must throw InputError naming the file (its name) and holding every key word.
    void refused(Tally& t, const fs::path& p, const test::hostile::Call& call,
                 const std::vector<std::string>& words) override {
        const bool measured = restartPeak();
        const long long before = measured ? peakResidentBytes() : 0;
        const auto start = std::chrono::steady_clock::now();
        try {
            call.run();
            ADD_FAILURE() << p.filename() << ": accepted, but should be refused ("
                          << (words.empty() ? "" : words[0]) << ")";
        } catch (const InputError& e) {
            const std::string m = e.what();
            if (std::getenv("CLEARVIEW_SHOW_MESSAGES"))
                std::printf("  %s\n", m.c_str());
            EXPECT_NE(m.find(p.filename().string()), std::string::npos)
                << "the message should name the file: " << m;
            for (const std::string& w : words)
                EXPECT_NE(m.find(w), std::string::npos) << "\"" << w << "\" missing in: " << m;
            ++t.refused;
        } catch (const std::exception& e) {
            ADD_FAILURE() << p.filename() << ": refused with a " << typeid(e).name()
                          << ", not an InputError: " << e.what();
        }
        // Refused at once, never after reading for long (under a sanitizer too), and before the
        // image it claims is allocated.
        EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                  30.0)
            << p.filename() << " took too long";
        if (measured) {
            EXPECT_LT(peakResidentBytes() - before, kMostRefusalMemory)
                << p.filename() << ": refused only after taking "
                << (peakResidentBytes() - before) / (1 << 20) << " MB";
        }
    }
    void accepted(Tally& t, const fs::path& p,
                  const std::function<std::vector<std::string>()>& call,
                  const std::string& warning = "") override {
        try {
            const std::vector<std::string> warnings = call();
            bool found = warning.empty();
            for (const std::string& w : warnings)
                found = found || w.find(warning) != std::string::npos;
            EXPECT_TRUE(found) << p.filename() << ": no warning with \"" << warning << "\"";
            if (!warning.empty() && found)
                ++t.warned;
            ++t.accepted;
        } catch (const std::exception& e) {
            ADD_FAILURE() << p.filename() << ": refused, but should be accepted: " << e.what();
        }
    }
};

// ---- 1. meshes ----
TEST_F(Hostile, Meshes) {
    meshes();
}

// ---- 2. one bounded reader: regular files only, data files only beside their header ----
TEST_F(Hostile, FilesThatAreNotFilesOrLieElsewhere) {
    boundedReading();
}

// ---- 3. sizes decided before allocating, against the volume budget ----
TEST_F(Hostile, DecompressionBombsAndHugeGrids) {
    budget();
}

// ---- 4. volume files that lie ----
TEST_F(Hostile, VolumeFilesThatLie) {
    volumeFiles();
}

// ---- 5. label maps that are not label maps, and their names ----
TEST_F(Hostile, LabelValuesAndNames) {
    labelMaps();
}

// ---- 6. bombs made from the shared data, refused before the image is allocated ----
TEST_F(Hostile, BombsFromRealDataAreRefusedBeforeAllocating) {
    REQUIRE_SHARED_DATA();
    if (!restartPeak())
        std::printf("[corpus] the peak memory cannot be restarted here: not measured\n");
    bombs();
}

// ---- 7. Slicer segment fields that disagree with the voxels ----
TEST_F(Hostile, SegmentFieldsThatDisagreeWithTheVoxelsAreSaid) {
    REQUIRE_SHARED_DATA();
    segmentFields();
}

// ---- 8. files without an orientation ----
TEST_F(Hostile, FilesWithoutOrientationSayItExactlyWhenTheyHaveNone) {
    REQUIRE_SHARED_DATA();
    orientation();
}

// ---- 9. binary STL whose header starts with "solid" ----
TEST_F(Hostile, BinaryStlWithASolidHeaderIsReadAsBinary) {
    REQUIRE_SHARED_DATA();
    solidBinaryStl();
}

}  // namespace
}  // namespace clearview
