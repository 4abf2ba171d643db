// The base layer's shared helpers (core/): text formatting, trims, flushing, the parallel loop.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <clocale>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <vector>

#include "core/AtomicFile.h"
#include "core/Parallel.h"
#include "core/Text.h"

namespace clearview {
namespace {

TEST(CoreText, NumbersAreWrittenAsPrintfGWouldWholeOnesWhole) {
    EXPECT_EQ(formatNumber(0.25), "0.25");
    EXPECT_EQ(formatNumber(1.0 / 3.0), "0.333333");
    EXPECT_EQ(formatNumber(1.0 / 3.0, 4), "0.3333");
    EXPECT_EQ(formatNumber(-5), "-5");
    EXPECT_EQ(formatNumber(1234567), "1234567");  // %g would write 1.23457e+06
    EXPECT_EQ(formatNumber(1e300), "1e+300");
    EXPECT_EQ(formatNumber(-0.0), "0");
    EXPECT_EQ(formatNumber(2.5e-7), "2.5e-07");
    EXPECT_EQ(formatNumber(std::numeric_limits<double>::infinity()), "inf");
    EXPECT_EQ(formatFixed(12.5, 2), "12.50");
    EXPECT_EQ(formatFixed(-0.004, 2), "-0.00");
}

TEST(CoreText, ExactNumbersReadBackAsTheSameDouble) {
    for (const double v :
         {0.1, 1.0 / 3.0, -123.456789012345, 6.02214076e23, 2.2250738585072014e-308}) {
        const std::string text = formatExact(v);
        EXPECT_EQ(std::stod(text), v) << text;
    }
    EXPECT_EQ(formatExact(0.1), "0.1");
}

// A German LC_NUMERIC: the system's, else one made with localedef into a folder of the test's.
bool germanNumbers(const std::filesystem::path& folder) {
    if (std::setlocale(LC_NUMERIC, "de_DE.UTF-8"))
        return true;
    std::filesystem::create_directories(folder);
    const std::string make =
        "localedef -i de_DE -f UTF-8 '" + (folder / "de_DE.UTF-8").string() + "' >/dev/null 2>&1";
    if (std::system(make.c_str()) != 0)
        return false;
    ::setenv("LOCPATH", folder.c_str(), 1);
    return std::setlocale(LC_NUMERIC, "de_DE.UTF-8") != nullptr;
}

TEST(CoreText, NumbersIgnoreTheUsersLocale) {
    // A German desktop writes "0,5" through printf; sessions and headers must still say "0.5".
    const char* was = std::setlocale(LC_NUMERIC, nullptr);
    const std::string saved = was ? was : "C";
    const std::filesystem::path folder =
        std::filesystem::temp_directory_path() / ("clearview-locale-" + std::to_string(::getpid()));
    if (!germanNumbers(folder))
        GTEST_SKIP() << "no de_DE.UTF-8 locale and no localedef to make one";
    char printed[16];
    std::snprintf(printed, sizeof printed, "%g", 0.5);
    const std::string half = formatNumber(0.5), fixed = formatFixed(2.25, 2);
    std::setlocale(LC_NUMERIC, saved.c_str());
    ::unsetenv("LOCPATH");
    std::filesystem::remove_all(folder);
    EXPECT_EQ(std::string(printed), "0,5") << "the locale is German: printf writes a comma";
    EXPECT_EQ(half, "0.5");
    EXPECT_EQ(fixed, "2.25");
}

TEST(CoreText, TrimAndLower) {
    EXPECT_EQ(trim("  a b \t\r\n"), "a b");
    EXPECT_EQ(trim(" \t "), "");
    EXPECT_EQ(trim(std::string_view("1.2.3\0 ", 7), std::string_view(" \0", 2)), "1.2.3");
    EXPECT_EQ(lower("Content-Type: ÄB"), "content-type: Äb");  // ASCII letters only
}

TEST(CoreFiles, SyncToDiskFlushesAFileAndSaysWhereItCannot) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("clearview-core-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::filesystem::path file = dir / "x.bin";
    std::ofstream(file) << "data";
    EXPECT_TRUE(syncToDisk(file.string()));
    EXPECT_TRUE(syncToDisk(dir.string()));  // a folder's entries
    errno = 0;
    EXPECT_FALSE(syncToDisk((dir / "absent").string()));
    EXPECT_EQ(errno, ENOENT);
    std::filesystem::remove_all(dir);
}

TEST(CoreParallel, EveryItemOnceAndAWorkersExceptionReachesTheCaller) {
    setWorkerThreads(4, 1);
    std::vector<std::atomic<int>> seen(1000);
    parallelFor(1000, std::size_t(1) << 30, [&](int b, int e) {
        for (int i = b; i < e; ++i)
            ++seen[std::size_t(i)];
    });
    for (const auto& s : seen)
        ASSERT_EQ(s.load(), 1);
    // A worker running out of memory is an exception in the caller, not std::terminate.
    EXPECT_THROW(parallelFor(1000, std::size_t(1) << 30,
                             [&](int b, int) {
                                 if (b >= 500)
                                     throw std::bad_alloc();
                             }),
                 std::bad_alloc);
    setWorkerThreads(0);
}

}  // namespace
}  // namespace clearview
