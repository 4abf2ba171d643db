// What each ClearView program (and each test program) tells render at start, render holding no
// policy of its own: where the compiled GLSL programs are kept (render/gl/ProgramCache.h) and
// where render's diagnostics go (render/Diagnostics.h), and where it reads its GLSL from: the
// embedded copies, or the folder $CLEARVIEW_SHADER_DIR names (a source tree's shaders/).
//
// The program cache folder: $CLEARVIEW_PROGRAM_CACHE when set (empty or "off": no cache), else
// $XDG_CACHE_HOME/clearview/programs, else $HOME/.cache/clearview/programs, else none.
#pragma once

#include <string>

namespace clearview::app {

// The program cache folder the environment names, as above; empty: no cache.
std::string programCacheFolder();

// Points the process's program cache at programCacheFolder(), its shaders at
// $CLEARVIEW_SHADER_DIR when set, and prints render's diagnostics on stderr ("ClearView: MESSAGE").
// Call before the first renderer is made.
void setUpRender();

}  // namespace clearview::app
