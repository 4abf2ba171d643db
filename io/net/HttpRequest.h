// One HTTP request of a DICOMweb service (libcurl), bounded in time and size: the transport under
// io/net/DicomWebArchive.cpp. A stalled, too slow or too large answer ends the transfer with an
// InputError naming the service and the request; redirects go only where redirectProblem()
// (io/net/Urls.h) allows.
#pragma once

#include <curl/curl.h>

#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/Text.h"

namespace clearview::io::net {

using Clock = std::chrono::steady_clock;

// An error answer's message: what is past this is not read.
constexpr std::size_t kMaxErrorBody = std::size_t(64) * 1024;
// An answer's headers together.
constexpr std::size_t kMaxHeaderBytes = std::size_t(256) * 1024;

// "12 MB": a size in messages.
std::string megabytes(std::uint64_t bytes);

// The HTTP answer to one request.
struct Answer {
    long status = 0;
    std::string reason, contentType, contentEncoding;
    std::string body;  // collected when the request has no body handler, or for an error status
    bool ok() const { return status >= 200 && status < 300; }
    bool encoded() const {
        const std::string e = lower(contentEncoding);
        return !e.empty() && e != "identity";
    }
};

// How long one request may take and how much it may bring.
struct Bounds {
    int timeoutSeconds = 30;
    std::uint64_t maxBytes = std::uint64_t(64) << 20;  // its answer's body
    std::string cap;  // what sets maxBytes, for the message: "--max-transfer-mb 16384"
    // Several requests together (the series searches of a find): none goes past this.
    std::optional<Clock::time_point> deadline;
    std::string deadlineWhy;  // "the time the find's series searches have (30 s)"
};

// One request of this service. `onBody` (when given) has the bytes of a 2xx answer as they
// arrive; what it throws ends the transfer and is thrown again by send().
class Request {
  public:
    using Body = std::function<void(const Answer&, const char*, std::size_t)>;

    // `root` the service's URL, `label` as messages name it (masked).
    Request(std::string root, std::string label, Bounds bounds)
        : root_(std::move(root)), label_(std::move(label)), bounds_(std::move(bounds)) {}

    // `path` below the service's root ("/studies?..."); `what` the request for messages.
    Answer send(const std::string& path, const std::string& what,
                const std::vector<std::string>& headers, const std::string* post = nullptr,
                const Body& onBody = {});

    // Throws InputError unless the answer is a 2xx.
    void expectOk(const Answer& a, const std::string& what) const;

  private:
    enum class Stop { None, Stalled, Slow, Deadline };

    // What a header of the answer, or the body, must end the transfer with.
    [[noreturn]] void refuse(const std::string& problem) const;

    void header(std::string line);

    std::string capNote() const { return bounds_.cap.empty() ? "" : " (" + bounds_.cap + ")"; }

    static std::size_t onHeader(char* data, std::size_t size, std::size_t n, void* self);

    static int onProgress(void* self, curl_off_t, curl_off_t down, curl_off_t, curl_off_t up);

    void body(const char* data, std::size_t bytes);

    static std::size_t onWrite(char* data, std::size_t size, std::size_t n, void* self);

    std::string root_, label_;
    Bounds bounds_;
    Answer answer_;
    const Body* onBody_ = nullptr;
    std::exception_ptr failure_;
    std::string what_, current_;
    std::uint64_t bodyBytes_ = 0, headerBytes_ = 0, moved_ = 0;
    bool errorCut_ = false;
    Stop stop_ = Stop::None;
    Clock::time_point start_, lastMove_;
};

}  // namespace clearview::io::net
