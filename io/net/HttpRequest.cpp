#include "io/net/HttpRequest.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "core/Text.h"
#include "io/net/Archive.h"
#include "io/net/DicomWebArchive.h"
#include "io/net/Urls.h"

namespace clearview::io::net {

namespace {

using json = nlohmann::json;

// What a failed transfer means for the user, as the rest of a sentence naming the service.
std::string describe(CURLcode code, long osErrno, const std::string& detail, int timeoutSeconds) {
    const std::string seconds = std::to_string(timeoutSeconds) + " s";
    const std::string d = lower(detail);
    switch (code) {
        case CURLE_COULDNT_CONNECT:
            if (osErrno == ECONNREFUSED || d.find("refused") != std::string::npos)
                return "is not listening (connection refused): is the service running, and the "
                       "URL right?";
            return "cannot be reached (" + remoteText(detail) + ")";
        case CURLE_OPERATION_TIMEDOUT:
            if (d.find("connect") != std::string::npos || d.find("resolv") != std::string::npos)
                return "did not answer within " + seconds + " (no connection)";
            return "stopped answering (nothing within " + seconds + ")";
        case CURLE_COULDNT_RESOLVE_HOST:
            return "cannot be found (unknown host name)";
        case CURLE_GOT_NOTHING:
        case CURLE_RECV_ERROR:
        case CURLE_SEND_ERROR:
        case CURLE_PARTIAL_FILE:
            return "closed the connection";
        case CURLE_TOO_MANY_REDIRECTS:
            return "redirected the request more than 5 times";
        case CURLE_UNSUPPORTED_PROTOCOL:
            return "redirected the request to a URL that is not http(s) (not followed)";
        default:
            return "failed: " + remoteText(detail.empty() ? curl_easy_strerror(code) : detail);
    }
}

void globalInit() {
    static std::once_flag once;
    std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

}  // namespace

std::string megabytes(std::uint64_t bytes) {
    return std::to_string(bytes >> 20) + " MB";
}

Answer Request::send(const std::string& path, const std::string& what,
                     const std::vector<std::string>& headers, const std::string* post,
                     const Body& onBody) {
    globalInit();
    const std::unique_ptr<CURL, void (*)(CURL*)> curl(curl_easy_init(), curl_easy_cleanup);
    if (!curl)
        throw InputError("the archive " + label_ + ": cannot start a request (curl)");
    curl_slist* list = nullptr;
    for (const std::string& h : headers)
        list = curl_slist_append(list, h.c_str());
    list = curl_slist_append(list, "Expect:");  // no 100-continue round trip
    const std::unique_ptr<curl_slist, void (*)(curl_slist*)> owned(list, curl_slist_free_all);
    char error[CURL_ERROR_SIZE] = {0};
    const std::string url = root_ + path;
    answer_ = {};
    onBody_ = &onBody;
    failure_ = nullptr;
    what_ = what;
    current_ = url;
    bodyBytes_ = headerBytes_ = 0;
    errorCut_ = false;
    stop_ = Stop::None;
    CURL* c = curl.get();
    const bool https = lower(url.substr(0, 8)) == "https://";
    curl_easy_setopt(c, CURLOPT_URL, url.c_str());
    curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(c, CURLOPT_PROTOCOLS_STR, https ? "https" : "http,https");
    // Redirects: onHeader refuses those to another host; never to a weaker scheme. A POST
    // is not redirected (its 3xx is an error answer).
    curl_easy_setopt(c, CURLOPT_REDIR_PROTOCOLS_STR, https ? "https" : "http,https");
    curl_easy_setopt(c, CURLOPT_FOLLOWLOCATION, post ? 0L : 1L);
    curl_easy_setopt(c, CURLOPT_MAXREDIRS, 5L);
    curl_easy_setopt(c, CURLOPT_CONNECTTIMEOUT, long(bounds_.timeoutSeconds));
    // The stall, the least rate and the deadline (onProgress: libcurl's own low-speed limit
    // averages over seconds past, and fires late).
    curl_easy_setopt(c, CURLOPT_NOPROGRESS, 0L);
    curl_easy_setopt(c, CURLOPT_XFERINFOFUNCTION, &Request::onProgress);
    curl_easy_setopt(c, CURLOPT_XFERINFODATA, this);
    start_ = lastMove_ = Clock::now();
    moved_ = 0;
    curl_easy_setopt(c, CURLOPT_USERAGENT, "ClearView");
    curl_easy_setopt(c, CURLOPT_HTTPHEADER, list);
    curl_easy_setopt(c, CURLOPT_ERRORBUFFER, error);
    curl_easy_setopt(c, CURLOPT_HEADERFUNCTION, &Request::onHeader);
    curl_easy_setopt(c, CURLOPT_HEADERDATA, this);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, &Request::onWrite);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, this);
    if (post) {
        curl_easy_setopt(c, CURLOPT_POST, 1L);
        curl_easy_setopt(c, CURLOPT_POSTFIELDS, post->data());
        curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE_LARGE, curl_off_t(post->size()));
    }
    const CURLcode code = curl_easy_perform(c);
    if (failure_)
        std::rethrow_exception(failure_);
    const std::string at = "the archive " + label_ + " ";
    const std::string seconds = std::to_string(bounds_.timeoutSeconds) + " s";
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    switch (stop_) {
        case Stop::Stalled: {
            curl_off_t connected = 0;
            curl_easy_getinfo(c, CURLINFO_CONNECT_TIME_T, &connected);
            throw InputError(at +
                             (connected == 0
                                  ? "did not answer within " + seconds + " (no connection)"
                                  : "stopped answering (nothing within " + seconds + ")") +
                             " during " + what);
        }
        case Stop::Slow: {
            char rate[160];
            std::snprintf(rate, sizeof rate,
                          "answered too slowly (%llu bytes in %.1f s; an answer may take the "
                          "timeout, %d s, and 1 s more for every %d KB)",
                          static_cast<unsigned long long>(moved_), elapsed, bounds_.timeoutSeconds,
                          int(kMinBytesPerSecond / 1024));
            throw InputError(at + rate + " during " + what);
        }
        case Stop::Deadline:
            throw InputError(at + "did not finish within " + bounds_.deadlineWhy + " during " +
                             what);
        case Stop::None:
            break;
    }
    if (code != CURLE_OK && !errorCut_) {
        long osErrno = 0;
        curl_easy_getinfo(c, CURLINFO_OS_ERRNO, &osErrno);
        throw InputError(at + describe(code, osErrno, error, bounds_.timeoutSeconds) + " during " +
                         what);
    }
    if (!errorCut_)
        curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &answer_.status);
    return answer_;
}

void Request::expectOk(const Answer& a, const std::string& what) const {
    if (a.ok())
        return;
    std::string text;
    if (a.encoded()) {
        text = "(a message in Content-Encoding " + remoteText(a.contentEncoding, 40) + ")";
    } else if (a.body.compare(0, 2, "\x1f\x8b") == 0) {
        text = "(a gzip-compressed message)";
    } else {
        text = a.body;
        const json j = a.body.size() < kMaxErrorBody ? json::parse(a.body, nullptr, false) : json();
        if (j.is_object()) {
            if (j.contains("Message") && j["Message"].is_string())  // Orthanc's error object
                text = j["Message"].get<std::string>();
            else if (j.contains("message") && j["message"].is_string())
                text = j["message"].get<std::string>();
        }
        // Its first 64 KB were read (onWrite): what the rest held is not known.
        text = a.body.size() < kMaxErrorBody
                   ? remoteText(text)
                   : remoteText(text.substr(0, 280), 400) +
                         "... (a message longer than 64 KB, the rest not read)";
    }
    const std::string reason = remoteText(a.reason, 60);
    throw InputError("the archive " + label_ + " answered " + std::to_string(a.status) +
                     (reason.empty() ? "" : " " + reason) + " to " + what +
                     (a.status == 404 ? " (is the URL the service's root?)" : "") +
                     (text.empty() ? "" : ": " + text));
}

void Request::refuse(const std::string& problem) const {
    throw InputError("the archive " + label_ + " " + problem + " during " + what_);
}

void Request::header(std::string line) {
    headerBytes_ += line.size();
    if (headerBytes_ > kMaxHeaderBytes)
        refuse("sent more than " + std::to_string(kMaxHeaderBytes >> 10) + " KB of headers");
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r'))
        line.pop_back();
    if (line.compare(0, 5, "HTTP/") == 0) {  // a status line: a new answer (after 1xx, 3xx)
        answer_ = {};
        bodyBytes_ = 0;
        const auto sp = line.find(' ');
        if (sp != std::string::npos) {
            answer_.status = std::strtol(line.c_str() + sp + 1, nullptr, 10);
            const auto sp2 = line.find(' ', sp + 1);
            if (sp2 != std::string::npos)
                answer_.reason = line.substr(sp2 + 1);
        }
        return;
    }
    const auto colon = line.find(':');
    if (colon == std::string::npos)
        return;
    const std::string name = lower(line.substr(0, colon));
    const auto v = line.find_first_not_of(" \t", colon + 1);
    const std::string value = v == std::string::npos ? "" : line.substr(v);
    if (name == "content-type") {
        answer_.contentType = value;
    } else if (name == "content-encoding") {
        answer_.contentEncoding = value;
    } else if (name == "content-length" && answer_.ok()) {
        const auto n = decimal(value);
        if (n && *n > bounds_.maxBytes)
            refuse("announced an answer of " + megabytes(*n) + ", more than the " +
                   megabytes(bounds_.maxBytes) + " it may be" + capNote());
    } else if (name == "location" && answer_.status >= 300 && answer_.status < 400 &&
               !value.empty()) {
        const std::string problem = redirectProblem(current_, value);
        const UrlParts to = urlParts(current_, value);
        if (!problem.empty())
            refuse("redirected to " + remoteText(maskedUrl(to.ok ? to.url : value), 200) + ", " +
                   problem + ": not followed");
        current_ = to.url;  // where libcurl goes next
    }
}

std::size_t Request::onHeader(char* data, std::size_t size, std::size_t n, void* self) {
    auto* r = static_cast<Request*>(self);
    try {
        r->header(std::string(data, size * n));
        return size * n;
    } catch (...) {
        r->failure_ = std::current_exception();
        return 0;  // ends the transfer
    }
}

int Request::onProgress(void* self, curl_off_t, curl_off_t down, curl_off_t, curl_off_t up) {
    auto* r = static_cast<Request*>(self);
    const auto now = Clock::now();
    const std::uint64_t moved = std::uint64_t(down + up) + r->headerBytes_;
    if (moved != r->moved_) {
        r->moved_ = moved;
        r->lastMove_ = now;
    }
    const double timeout = r->bounds_.timeoutSeconds;
    const double elapsed = std::chrono::duration<double>(now - r->start_).count();
    if (r->bounds_.deadline && now > *r->bounds_.deadline)
        r->stop_ = Stop::Deadline;
    else if (std::chrono::duration<double>(now - r->lastMove_).count() > timeout)
        r->stop_ = Stop::Stalled;
    else if (elapsed > timeout + double(moved) / kMinBytesPerSecond)
        r->stop_ = Stop::Slow;
    return r->stop_ == Stop::None ? 0 : 1;  // non-zero ends the transfer
}

void Request::body(const char* data, std::size_t bytes) {
    bodyBytes_ += bytes;
    if (!answer_.ok()) {  // an error's message: its start is enough
        const std::size_t take = std::min(bytes, kMaxErrorBody - answer_.body.size());
        answer_.body.append(data, take);
        if (answer_.body.size() >= kMaxErrorBody)
            errorCut_ = true;
        return;
    }
    if (bodyBytes_ > bounds_.maxBytes)
        refuse("sent more than the " + megabytes(bounds_.maxBytes) + " its answer may be" +
               capNote());
    if (answer_.encoded())
        refuse("sent its answer in Content-Encoding \"" + remoteText(answer_.contentEncoding, 40) +
               "\", which was not asked for (the answer is not read)");
    if (*onBody_)
        (*onBody_)(answer_, data, bytes);
    else
        answer_.body.append(data, bytes);
}

std::size_t Request::onWrite(char* data, std::size_t size, std::size_t n, void* self) {
    auto* r = static_cast<Request*>(self);
    try {
        r->body(data, size * n);
        return r->errorCut_ ? 0 : size * n;  // 0 ends the transfer
    } catch (...) {
        r->failure_ = std::current_exception();
        return 0;
    }
}

}  // namespace clearview::io::net
