// What the programs tell render at start (app/common/RenderSetup.h): the program cache folder the
// environment names, and render's diagnostics handed to the sink set, never printed by render.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "app/common/RenderSetup.h"
#include "render/Diagnostics.h"

namespace clearview {
namespace {

// Sets or unsets one environment variable for the scope, restoring what was there.
class ScopedEnv {
  public:
    ScopedEnv(const char* name, const char* value) : name_(name) {
        if (const char* old = std::getenv(name)) {
            had_ = true;
            old_ = old;
        }
        if (value)
            ::setenv(name, value, 1);
        else
            ::unsetenv(name);
    }
    ~ScopedEnv() {
        if (had_)
            ::setenv(name_, old_.c_str(), 1);
        else
            ::unsetenv(name_);
    }
    ScopedEnv(const ScopedEnv&) = delete;
    ScopedEnv& operator=(const ScopedEnv&) = delete;

  private:
    const char* name_;
    bool had_ = false;
    std::string old_;
};

TEST(RenderSetup, TheEnvironmentNamesTheProgramCacheFolderOrTurnsItOff) {
    {
        const ScopedEnv cache("CLEARVIEW_PROGRAM_CACHE", "/some/where");
        EXPECT_EQ(app::programCacheFolder(), "/some/where");
    }
    {
        const ScopedEnv cache("CLEARVIEW_PROGRAM_CACHE", "off");
        EXPECT_EQ(app::programCacheFolder(), "");
    }
    {
        const ScopedEnv cache("CLEARVIEW_PROGRAM_CACHE", "");
        EXPECT_EQ(app::programCacheFolder(), "");
    }
    const ScopedEnv noCache("CLEARVIEW_PROGRAM_CACHE", nullptr);
    {
        const ScopedEnv xdg("XDG_CACHE_HOME", "/xdg/cache");
        EXPECT_EQ(app::programCacheFolder(), "/xdg/cache/clearview/programs");
    }
    {
        const ScopedEnv xdg("XDG_CACHE_HOME", "relative/cache");  // not absolute: ignored
        const ScopedEnv home("HOME", "/home/someone");
        EXPECT_EQ(app::programCacheFolder(), "/home/someone/.cache/clearview/programs");
    }
    const ScopedEnv noXdg("XDG_CACHE_HOME", nullptr);
    const ScopedEnv noHome("HOME", nullptr);
    EXPECT_EQ(app::programCacheFolder(), "");
}

std::vector<std::string>& received() {
    static std::vector<std::string> messages;
    return messages;
}

TEST(RenderSetup, RenderDiagnosticsGoToTheSinkSetOrNowhere) {
    received().clear();
    render::setDiagnosticSink(nullptr);
    render::diagnostic("dropped");
    render::setDiagnosticSink([](std::string_view m) { received().emplace_back(m); });
    render::diagnostic("shaders x have no uniform \"y\"");
    render::setDiagnosticSink(nullptr);
    render::diagnostic("dropped again");
    ASSERT_EQ(received().size(), 1u);
    EXPECT_EQ(received().front(), "shaders x have no uniform \"y\"");
}

}  // namespace
}  // namespace clearview
