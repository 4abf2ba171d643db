// Where the tests read and write: the shared data (../shared/data, used in place and read-only:
// docs/TESTING.md, "Data") and the build's test output folder. A checkout without the shared data
// still builds and runs every test that needs none; a test that needs it starts with
// REQUIRE_SHARED_DATA() (or its fixture's SetUp does) and skips, saying what is missing, instead
// of failing on the first file it cannot open.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace clearview::test {

// The shared data folder: $CLEARVIEW_SHARED_DATA when set (a test run pointed elsewhere, or at
// nothing to check the skips), else the one CMake found beside the source tree.
std::string sharedDataRoot();
// <root>/<relative>.
std::string sharedData(const std::string& relative);
// Whether the shared data is there (its SOURCES.md, which every copy of it carries).
bool haveSharedData();
// Why a test that needs it skips: the folder looked for and how to provide it.
std::string sharedDataAbsent();

// The build's test output folder ($CLEARVIEW_TEST_OUTPUT when set, as the runs under another user
// need a folder of their own), made if missing.
std::string outputDir();
// <output folder>/<folder>/<name>, with nothing there yet (what an earlier run left there is
// removed) and its folder made: where a test writes one output of its own.
std::filesystem::path freshOutputPath(const std::string& folder, const std::string& name);

}  // namespace clearview::test

#define REQUIRE_SHARED_DATA()                                      \
    do {                                                           \
        if (!::clearview::test::haveSharedData())                  \
            GTEST_SKIP() << ::clearview::test::sharedDataAbsent(); \
    } while (0)
