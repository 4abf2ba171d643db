#include "render/gl/ProgramCache.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <vector>

#include "core/AtomicFile.h"
#include "core/BoundedFile.h"
#include "core/Error.h"

namespace clearview::render::gl {

namespace {

namespace fs = std::filesystem;

// An entry: this header, then the driver identity, the source and the binary, back to back.
constexpr char kMagic[8] = {'C', 'V', 'P', 'R', 'O', 'G', 'B', '\n'};
constexpr std::uint32_t kFormatVersion = 1;
constexpr std::uint64_t kMaxEntryBytes = 64u << 20;  // no program of ours comes near
constexpr std::size_t kMaxEntries = 256;             // the oldest go beyond this
constexpr const char* kSuffix = ".glbin";

struct Header {
    char magic[8];
    std::uint32_t version;
    std::uint32_t binaryFormat;  // the GLenum glGetProgramBinary gave
    std::uint64_t driverBytes, sourceBytes, binaryBytes;
    std::uint64_t checksum;  // of the header's other fields and the three parts
};
static_assert(sizeof(Header) == 48);

// FNV-1a, 64 bits: detects a damaged entry (the driver checks its own binaries again).
std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = 0xcbf29ce484222325ull) {
    for (const char c : bytes) {
        h ^= std::uint8_t(c);
        h *= 0x100000001b3ull;
    }
    return h;
}

std::uint64_t checksum(const Header& h, std::string_view driver, std::string_view source,
                       std::string_view binary) {
    Header copy = h;
    copy.checksum = 0;
    std::uint64_t sum = fnv1a({reinterpret_cast<const char*>(&copy), sizeof copy});
    sum = fnv1a(driver, sum);
    sum = fnv1a(source, sum);
    return fnv1a(binary, sum);
}

std::string glString(GLenum name) {
    const GLubyte* s = glGetString(name);
    return s ? reinterpret_cast<const char*>(s) : "";
}

bool formatOffered(GLenum format) {
    GLint count = 0;
    glGetIntegerv(GL_NUM_PROGRAM_BINARY_FORMATS, &count);
    if (count <= 0)
        return false;
    std::vector<GLint> formats(static_cast<std::size_t>(count));
    glGetIntegerv(GL_PROGRAM_BINARY_FORMATS, formats.data());
    return std::find(formats.begin(), formats.end(), GLint(format)) != formats.end();
}

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Keeps the folder to kMaxEntries entries, the least recently written going first.
void prune(const std::string& folder) {
    std::error_code ec;
    std::vector<std::pair<fs::file_time_type, fs::path>> entries;
    for (const auto& e : fs::directory_iterator(folder, ec)) {
        if (e.path().extension() != kSuffix)
            continue;
        const auto t = e.last_write_time(ec);
        if (!ec)
            entries.emplace_back(t, e.path());
    }
    if (entries.size() <= kMaxEntries)
        return;
    std::sort(entries.begin(), entries.end());
    for (std::size_t i = 0; i + kMaxEntries < entries.size(); ++i)
        fs::remove(entries[i].second, ec);
}

}  // namespace

std::string encodeProgramEntry(std::string_view driver, std::string_view source, GLenum format,
                               std::string_view binary) {
    Header h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.version = kFormatVersion;
    h.binaryFormat = std::uint32_t(format);
    h.driverBytes = driver.size();
    h.sourceBytes = source.size();
    h.binaryBytes = binary.size();
    h.checksum = checksum(h, driver, source, binary);
    std::string bytes(reinterpret_cast<const char*>(&h), sizeof h);
    bytes += driver;
    bytes += source;
    bytes += binary;
    return bytes;
}

std::string driverIdentity() {
    return glString(GL_VENDOR) + "\n" + glString(GL_RENDERER) + "\n" + glString(GL_VERSION);
}

ProgramCache& ProgramCache::instance() {
    static ProgramCache cache;
    return cache;
}

void ProgramCache::setFolder(std::string folder) {
    const std::lock_guard lock(mutex_);
    folder_ = std::move(folder);
    writable_ = true;
}

std::string ProgramCache::folder() const {
    const std::lock_guard lock(mutex_);
    return folder_;
}

std::string ProgramCache::entryPath(std::string_view source) const {
    const std::string folder = this->folder();
    if (folder.empty())
        return {};
    const std::string driver = driverIdentity();
    std::uint64_t key = fnv1a(driver);
    key = fnv1a(std::string_view("\0", 1), key);
    key = fnv1a(source, key);
    char name[32];
    std::snprintf(name, sizeof name, "%016llx", static_cast<unsigned long long>(key));
    return folder + "/" + name + kSuffix;
}

ProgramHandle ProgramCache::load(std::string_view source) {
    const std::string path = entryPath(source);
    if (path.empty())
        return {};
    const auto t0 = std::chrono::steady_clock::now();
    auto reject = [&] {
        const std::lock_guard lock(mutex_);
        ++stats_.rejected;
        return ProgramHandle();
    };
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(path, ec)))
        return {};  // no entry: nothing to reject
    // A regular file within the size limit, or no entry (core/BoundedFile.h): a named pipe or
    // a device planted under the entry's name is never waited on. The bytes are those of the file
    // opened, whatever another process renames over the path meanwhile.
    std::string bytes;
    try {
        InputFile in(path, "the program cache entry", kMaxEntryBytes);
        bytes = in.readAll();
    } catch (const InputError&) {
        return reject();
    }
    const std::uint64_t size = bytes.size();
    if (size < sizeof(Header))
        return reject();
    Header h{};
    std::memcpy(&h, bytes.data(), sizeof h);
    if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0 || h.version != kFormatVersion)
        return reject();
    // The lengths must add up to the file exactly: a truncated or padded entry is no entry.
    const std::uint64_t body = size - sizeof h;
    if (h.driverBytes > body || h.sourceBytes > body - h.driverBytes ||
        h.binaryBytes != body - h.driverBytes - h.sourceBytes || h.binaryBytes == 0)
        return reject();
    const std::string_view all(bytes);
    const std::string_view driver = all.substr(sizeof h, h.driverBytes);
    const std::string_view text = all.substr(sizeof h + h.driverBytes, h.sourceBytes);
    const std::string_view binary = all.substr(sizeof h + h.driverBytes + h.sourceBytes);
    if (checksum(h, driver, text, binary) != h.checksum || driver != driverIdentity() ||
        text != source || !formatOffered(GLenum(h.binaryFormat)))
        return reject();
    ProgramHandle program(glCreateProgram());
    glProgramBinary(program.id(), GLenum(h.binaryFormat), binary.data(), GLsizei(binary.size()));
    GLint linked = 0;
    glGetProgramiv(program.id(), GL_LINK_STATUS, &linked);
    while (glGetError() != GL_NO_ERROR) {
    }  // a refused binary may leave GL_INVALID_ENUM; it is handled here
    if (!linked)
        return reject();
    const std::lock_guard lock(mutex_);
    ++stats_.loaded;
    stats_.loadMs += msSince(t0);
    return program;
}

void ProgramCache::store(GLuint program, std::string_view source) {
    const std::string path = entryPath(source);
    {
        const std::lock_guard lock(mutex_);
        if (path.empty() || !writable_)
            return;
    }
    GLint length = 0;
    glGetProgramiv(program, GL_PROGRAM_BINARY_LENGTH, &length);
    if (length <= 0 || std::uint64_t(length) > kMaxEntryBytes)
        return;
    std::string binary(std::size_t(length), '\0');
    GLenum format = 0;
    GLsizei written = 0;
    glGetProgramBinary(program, length, &written, &format, binary.data());
    if (glGetError() != GL_NO_ERROR || written <= 0)
        return;
    binary.resize(std::size_t(written));
    const std::string bytes = encodeProgramEntry(driverIdentity(), source, format, binary);
    const fs::path folder = fs::path(path).parent_path();
    try {
        std::error_code ec;
        fs::create_directories(folder, ec);
        // An entry that is no regular file (a pipe, a device or a link planted under its name) is
        // no entry of ours: it goes, and the entry is written in its place (writeFileAtomic never
        // writes onto such a file).
        if (const fs::file_status st = fs::symlink_status(path, ec);
            fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st))
            fs::remove(path, ec);
        writeFileAtomic(path, bytes, true);
        prune(folder.string());
    } catch (const std::exception&) {
        // Read-only, full or missing: the programs are compiled from source, as without a cache.
        const std::lock_guard lock(mutex_);
        writable_ = false;
        return;
    }
    const std::lock_guard lock(mutex_);
    ++stats_.stored;
}

void ProgramCache::countCompiled(double ms) {
    const std::lock_guard lock(mutex_);
    ++stats_.compiled;
    stats_.compileMs += ms;
}

ProgramCacheStats ProgramCache::stats() const {
    const std::lock_guard lock(mutex_);
    return stats_;
}

void ProgramCache::resetStats() {
    const std::lock_guard lock(mutex_);
    stats_ = {};
}

}  // namespace clearview::render::gl
