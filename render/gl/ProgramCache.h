// Linked GLSL programs kept on disk as driver binaries (glGetProgramBinary / glProgramBinary), so
// that a second start of the same layer plan compiles nothing. An entry is keyed by the driver
// (GL_VENDOR, GL_RENDERER, GL_VERSION) and the program's whole source (every stage after
// preprocessing: the includes, the shared constants and the plan's #defines), and is never
// trusted: its header, lengths, driver, source and checksum must all match, the driver must offer
// the binary's format, and the binary must link; otherwise the program is compiled from source and
// the entry written anew. Entries are written atomically (a temporary renamed into place,
// core/AtomicFile.h), so processes sharing the folder never read half an entry.
//
// The folder is the application's to choose (render reads no environment): it calls setFolder()
// before the first program is built (app/common/RenderSetup.h says where the programs keep it);
// until then there is no cache. Entries are read as the inputs are (core/BoundedFile.h):
// only a regular file of at most kMaxEntryBytes, opened without waiting, so a named pipe or a
// device planted in the folder is an entry ignored, never a hang. Without a folder, or one that
// cannot be written, or a driver that offers no binary format (Mesa with its own shader cache
// disabled), programs are compiled from source as before: the cache never makes a build fail.
#pragma once

#include <epoxy/gl.h>

#include <cstddef>
#include <mutex>
#include <string>
#include <string_view>

#include "render/gl/GlObjects.h"

namespace clearview::render::gl {

// What the cache did in this process (or since resetStats()); wall-clock milliseconds.
struct ProgramCacheStats {
    int compiled = 0;  // programs built from source
    int loaded = 0;    // programs linked from a cached binary
    int rejected = 0;  // entries found and ignored (corrupt, truncated, foreign, failed to link)
    int stored = 0;    // entries written
    double compileMs = 0;  // building from source: compile + link (+ storing the binary)
    double loadMs = 0;     // reading entries and glProgramBinary
};

class ProgramCache {
  public:
    // The process's cache; no folder until the application sets one.
    static ProgramCache& instance();

    // Points the cache at `folder` (the application's choice; tests use a temporary one); empty
    // disables it.
    void setFolder(std::string folder);
    std::string folder() const;

    // A linked program from the entry for `source` under the current context's driver, or an
    // empty handle (no cache, no entry, or an entry ignored: counted in stats().rejected).
    // Needs a current GL context.
    ProgramHandle load(std::string_view source);
    // Writes `program`'s binary as the entry for `source`. Never throws: a folder that cannot be
    // written leaves the cache unused for the rest of the process.
    void store(GLuint program, std::string_view source);
    // The path of the entry for `source` under the current context's driver ("" without cache).
    std::string entryPath(std::string_view source) const;

    // Accounting for ShaderProgram: a program built from source in `ms` milliseconds.
    void countCompiled(double ms);
    ProgramCacheStats stats() const;
    void resetStats();

  private:
    ProgramCache() = default;
    mutable std::mutex mutex_;
    std::string folder_;
    bool writable_ = true;  // false after a failed write: no further attempts
    ProgramCacheStats stats_;
};

// An entry's bytes, as store() writes them: a header (magic, version, the binary's format, the
// three lengths, a checksum), then the driver identity, the source and the binary. Tests make
// foreign and damaged entries with it.
std::string encodeProgramEntry(std::string_view driver, std::string_view source, GLenum format,
                               std::string_view binary);

// The driver as the cache keys it: "GL_VENDOR\nGL_RENDERER\nGL_VERSION" of the current context.
std::string driverIdentity();

}  // namespace clearview::render::gl
