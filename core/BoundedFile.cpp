#include "core/BoundedFile.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/Error.h"

namespace clearview {

namespace fs = std::filesystem;

namespace {

std::string subject(const std::string& path, const std::string& what) {
    return path + (what.empty() ? "" : " (" + what + ")");
}

[[noreturn]] void refuseErrno(const std::string& path, const std::string& what, int err) {
    switch (err) {
        case ENOENT:
            throw InputError(subject(path, what) + ": no such file");
        case ENOTDIR:
            throw InputError(subject(path, what) +
                             ": no such file (a part of the path is not a folder)");
        case EACCES:
        case EPERM:
            throw InputError(subject(path, what) + ": cannot be read (permission denied)");
        case ENAMETOOLONG:
            throw InputError(subject(path, what) + ": the path (" + std::to_string(path.size()) +
                             " characters) is longer than the system allows");
        case ELOOP:
            throw InputError(subject(path, what) + ": too many symbolic links in the path");
        default:
            throw InputError(subject(path, what) + ": cannot be opened (" + std::strerror(err) +
                             ")");
    }
}

// Refuses anything but a regular file of at most maxBytes, by its status.
void requireRegular(const struct stat& st, const std::string& path, const std::string& what,
                    std::uint64_t maxBytes) {
    const std::string who = subject(path, what);
    if (S_ISDIR(st.st_mode))
        throw InputError(who + ": is a folder, not a file");
    if (S_ISFIFO(st.st_mode))
        throw InputError(who + ": is a named pipe (FIFO), not a file; only regular files are read");
    if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode))
        throw InputError(
            who + ": is a device (such as /dev/zero), not a file; only regular files are read");
    if (S_ISSOCK(st.st_mode))
        throw InputError(who + ": is a socket, not a file; only regular files are read");
    if (!S_ISREG(st.st_mode))
        throw InputError(who + ": is not a regular file");
    if (st.st_size < 0 || std::uint64_t(st.st_size) > maxBytes)
        throw InputError(who + ": the file is " + byteSize(std::uint64_t(st.st_size)) +
                         ", more than the " + byteSize(maxBytes) + " such a file may hold");
}

}  // namespace

std::string byteSize(std::uint64_t bytes) {
    char text[64];
    const double b = double(bytes);
    if (bytes < 1024)
        std::snprintf(text, sizeof text, "%llu bytes", static_cast<unsigned long long>(bytes));
    else if (b < 1024.0 * 1024)
        std::snprintf(text, sizeof text, "%.0f KB", b / 1024);
    else if (b < 1024.0 * 1024 * 1024)
        std::snprintf(text, sizeof text, "%.0f MB", b / (1024.0 * 1024));
    else
        std::snprintf(text, sizeof text, "%.1f GB", b / (1024.0 * 1024 * 1024));
    return text;
}

InputFile::InputFile(const std::string& path, const std::string& what, std::uint64_t maxBytes)
    : path_(path) {
    if (path.empty())
        throw InputError((what.empty() ? std::string("a file") : what) + ": no file name given");
    // The status first, so that a device or a pipe is never opened; then the open file's own status
    // (O_NONBLOCK: opening a pipe that was swapped in meanwhile does not wait for a writer).
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        refuseErrno(path, what, errno);
    requireRegular(st, path, what, maxBytes);
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd_ < 0)
        refuseErrno(path, what, errno);
    if (::fstat(fd_, &st) != 0) {
        const int err = errno;
        ::close(fd_);
        refuseErrno(path, what, err);
    }
    try {
        requireRegular(st, path, what, maxBytes);
    } catch (...) {
        ::close(fd_);
        throw;
    }
    const int flags = ::fcntl(fd_, F_GETFL);
    if (flags >= 0)
        ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK);
    size_ = std::uint64_t(st.st_size);
}

InputFile::~InputFile() {
    if (fd_ >= 0)
        ::close(fd_);
}

std::size_t InputFile::read(void* buffer, std::size_t n) {
    std::size_t done = 0;
    auto* out = static_cast<char*>(buffer);
    while (done < n) {
        const ssize_t got = ::read(fd_, out + done, n - done);
        if (got < 0) {
            if (errno == EINTR)
                continue;
            if (errno == EISDIR)
                throw InputError(path_ + ": is a folder, not a file");
            throw InputError(path_ + ": cannot be read (" + std::strerror(errno) + ")");
        }
        if (got == 0)
            break;
        done += std::size_t(got);
    }
    return done;
}

void InputFile::seek(std::uint64_t offset) {
    if (offset > std::uint64_t(INT64_MAX) || ::lseek(fd_, off_t(offset), SEEK_SET) < 0)
        throw InputError(path_ + ": cannot move to byte " + std::to_string(offset) +
                         " of the file");
}

std::string InputFile::readAll() {
    seek(0);
    std::string out(std::size_t(size_), '\0');
    out.resize(read(out.data(), out.size()));
    return out;
}

std::string InputFile::readHead(std::size_t n) {
    seek(0);
    std::string out(std::size_t(std::min<std::uint64_t>(n, size_)), '\0');
    out.resize(read(out.data(), out.size()));
    return out;
}

std::string readWholeFile(const std::string& path, const std::string& what,
                          std::uint64_t maxBytes) {
    InputFile f(path, what, maxBytes);
    return f.readAll();
}

std::uint64_t checkInputFile(const std::string& path, const std::string& what,
                             std::uint64_t maxBytes) {
    struct stat st {};
    if (path.empty())
        throw InputError((what.empty() ? std::string("a file") : what) + ": no file name given");
    if (::stat(path.c_str(), &st) != 0)
        refuseErrno(path, what, errno);
    requireRegular(st, path, what, maxBytes);
    if (::access(path.c_str(), R_OK) != 0)
        refuseErrno(path, what, errno);
    return std::uint64_t(st.st_size);
}

std::string dataFileBeside(const std::string& headerPath, const std::string& name) {
    std::error_code ec;
    const fs::path given(name);
    if (name.empty())
        throw InputError(headerPath + ": names an empty data file name");
    if (name.find('\0') != std::string::npos)
        throw InputError(headerPath + ": a data file name holds a NUL character");
    fs::path folder = fs::path(headerPath).parent_path();
    if (folder.empty())
        folder = ".";
    // The folder resolved once for the many data files of one header.
    thread_local std::string lastFolder;
    thread_local fs::path lastBase;
    const std::string absoluteFolder = fs::absolute(folder, ec).string();
    if (absoluteFolder != lastFolder || lastBase.empty()) {
        lastBase = fs::weakly_canonical(absoluteFolder, ec);
        if (ec) {
            lastBase.clear();
            throw InputError(headerPath + ": cannot resolve the header's folder (" + ec.message() +
                             ")");
        }
        lastFolder = absoluteFolder;
    }
    const fs::path base = lastBase;
    // A plain name that is not a symbolic link lies in the folder (the common case, and a list of
    // 100000 slices must not take seconds).
    if (!given.is_absolute() && name.find('/') == std::string::npos && name != "." &&
        name != "..") {
        struct stat st {};
        if (::lstat((base / given).c_str(), &st) != 0 || !S_ISLNK(st.st_mode))
            return (base / given).string();
    }
    const fs::path candidate = given.is_absolute() ? given : fs::path(folder) / given;
    const fs::path resolved = fs::weakly_canonical(fs::absolute(candidate, ec), ec);
    if (ec)
        throw InputError(headerPath + ": cannot resolve its data file \"" + name + "\" (" +
                         ec.message() + ")");
    // Inside the folder: the resolved path starts with every element of the folder's.
    auto b = base.begin(), r = resolved.begin();
    for (; b != base.end() && r != resolved.end(); ++b, ++r)
        if (*b != *r)
            break;
    const bool inside = b == base.end() && r != resolved.end();
    if (!inside)
        throw InputError(headerPath + ": its data file \"" + name +
                         "\" lies outside the header's folder (" + resolved.string() +
                         "); a header may name data files only beside it (in its folder or below)");
    return resolved.string();
}

}  // namespace clearview
