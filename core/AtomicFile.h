// Writing output files so that a failure never leaves a partial file behind, and so that the
// outputs of one run appear together or not at all.
//
// Every output is first written to an unnamed file in its target's folder (O_TMPFILE, which the
// writer opens as /proc/self/fd/N), where the file system has them; elsewhere to a private
// staging folder beside its target (named ".clearview-tmp-<pid>-XXXXXX", so the temporary names
// are short whatever the target's name). commit() then moves every staged file into place:
// without overwrite by an exclusive link or rename (linkat of the unnamed file, renameat2
// RENAME_NOREPLACE, else link()), so of two programs writing the same new file only one succeeds;
// with overwrite by an exchange that is undone when the file it would replace is not a regular
// file (an unnamed file is given a name in a staging folder for that moment only). When any
// output cannot be moved into place, the ones already moved are taken back. A run killed outright
// (kill -9) leaves nothing of an unnamed file; it leaves a staging folder, which the next run
// writing into that folder removes, knowing from the pid in the name that its process no longer
// runs.
#pragma once

#include <sys/types.h>

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace clearview {

// A file or folder a run reads, which no output may replace (or, for a folder, lie inside).
struct ProtectedPath {
    std::string path;
    std::string what;  // "the volume", "the DICOM series folder": for the message
};

// What a run must never write over: files (by path and by identity, so a hard link counts) and
// folder trees (a DICOM series' folder).
struct ProtectedPaths {
    std::vector<ProtectedPath> files;
    std::vector<ProtectedPath> folders;
};

// The outputs of one run. Not copyable; the destructor removes whatever was staged and not
// committed (nothing becomes visible then).
class OutputFiles {
  public:
    explicit OutputFiles(bool overwrite, ProtectedPaths protect = {});
    ~OutputFiles();
    OutputFiles(const OutputFiles&) = delete;
    OutputFiles& operator=(const OutputFiles&) = delete;

    // Checks `target` (its folder exists; it is not a folder, device, pipe or other non-regular
    // file; it exists only with overwrite; it is none of the run's inputs and not inside a
    // protected folder; no other output of this run names it) and returns the path of a
    // temporary file, not yet existing, that the caller writes the output to. `what` names the
    // output in messages ("--out"). Throws OutputError naming the file and the reason.
    std::string stage(const std::string& target, const std::string& what = "");

    // Runs `writer` with the temporary path staged for `target` (a path it may open, truncate and
    // write, never rename or remove); what it throws is thrown again with the temporary's path
    // replaced by the target's (the name the user knows). Only an output whose writer returned is
    // committed.
    void write(const std::string& target,
               const std::function<void(const std::string& temporary)>& writer);

    // Moves every staged output into place, all of them or none. Throws OutputError naming the
    // file that could not be placed (nothing of this run is visible then).
    void commit();

    // The targets, as given to stage().
    std::vector<std::string> targets() const;

  private:
    struct Output {
        std::string target;    // as given
        std::string resolved;  // absolute, symbolic links resolved
        std::string staged;  // the temporary file: /proc/self/fd/N of `fd`, or in a staging folder
        int fd = -1;         // the unnamed file (O_TMPFILE), -1 for a named temporary
        bool written = false;  // its writer returned
        std::string what;
        bool existed = false;  // and then its identity and permissions, which the new file keeps
        dev_t dev = 0;
        ino_t ino = 0;
        mode_t mode = 0644;
    };
    std::string stagingFolder(const std::string& folder, const std::string& target);
    void nameUnnamed(Output& o, std::size_t index);
    void discard() noexcept;

    bool overwrite_;
    ProtectedPaths protect_;
    std::vector<Output> outputs_;
    std::map<std::string, std::string> staging_;  // target folder -> staging folder
    std::vector<std::string> swept_;              // folders whose stale temporaries were looked for
    std::vector<int> slots_;                      // the signal handler's record of them
    bool committed_ = false;
};

// What a file that is not a regular one is, in words ("a device", "a folder", "a named pipe
// (FIFO)"), for messages; `mode` as stat gives it.
std::string fileKind(mode_t mode);

// The checks stage() makes, without staging anything: to refuse an output before long work.
void checkOutputFile(const std::string& target, bool overwrite, const ProtectedPaths& protect = {});

// One file written through OutputFiles. With overwrite false an existing target is refused.
// Throws OutputError naming the file and the system's reason ("No space left on device"). To a
// temporary of this process (a path stage() returned) the bytes are written straight: it already
// makes them atomic.
void writeFileAtomic(const std::string& path, std::string_view bytes, bool overwrite = true);

// What `writer` writes to the path it is given (an anonymous file in memory), for libraries that
// write through stdio and do not report its errors: on a full disk they leave a short file and
// say nothing. The bytes then go to their file with writeFileAtomic, which reports the system's
// reason. Throws what `writer` throws (OutputError naming `target` and "File too large" where it
// failed on the file size limit), or OutputError when there is no memory for the file.
std::string bytesWrittenBy(const std::string& target,
                           const std::function<void(const std::string& path)>& writer);

// Every temporary name starts with this, followed by the writing process's pid and '-'.
inline constexpr std::string_view kTemporaryPrefix = ".clearview-tmp-";

// Removes from `folder` the staging folders of processes that no longer run (left by a run that
// was killed). Returns how many were removed; folders of running processes are left alone.
int removeStaleTemporaries(const std::string& folder);

// For a command-line program: on SIGINT, SIGTERM, SIGHUP and SIGQUIT the staged temporaries are
// removed before the signal ends the process (a commit under way is finished first; a crash
// signal removes them too, then takes its default action), and SIGXFSZ
// is ignored so that a file size limit makes a write fail with a message instead of killing.
void removeTemporariesOnSignals();

}  // namespace clearview
