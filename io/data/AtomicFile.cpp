#include "io/data/AtomicFile.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/data/Error.h"

namespace cv {

void writeFileAtomic(const std::string& path, std::string_view bytes, bool overwrite) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    if (!overwrite && fs::exists(target))
        throw OutputError(path + ": the file exists already (use --force to replace it)");
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(dir))
        throw OutputError(path + ": the folder " + dir.string() + " does not exist");

    std::string tmp = (dir / ("." + target.filename().string() + ".XXXXXX")).string();
    const int fd = mkstemp(tmp.data());
    if (fd < 0) throw OutputError(path + ": cannot create a file there (" + std::strerror(errno) + ")");
    const char* p = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const std::string why = std::strerror(errno);
            ::close(fd);
            ::unlink(tmp.c_str());
            throw OutputError(path + ": writing failed (" + why + ")");
        }
        p += n;
        left -= std::size_t(n);
    }
    ::fchmod(fd, 0644);
    if (::fsync(fd) != 0 || ::close(fd) != 0) {
        ::unlink(tmp.c_str());
        throw OutputError(path + ": writing failed (" + std::strerror(errno) + ")");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        ::unlink(tmp.c_str());
        throw OutputError(path + ": cannot move the finished file into place (" + why + ")");
    }
}

}  // namespace cv
