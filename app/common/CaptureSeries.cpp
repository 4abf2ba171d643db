#include "app/common/CaptureSeries.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/AtomicFile.h"
#include "core/BoundedFile.h"

namespace clearview::app {

namespace {

namespace fs = std::filesystem;

// Studies remembered: the oldest are forgotten beyond this (a study exported into again after
// that many others starts from its numbers' time-of-day fallback, still apart).
constexpr std::size_t kMaxStudies = 20000;
constexpr std::uint64_t kMaxStateBytes = std::uint64_t(4) << 20;

int timeOfDayNumber() {
    const std::time_t now = std::time(nullptr);
    std::tm local{};
    localtime_r(&now, &local);
    return kFirstCaptureSeries + (local.tm_hour * 3600 + local.tm_min * 60 + local.tm_sec) / 10;
}

// The lock for the state file, held while this object lives.
class StateLock {
  public:
    explicit StateLock(const std::string& path)
        : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0600)) {
        if (fd_ >= 0 && ::flock(fd_, LOCK_EX) != 0) {
            ::close(fd_);
            fd_ = -1;
        }
    }
    ~StateLock() {
        if (fd_ >= 0)
            ::close(fd_);  // releases the lock
    }
    StateLock(const StateLock&) = delete;
    StateLock& operator=(const StateLock&) = delete;
    bool held() const { return fd_ >= 0; }

  private:
    int fd_;
};

}  // namespace

std::string captureSeriesFile() {
    fs::path base;
    if (const char* state = std::getenv("XDG_STATE_HOME"); state && *state)
        base = state;
    else if (const char* home = std::getenv("HOME"); home && *home)
        base = fs::path(home) / ".local/state";
    else
        return {};
    return (base / "clearview" / "capture-series.json").string();
}

int nextCaptureSeriesNumber(const std::string& studyUid) {
    const std::string path = captureSeriesFile();
    if (path.empty() || studyUid.empty())
        return timeOfDayNumber();
    std::error_code ec;
    fs::create_directories(fs::path(path).parent_path(), ec);
    const StateLock lock(path + ".lock");
    if (!lock.held())
        return timeOfDayNumber();
    using json = nlohmann::json;
    json state = json::object();
    try {
        if (fs::exists(path, ec))
            state = json::parse(readWholeFile(path, "ClearView's capture numbers", kMaxStateBytes));
        if (!state.is_object() || !state.contains("studies") || !state["studies"].is_array())
            state = {{"studies", json::array()}};
    } catch (const std::exception&) {
        state = {{"studies", json::array()}};  // damaged: started anew, never a failed export
    }
    json& studies = state["studies"];
    int next = kFirstCaptureSeries;
    for (auto it = studies.begin(); it != studies.end(); ++it)
        if (it->is_object() && it->value("study", "") == studyUid) {
            next = std::max(next, it->value("last", kFirstCaptureSeries - 1) + 1);
            studies.erase(it);  // written again below, as the newest
            break;
        }
    studies.push_back({{"study", studyUid}, {"last", next}});
    while (studies.size() > kMaxStudies)
        studies.erase(studies.begin());
    try {
        writeFileAtomic(path, state.dump());
    } catch (const std::exception&) {
        return timeOfDayNumber();
    }
    return next;
}

}  // namespace clearview::app
