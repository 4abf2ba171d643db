#include "support/Paths.h"

#include <cstdlib>
#include <filesystem>

namespace clearview::test {

namespace fs = std::filesystem;

namespace {

std::string fromEnvironment(const char* name, const char* fallback) {
    const char* v = std::getenv(name);
    return v && *v ? std::string(v) : std::string(fallback);
}

}  // namespace

std::string sharedDataRoot() {
    return fromEnvironment("CLEARVIEW_SHARED_DATA", CLEARVIEW_SHARED_DATA);
}

std::string sharedData(const std::string& relative) {
    return sharedDataRoot() + "/" + relative;
}

bool haveSharedData() {
    std::error_code ec;
    return fs::is_regular_file(fs::path(sharedDataRoot()) / "SOURCES.md", ec);
}

std::string sharedDataAbsent() {
    return "the shared data is absent (" + sharedDataRoot() +
           "/SOURCES.md not found): put the shared data folder at ../shared/data beside the "
           "source tree, or name it with -DCLEARVIEW_SHARED_DATA=DIR or $CLEARVIEW_SHARED_DATA "
           "(docs/TESTING.md, \"Data\")";
}

std::string outputDir() {
    const fs::path dir = fromEnvironment("CLEARVIEW_TEST_OUTPUT", CLEARVIEW_TEST_OUTPUT);
    fs::create_directories(dir);
    return dir.string();
}

fs::path freshOutputPath(const std::string& folder, const std::string& name) {
    const fs::path d = fs::path(outputDir()) / folder;
    fs::create_directories(d);
    fs::remove_all(d / name);
    return d / name;
}

}  // namespace clearview::test
