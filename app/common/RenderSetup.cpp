#include "app/common/RenderSetup.h"

#include <cstdlib>
#include <iostream>
#include <string_view>

#include "render/Diagnostics.h"
#include "render/gl/ProgramCache.h"

namespace clearview::app {

std::string programCacheFolder() {
    if (const char* env = std::getenv("CLEARVIEW_PROGRAM_CACHE")) {
        const std::string_view v = env;
        return v.empty() || v == "off" ? std::string() : std::string(v);
    }
    // Only absolute folders: the XDG base directory specification ignores relative ones.
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg == '/')
        return std::string(xdg) + "/clearview/programs";
    if (const char* home = std::getenv("HOME"); home && *home == '/')
        return std::string(home) + "/.cache/clearview/programs";
    return {};
}

void setUpRender() {
    render::gl::ProgramCache::instance().setFolder(programCacheFolder());
    render::setDiagnosticSink(
        [](std::string_view message) { std::cerr << "ClearView: " << message << "\n"; });
}

}  // namespace clearview::app
