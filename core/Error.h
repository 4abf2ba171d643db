// The one exception family of ClearView. Loading and API boundaries throw these with a message a
// radiologist can act on (what is wrong, and in which file); main() maps them to exit statuses.
#pragma once

#include <stdexcept>
#include <string>

namespace clearview {

class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Bad, foreign or inconsistent input data (CLI exit status 3).
class InputError : public Error {
  public:
    using Error::Error;
};

// The user cancelled a long operation; nothing was loaded.
class Cancelled : public Error {
  public:
    Cancelled() : Error("cancelled by the user") {}
};

// No suitable OpenGL, a shader that does not build, an incomplete framebuffer (CLI exit 4).
class GraphicsError : public Error {
  public:
    using Error::Error;
};

// Bad command-line or session usage (CLI exit status 2).
class UsageError : public Error {
  public:
    using Error::Error;
};

// Writing an output failed or was refused (an existing file, the input folder).
class OutputError : public Error {
  public:
    using Error::Error;
};

}  // namespace clearview
