// The exit status of ClearView's programs (docs/CLI.md, Exit status): one set of names for the
// CLI's main and the window's main.
#pragma once

namespace clearview::app {

inline constexpr int kExitSuccess = 0;
inline constexpr int kExitUsage = 2;     // bad usage: an unknown option, a value out of range
inline constexpr int kExitInput = 3;     // bad or inconsistent input (or an output not written)
inline constexpr int kExitGraphics = 4;  // no suitable GL

}  // namespace clearview::app
