// Reading input files so that no input can block the program, read forever or fill the memory:
// every file ClearView reads (volumes and their data files, label maps, label names, meshes,
// transfer functions, sessions, presets) is opened here. Only regular files are read (a named pipe,
// a device such as /dev/zero, a socket or a folder is refused before anything is read, and opening
// never waits for a writer), and each kind of file has a size limit checked before reading. A
// header that names data files (NRRD, MetaImage) may name only files beside it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace clearview {

// Size limits, in bytes, of the files read whole into memory.
inline constexpr std::uint64_t kMaxTextFileBytes =
    std::uint64_t(16) << 20;  // label names, transfer functions, sessions, presets
inline constexpr std::uint64_t kMaxHeaderBytes =
    std::uint64_t(16) << 20;  // volume headers (with their lists of data files)
inline constexpr std::uint64_t kMaxMeshFileBytes = std::uint64_t(512)
                                                   << 20;  // STL, OBJ, PLY (10 million triangles)
inline constexpr std::uint64_t kNoSizeLimit = ~std::uint64_t(0);

// An input file open for reading, known to be a regular file of at most the size asked for.
// `what` names the kind of file in messages ("the label names file"). Throws InputError naming
// the path and the problem (missing, a folder, a named pipe, a device, unreadable, too large).
class InputFile {
  public:
    InputFile(const std::string& path, const std::string& what,
              std::uint64_t maxBytes = kNoSizeLimit);
    ~InputFile();
    InputFile(const InputFile&) = delete;
    InputFile& operator=(const InputFile&) = delete;

    const std::string& path() const { return path_; }
    std::uint64_t size() const { return size_; }  // bytes, when it was opened

    // Reads up to n bytes at the current position; returns how many were read (fewer only at the
    // end of the file). Throws InputError on a read error.
    std::size_t read(void* buffer, std::size_t n);
    // Moves to byte `offset` from the start.
    void seek(std::uint64_t offset);
    // The whole file (its size is within the limit it was opened with).
    std::string readAll();
    // At most n bytes from the start.
    std::string readHead(std::size_t n);

  private:
    std::string path_;
    int fd_ = -1;
    std::uint64_t size_ = 0;
};

// The whole of a file of at most maxBytes. Throws InputError naming the path.
std::string readWholeFile(const std::string& path, const std::string& what, std::uint64_t maxBytes);

// Checks that `path` is a regular file one may read, without reading it; returns its size.
std::uint64_t checkInputFile(const std::string& path, const std::string& what,
                             std::uint64_t maxBytes = kNoSizeLimit);

// The path, symbolic links resolved, of data file `name` (absolute, or relative to the header's
// folder) named by the header at `headerPath`. Throws InputError unless it lies in the header's
// folder or below it (a header may not make the program read /etc/passwd or /dev/zero). It need
// not exist; checkInputFile() says whether it can be read.
std::string dataFileBeside(const std::string& headerPath, const std::string& name);

// "4.2 GB", "16 MB", "512 bytes": a size as a radiographer reads it.
std::string byteSize(std::uint64_t bytes);

}  // namespace clearview
