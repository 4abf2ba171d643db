#include "io/net/DicomWebArchive.h"

#include <curl/curl.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <mutex>
#include <optional>
#include <random>

#include <nlohmann/json.hpp>

// clang-format off
#include <dcmtk/config/osconfig.h>  // first of DCMTK's headers
// clang-format on
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>

#include "io/LibraryLogs.h"
#include "core/Error.h"
#include "io/net/Multipart.h"

namespace clearview::io::net {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string lower(std::string s) {
    for (char& c : s)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string megabytes(std::uint64_t bytes) {
    return std::to_string(bytes >> 20) + " MB";
}

// A search answer (QIDO-RS) is a list of studies or series, a STOW-RS answer a list of
// instances: more than these is no such list, and parsing it would cost many times its size
// (docs/CLI.md, Archives).
constexpr std::uint64_t kMaxJsonAnswer = std::uint64_t(64) << 20;
constexpr int kMaxJsonDepth = 32;
constexpr std::size_t kMaxJsonValues = 2'000'000;
// An error answer's message: what is past this is not read.
constexpr std::size_t kMaxErrorBody = 64 * 1024;
// An answer's headers together.
constexpr std::size_t kMaxHeaderBytes = 256 * 1024;
// A text value of the study model (VRs LO and PN hold 64 characters).
constexpr std::size_t kMaxValueBytes = 1024;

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

// A decimal header value (Content-Length); nullopt for anything else or past 2^63.
std::optional<std::uint64_t> decimal(const std::string& s) {
    if (s.empty() || s.size() > 18 || s.find_first_not_of("0123456789") != std::string::npos)
        return std::nullopt;
    std::uint64_t v = 0;
    for (char c : s)
        v = v * 10 + std::uint64_t(c - '0');
    return v;
}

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
    std::uint64_t maxBytes = kMaxJsonAnswer;  // its answer's body
    std::string cap;  // what sets maxBytes, for the message: "--max-transfer-mb 16384"
    // Several requests together (the series searches of a find): none goes past this.
    std::optional<Clock::time_point> deadline;
    std::string deadlineWhy;  // "the time the find's series searches have (30 s)"
};

// The parts of an absolute http(s) URL, or of `location` resolved against it.
struct UrlParts {
    bool ok = false;
    std::string url, scheme, host;
};

UrlParts urlParts(const std::string& base, const std::string& location = "") {
    const std::unique_ptr<CURLU, void (*)(CURLU*)> u(curl_url(), curl_url_cleanup);
    UrlParts p;
    if (!u || curl_url_set(u.get(), CURLUPART_URL, base.c_str(), 0) != CURLUE_OK)
        return p;
    if (!location.empty() && curl_url_set(u.get(), CURLUPART_URL, location.c_str(), 0) != CURLUE_OK)
        return p;
    const auto get = [&](CURLUPart part, std::string& into) {
        char* v = nullptr;
        if (curl_url_get(u.get(), part, &v, 0) != CURLUE_OK)
            return false;
        into = v;
        curl_free(v);
        return true;
    };
    p.ok =
        get(CURLUPART_URL, p.url) && get(CURLUPART_SCHEME, p.scheme) && get(CURLUPART_HOST, p.host);
    p.scheme = lower(p.scheme);
    p.host = lower(p.host);
    return p;
}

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
                const Body& onBody = {}) {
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
                              static_cast<unsigned long long>(moved_), elapsed,
                              bounds_.timeoutSeconds, int(kMinBytesPerSecond / 1024));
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
            throw InputError(at + describe(code, osErrno, error, bounds_.timeoutSeconds) +
                             " during " + what);
        }
        if (!errorCut_)
            curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &answer_.status);
        return answer_;
    }

    // Throws InputError unless the answer is a 2xx.
    void expectOk(const Answer& a, const std::string& what) const {
        if (a.ok())
            return;
        std::string text;
        if (a.encoded()) {
            text = "(a message in Content-Encoding " + remoteText(a.contentEncoding, 40) + ")";
        } else if (a.body.compare(0, 2, "\x1f\x8b") == 0) {
            text = "(a gzip-compressed message)";
        } else {
            text = a.body;
            const json j =
                a.body.size() < kMaxErrorBody ? json::parse(a.body, nullptr, false) : json();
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

  private:
    enum class Stop { None, Stalled, Slow, Deadline };

    // What a header of the answer, or the body, must end the transfer with.
    [[noreturn]] void refuse(const std::string& problem) const {
        throw InputError("the archive " + label_ + " " + problem + " during " + what_);
    }

    void header(std::string line) {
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
                refuse("redirected to " + remoteText(maskedUrl(to.ok ? to.url : value), 200) +
                       ", " + problem + ": not followed");
            current_ = to.url;  // where libcurl goes next
        }
    }

    std::string capNote() const { return bounds_.cap.empty() ? "" : " (" + bounds_.cap + ")"; }

    static std::size_t onHeader(char* data, std::size_t size, std::size_t n, void* self) {
        auto* r = static_cast<Request*>(self);
        try {
            r->header(std::string(data, size * n));
            return size * n;
        } catch (...) {
            r->failure_ = std::current_exception();
            return 0;  // ends the transfer
        }
    }

    static int onProgress(void* self, curl_off_t, curl_off_t down, curl_off_t, curl_off_t up) {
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

    void body(const char* data, std::size_t bytes) {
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
            refuse("sent its answer in Content-Encoding \"" +
                   remoteText(answer_.contentEncoding, 40) +
                   "\", which was not asked for (the answer is not read)");
        if (*onBody_)
            (*onBody_)(answer_, data, bytes);
        else
            answer_.body.append(data, bytes);
    }

    static std::size_t onWrite(char* data, std::size_t size, std::size_t n, void* self) {
        auto* r = static_cast<Request*>(self);
        try {
            r->body(data, size * n);
            return r->errorCut_ ? 0 : size * n;  // 0 ends the transfer
        } catch (...) {
            r->failure_ = std::current_exception();
            return 0;
        }
    }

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

std::string escape(const std::string& s) {
    std::string out;
    for (unsigned char c : s) {
        // Unreserved characters, and the wildcard (QIDO-RS matches a "*" as given).
        if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '*') {
            out += char(c);
        } else {
            static const char* hex = "0123456789ABCDEF";
            out += '%';
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    return out;
}

// Why `text` is no JSON an answer of ours may be, before it is parsed: nested deeper than
// kMaxJsonDepth, or more than kMaxJsonValues values (nlohmann's tree costs about 50 bytes a
// value: 16 MB of "[" would take over a GB). Empty when it may be parsed.
std::string jsonShapeProblem(const std::string& text) {
    int depth = 0;
    std::size_t values = 0;
    bool inString = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                inString = false;
            continue;
        }
        switch (c) {
            case '"':
                inString = true;
                break;
            case '[':
            case '{':
                if (++depth > kMaxJsonDepth)
                    return "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels";
                ++values;
                break;
            case ']':
            case '}':
                --depth;
                break;
            case ',':
                if (++values > kMaxJsonValues)
                    return "JSON of more than " + std::to_string(kMaxJsonValues) + " values";
                break;
            default:
                break;
        }
    }
    return {};
}

// The JSON of an answer (null for an empty one); InputError for one that is no JSON or too
// deep or large to parse.
json parseAnswer(const std::string& label, const std::string& what, const std::string& body) {
    if (body.find_first_not_of(" \t\r\n") == std::string::npos)
        return nullptr;
    const std::string problem = jsonShapeProblem(body);
    if (!problem.empty())
        throw InputError("the archive " + label + " answered " + what + " with " + problem +
                         " (not read)");
    json j = json::parse(body, nullptr, false);
    if (j.is_discarded())
        throw InputError("the archive " + label + " answered " + what +
                         " with something else than JSON: is it a DICOMweb service?");
    return j;
}

const char* jsonType(const json& j) {
    if (j.is_string())
        return "text";
    if (j.is_number())
        return "a number";
    if (j.is_boolean())
        return "true or false";
    if (j.is_object())
        return "an object";
    if (j.is_array())
        return "a list";
    return "null";
}

// The attributes of one DICOM JSON data set (PS3.18 F.2), each read as the type its VR has in
// DICOM JSON (F.2.3): a value of another type is refused, naming the item and the attribute.
class Attributes {
  public:
    // `where`: "the archive URL answered the study search (...) with study 3"
    Attributes(const json& ds, std::string where) : ds_(ds), where_(std::move(where)) {
        if (!ds.is_object())
            throw InputError(where_ + ", which is " + jsonType(ds) + ", not a data set");
    }

    // A UI value, checked against the DICOM UID syntax; empty when absent.
    std::string uid(const char* tag, const char* name) const {
        const json* v = first(tag, name);
        if (!v)
            return {};
        if (!v->is_string())
            bad(tag, name, std::string("is ") + jsonType(*v) + ", not text");
        const std::string& s = v->get_ref<const std::string&>();
        if (!isDicomUid(s))
            bad(tag, name, "is \"" + remoteText(s, 80) + "\", not a UID");
        return s;
    }
    // A text value (AE, CS, DA, LO, SH, ...), its control characters removed.
    std::string text(const char* tag, const char* name) const {
        const json* v = first(tag, name);
        return v ? checkedText(*v, tag, name) : std::string();
    }
    // Every text value of a multi-valued attribute (Modalities in Study).
    std::vector<std::string> texts(const char* tag, const char* name) const {
        std::vector<std::string> out;
        const json* list = values(tag, name);
        if (!list)
            return out;
        for (const json& v : *list)
            if (!v.is_null())
                if (std::string t = checkedText(v, tag, name); !t.empty())
                    out.push_back(std::move(t));
        return out;
    }
    // A PN value: an object whose Alphabetic group is the name.
    std::string person(const char* tag, const char* name) const {
        const json* v = first(tag, name);
        if (!v)
            return {};
        if (!v->is_object())
            bad(tag, name, std::string("is ") + jsonType(*v) + ", not a person name object");
        const auto a = v->find("Alphabetic");
        return a == v->end() || a->is_null() ? std::string() : checkedText(*a, tag, name);
    }
    // An IS, US or UL value from 0 to `max`: a JSON number, or the text of one (IS as some
    // services send it).
    std::optional<long> integer(const char* tag, const char* name, long max) const {
        const json* v = first(tag, name);
        if (!v)
            return std::nullopt;
        if (v->is_number_unsigned() || v->is_number_integer()) {
            if (v->is_number_integer() && v->get<long long>() < 0)
                bad(tag, name, "is " + v->dump() + ", below 0");
            if (v->get<unsigned long long>() > static_cast<unsigned long long>(max))
                bad(tag, name, "is " + v->dump() + ", above " + std::to_string(max));
            return long(v->get<unsigned long long>());
        }
        if (v->is_string()) {
            std::string t = v->get<std::string>();
            t.erase(0, t.find_first_not_of(' '));
            t.erase(t.find_last_not_of(' ') + 1);
            if (t.empty())
                return std::nullopt;
            if (t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos ||
                std::strtol(t.c_str(), nullptr, 10) > max)
                bad(tag, name,
                    "is \"" + remoteText(t, 40) + "\", not a whole number to " +
                        std::to_string(max));
            return std::strtol(t.c_str(), nullptr, 10);
        }
        bad(tag, name,
            std::string("is ") + (v->is_number() ? v->dump() : jsonType(*v)) +
                ", not a whole number");
    }

  private:
    [[noreturn]] void bad(const char* tag, const char* name, const std::string& problem) const {
        const std::string t = tag;
        throw InputError(where_ + " whose " + name + " (" + t.substr(0, 4) + "," + t.substr(4) +
                         ") " + problem);
    }
    // The attribute's Value list; nullptr when it has none.
    const json* values(const char* tag, const char* name) const {
        const auto it = ds_.find(tag);
        if (it == ds_.end() || it->is_null())
            return nullptr;
        if (!it->is_object())
            bad(tag, name, std::string("is ") + jsonType(*it) + ", not an attribute object");
        const auto v = it->find("Value");
        if (v == it->end() || v->is_null())
            return nullptr;
        if (!v->is_array())
            bad(tag, name, std::string("has a Value that is ") + jsonType(*v) + ", not a list");
        return v->empty() ? nullptr : &*v;
    }
    const json* first(const char* tag, const char* name) const {
        const json* list = values(tag, name);
        return list && !(*list)[0].is_null() ? &(*list)[0] : nullptr;
    }
    std::string checkedText(const json& v, const char* tag, const char* name) const {
        if (!v.is_string())
            bad(tag, name, std::string("is ") + jsonType(v) + ", not text");
        const std::string& s = v.get_ref<const std::string&>();
        if (s.size() > kMaxValueBytes)
            bad(tag, name,
                "is " + std::to_string(s.size()) + " bytes long (at most " +
                    std::to_string(kMaxValueBytes) + ")");
        return remoteValue(s);
    }

    const json& ds_;
    std::string where_;
};

std::string dcmString(DcmItem* item, const DcmTagKey& tag) {
    OFString v;
    if (item && item->findAndGetOFStringArray(tag, v).good()) {
        std::string s(v.c_str());
        while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
            s.pop_back();
        return s;
    }
    return {};
}

// The study's (or series') instances from a WADO-RS answer into files of their own, each at
// most `maxBytes`, no more of them than the `expected` the search announced (when it did).
// Messages name the archive, the UID asked for and the part, never the staging file.
class InstanceWriter {
  public:
    InstanceWriter(std::string folder, std::string studyUid, std::string seriesUid,
                   std::string service, const Progress& progress, int expected,
                   std::uint64_t maxBytes)
        : folder_(std::move(folder)),
          studyUid_(std::move(studyUid)),
          seriesUid_(std::move(seriesUid)),
          service_(std::move(service)),
          prefix_("the archive " + service_ + " "),
          progress_(progress),
          expected_(expected),
          maxBytes_(maxBytes) {}
    ~InstanceWriter() {
        if (fd_ >= 0)
            ::close(fd_);
    }
    InstanceWriter(const InstanceWriter&) = delete;
    InstanceWriter& operator=(const InstanceWriter&) = delete;

    void begin(const PartHeaders& headers) {
        if (expected_ > 0 && int(files_.size()) >= expected_)
            throw InputError(prefix_ + "sent more instances than the " + std::to_string(expected_) +
                             " its series search announced");
        if (const auto it = headers.find("content-type"); it != headers.end()) {
            const std::string type = contentTypeParameter(it->second, "");
            if (type != "application/dicom")
                throw InputError(prefix_ + "sent a part (" + part() + ") of type \"" +
                                 remoteText(type, 80) + "\", not application/dicom");
        }
        path_ = (fs::path(folder_) / ("w" + std::to_string(files_.size() + 1) + ".dcm")).string();
        fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd_ < 0)
            cannotWrite();
        bytes_ = 0;
    }
    void data(const char* bytes, std::size_t n) {
        bytes_ += n;
        if (bytes_ > maxBytes_)
            throw InputError(prefix_ + "sent an instance (" + part() + ") larger than " +
                             megabytes(maxBytes_) + " (--max-instance-mb " +
                             std::to_string(maxBytes_ >> 20) + ")");
        while (n > 0) {
            const ssize_t w = ::write(fd_, bytes, n);
            if (w < 0 && errno == EINTR)
                continue;
            if (w <= 0)
                cannotWrite();
            bytes += w;
            n -= std::size_t(w);
        }
    }
    void end() {
        if (::fsync(fd_) != 0)
            cannotWrite();
        ::close(fd_);
        fd_ = -1;
        quietDcmtk();
        DcmFileFormat ff;
        if (ff.loadFileUntilTag(path_.c_str(), EXS_Unknown, EGL_noChange, DCM_MaxReadLength,
                                ERM_autoDetect, DCM_PixelData)
                .bad())
            throw InputError(prefix_ + "sent a part (" + part() + ") that is not DICOM");
        DcmDataset* ds = ff.getDataset();
        const std::string sop = dcmString(ds, DCM_SOPInstanceUID);
        const std::string series = dcmString(ds, DCM_SeriesInstanceUID);
        if (dcmString(ds, DCM_StudyInstanceUID) != studyUid_ ||
            (!seriesUid_.empty() && series != seriesUid_))
            throw InputError(prefix_ + "sent an instance (" + part() +
                             ") of another study or series than the one asked for");
        if (!isDicomUid(sop) || !isDicomUid(series))
            throw InputError(prefix_ + "sent an instance (" + part() +
                             ") whose SOP Instance or Series Instance UID is no UID");
        files_.push_back(path_);
        if (progress_ && !progress_(int(files_.size()), expected_))
            throw Cancelled();
    }
    const std::vector<std::string>& files() const { return files_; }

  private:
    std::string part() const {
        return "part " + std::to_string(files_.size() + 1) + " of " +
               (seriesUid_.empty() ? "study " + studyUid_ : "series " + seriesUid_);
    }
    [[noreturn]] void cannotWrite() const {
        throw OutputError("the study store cannot take " + part() + " from the archive " +
                          service_ + " (" + std::strerror(errno) + ")");
    }

    std::string folder_, studyUid_, seriesUid_, service_, prefix_;
    const Progress& progress_;
    int expected_;
    std::uint64_t maxBytes_, bytes_ = 0;
    std::vector<std::string> files_;
    std::string path_;
    int fd_ = -1;
};

const char* kDicomJson = "Accept: application/dicom+json";

// The service root's scheme length (7 or 8), 0 when it is no http(s) URL.
std::size_t schemeLength(const std::string& url) {
    const std::string l = lower(url.substr(0, 8));
    return l.compare(0, 7, "http://") == 0 ? 7 : l == "https://" ? 8 : 0;
}

}  // namespace

std::string maskedUrl(const std::string& url) {
    const auto scheme = url.find("://");
    if (scheme == std::string::npos)
        return url;
    const std::size_t start = scheme + 3;
    const std::size_t end = std::min(url.find_first_of("/?#", start), url.size());
    const std::size_t at = url.rfind('@', end - 1);
    if (at == std::string::npos || at < start || end == start)
        return url;
    const std::string userinfo = url.substr(start, at - start);
    const auto colon = userinfo.find(':');
    const std::string shown =
        colon == std::string::npos ? "***" : userinfo.substr(0, colon) + ":***";
    return url.substr(0, start) + shown + url.substr(at);
}

std::string redirectProblem(const std::string& from, const std::string& location) {
    const UrlParts a = urlParts(from), b = urlParts(from, location);
    if (!a.ok || !b.ok || (b.scheme != "http" && b.scheme != "https"))
        return "not an http(s) URL";
    if (a.scheme == "https" && b.scheme == "http")
        return "from https to http";
    if (a.host != b.host)
        return "to another host than " + a.host;
    return {};
}

std::string checkDicomWebUrl(const std::string& url, const std::string& option) {
    const std::size_t scheme = schemeLength(url);
    const auto bad = [&](const std::string& why) {
        return UsageError(option + ": \"" + remoteText(maskedUrl(url), 200) +
                          "\" is not a DICOMweb service's URL (" + why +
                          "), e.g. http://pacs.example.org:8042/dicom-web");
    };
    if (scheme == 0)
        throw bad("it must begin with http:// or https://");
    for (unsigned char c : url)
        if (c <= 0x20 || c >= 0x7f)
            throw bad("a space or control character in it");
    if (url.find_first_of("?#", scheme) != std::string::npos)
        throw bad("the service root has no query");
    const std::string authority = url.substr(scheme, url.find('/', scheme) - scheme);
    const std::string hostPort = authority.substr(authority.find('@') + 1);
    const auto colon = hostPort.rfind(':');
    const bool bracket = !hostPort.empty() && hostPort.front() == '[';
    const std::string host = colon == std::string::npos || (bracket && hostPort.back() == ']')
                                 ? hostPort
                                 : hostPort.substr(0, colon);
    if (host.empty())
        throw bad("no host");
    if (colon != std::string::npos && !(bracket && hostPort.back() == ']')) {
        const auto port = decimal(hostPort.substr(colon + 1));
        if (!port || *port < 1 || *port > 65535)
            throw bad("the port must be 1 to 65535");
    }
    std::string out = url;
    while (out.size() > scheme + 1 && out.back() == '/')
        out.pop_back();
    return out;
}

DicomWebArchive::DicomWebArchive(const std::string& url, int timeoutSeconds)
    : DicomWebArchive(url, [timeoutSeconds] {
          AssociationSettings s;
          s.timeoutSeconds = timeoutSeconds;
          return s;
      }()) {}

DicomWebArchive::DicomWebArchive(const std::string& url, const AssociationSettings& settings)
    : url_(checkDicomWebUrl(url)), label_(maskedUrl(url_)), settings_(settings) {}

namespace {

// The bounds of a search (QIDO-RS) or a store (STOW-RS) answer.
Bounds jsonBounds(const AssociationSettings& s) {
    Bounds b;
    b.timeoutSeconds = s.timeoutSeconds;
    b.maxBytes = std::min(kMaxJsonAnswer, s.maxTransferBytes);
    return b;
}

// The DICOM JSON list of a QIDO-RS answer.
json qido(const std::string& root, const std::string& label, const Bounds& bounds,
          const std::string& path, const std::string& what) {
    Request r(root, label, bounds);
    const Answer a = r.send(path, what, {kDicomJson});
    r.expectOk(a, what);
    if (a.status == 204)
        return json::array();
    json j = parseAnswer(label, what, a.body);
    if (j.is_null())
        return json::array();
    if (!j.is_array())
        throw InputError("the archive " + label + " answered " + what +
                         " with something else than a DICOM JSON list: is it a DICOMweb service?");
    return j;
}

// The series of a study from a QIDO-RS answer, by Series Number.
std::vector<SeriesInfo> seriesOf(const std::string& root, const std::string& label,
                                 const Bounds& bounds, const std::string& studyUid) {
    if (!isDicomUid(studyUid))
        throw InputError("the archive " + label + ": \"" + remoteText(studyUid, 80) +
                         "\" is no Study Instance UID to search the series of");
    const std::string path = "/studies/" + studyUid +
                             "/series?includefield=0008103E&includefield=00200011"
                             "&includefield=00201209";
    const std::string what = "the series search (QIDO-RS GET " + label + path + ")";
    const json list = qido(root, label, bounds, path, what);
    std::vector<SeriesInfo> series;
    for (std::size_t i = 0; i < list.size(); ++i) {
        const Attributes ds(list[i], "the archive " + label + " answered " + what +
                                         " with series " + std::to_string(i + 1));
        SeriesInfo s;
        s.seriesUid = ds.uid("0020000E", "Series Instance UID");
        s.modality = ds.text("00080060", "Modality");
        s.description = ds.text("0008103E", "Series Description");
        if (const auto n = ds.integer("00200011", "Series Number", 999'999'999))
            s.number = int(*n);
        s.instances = int(
            ds.integer("00201209", "Number of Series Related Instances", 999'999'999).value_or(0));
        if (!s.seriesUid.empty())
            series.push_back(std::move(s));
    }
    std::sort(series.begin(), series.end(), [](const SeriesInfo& x, const SeriesInfo& y) {
        return x.number.value_or(1 << 30) < y.number.value_or(1 << 30);
    });
    return series;
}

}  // namespace

void DicomWebArchive::echo() const {
    const std::string path = "/studies?limit=1";
    const std::string what = "a search (QIDO-RS GET " + label_ + path + ")";
    qido(url_, label_, jsonBounds(settings_), path, what);
}

FindResult DicomWebArchive::findStudies(const FindKeys& keys, int limit) const {
    limit = std::max(limit, 1);
    std::string query;
    for (const auto& [key, value] : keys) {
        checkFindKey(key, value);
        // The keyword as QIDO-RS takes it, with the same wildcards and ranges as C-FIND.
        query += (query.empty() ? "?" : "&") + key + "=" + escape(value);
    }
    // Study Description, Modalities in Study, Accession Number: not all in QIDO's default set.
    // One study more than the limit says whether there are more.
    query += std::string(query.empty() ? "?" : "&") +
             "includefield=00081030&includefield=00080061&includefield=00080050&limit=" +
             std::to_string(limit + 1);
    const std::string path = "/studies" + query;
    const std::string what = "the study search (QIDO-RS GET " + label_ + path + ")";
    const json list = qido(url_, label_, jsonBounds(settings_), path, what);
    FindResult found;
    for (std::size_t i = 0; i < list.size(); ++i) {
        const Attributes ds(list[i], "the archive " + label_ + " answered " + what +
                                         " with study " + std::to_string(i + 1));
        StudyInfo s;
        s.studyUid = ds.uid("0020000D", "Study Instance UID");
        s.patientId = ds.text("00100020", "Patient ID");
        s.patientName = ds.person("00100010", "Patient's Name");
        s.studyDate = ds.text("00080020", "Study Date");
        s.accession = ds.text("00080050", "Accession Number");
        s.description = ds.text("00081030", "Study Description");
        s.modalities = ds.texts("00080061", "Modalities in Study");
        if (s.studyUid.empty())
            continue;
        if (int(found.studies.size()) == limit) {
            found.more = true;  // a service that ignores limit= sends them all: read, not kept
            continue;
        }
        found.studies.push_back(std::move(s));
    }
    // The series searches together within the timeout; a failing one is its study's problem.
    Bounds series = jsonBounds(settings_);
    series.deadline = Clock::now() + std::chrono::seconds(settings_.timeoutSeconds);
    series.deadlineWhy = "the " + std::to_string(settings_.timeoutSeconds) +
                         " s (--timeout) the series searches of a find have together";
    for (StudyInfo& s : found.studies) {
        if (Clock::now() >= *series.deadline) {
            s.seriesProblem =
                "its series were not searched: the find's series searches took "
                "their " +
                std::to_string(settings_.timeoutSeconds) + " s (--timeout)";
            continue;
        }
        try {
            s.series = seriesOf(url_, label_, series, s.studyUid);
        } catch (const InputError& e) {
            s.seriesProblem = e.what();
        }
    }
    return found;
}

std::vector<SeriesInfo> DicomWebArchive::findSeries(const std::string& studyUid) const {
    return seriesOf(url_, label_, jsonBounds(settings_), studyUid);
}

Retrieved DicomWebArchive::retrieve(const std::string& studyUid, const std::string& seriesUid,
                                    const std::string& folder, const Progress& progress) const {
    const std::string prefix = "the archive " + label_ + " ";
    for (const std::string* uid : {&studyUid, &seriesUid})
        if ((uid == &studyUid || !uid->empty()) && !isDicomUid(*uid))
            throw InputError(prefix + "cannot be asked for \"" + remoteText(*uid, 80) +
                             "\": it is no DICOM UID");
    const std::string what = seriesUid.empty() ? "study " + studyUid : "series " + seriesUid;
    const auto start = Clock::now();
    // The count to expect, from the series search.
    int expected = 0;
    bool found = false;
    for (const SeriesInfo& s : findSeries(studyUid))
        if (seriesUid.empty() || s.seriesUid == seriesUid) {
            expected += s.instances;
            found = true;
        }
    if (!found)
        throw InputError(prefix + "holds no " + what +
                         (seriesUid.empty() ? "" : " in study " + studyUid));

    std::string path = "/studies/" + studyUid;
    if (!seriesUid.empty())
        path += "/series/" + seriesUid;
    const std::string during = "the WADO-RS retrieve of " + what + " (GET " + label_ + path + ")";
    InstanceWriter writer(folder, studyUid, seriesUid, label_, progress, expected,
                          settings_.maxInstanceBytes);
    std::unique_ptr<MultipartParser> parser;
    bool gzipped = false;
    const Request::Body body = [&](const Answer& a, const char* bytes, std::size_t n) {
        if (!parser) {  // the first bytes: the answer's type says how it is cut into parts
            gzipped = n >= 2 && bytes[0] == '\x1f' && bytes[1] == '\x8b';
            const std::string type = contentTypeParameter(a.contentType, "");
            const std::string boundary = contentTypeParameter(a.contentType, "boundary");
            if (type != "multipart/related" || boundary.empty())
                throw InputError(prefix + "answered with \"" + remoteText(a.contentType, 120) +
                                 "\", not multipart/related with a boundary");
            parser = std::make_unique<MultipartParser>(
                boundary,
                MultipartParser::Handler{[&](const PartHeaders& h) { writer.begin(h); },
                                         [&](const char* d, std::size_t k) { writer.data(d, k); },
                                         [&] { writer.end(); }},
                "the archive " + label_);
        }
        parser->feed(bytes, n);
    };
    const auto sofar = [&] {
        return " (" + std::to_string(writer.files().size()) +
               " instances had arrived; none was kept)";
    };
    Bounds bounds;
    bounds.timeoutSeconds = settings_.timeoutSeconds;
    bounds.maxBytes = settings_.maxTransferBytes;
    bounds.cap = "--max-transfer-mb " + std::to_string(settings_.maxTransferBytes >> 20);
    Request request(url_, label_, bounds);
    try {
        // The instances as stored; a service that cannot send them so (406) sends its default,
        // Explicit VR Little Endian.
        Answer a = request.send(
            path, during,
            {"Accept: multipart/related; type=\"application/dicom\"; transfer-syntax=*"}, nullptr,
            body);
        if (a.status == 406)
            a = request.send(path, during,
                             {"Accept: multipart/related; type=\"application/dicom\""}, nullptr,
                             body);
        if (a.status == 404)
            throw InputError(prefix + "holds no " + what + " to retrieve (404 to GET " + label_ +
                             path + ")");
        request.expectOk(a, during);
        if (!parser)
            throw InputError(prefix + "answered " + during + " with an empty body");
        if (gzipped && parser->parts() == 0 && !parser->closed())
            throw InputError(prefix + "sent a gzip-compressed answer, which was not asked for " +
                             "(no Content-Encoding said so)");
        parser->finish();
    } catch (const InputError& e) {
        std::string m = e.what();
        if (m.find(" during ") == std::string::npos)
            m += " during " + during;
        throw InputError(m + sofar());
    }
    const std::vector<std::string>& files = writer.files();
    if (files.empty())
        throw InputError(prefix + "holds no " + what);
    if (int(files.size()) < expected)
        throw InputError(prefix + "announced " + std::to_string(expected) + " instances of " +
                         what + " but " + std::to_string(files.size()) + " arrived" + sofar());
    Retrieved r;
    r.files = files;
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    r.method = "WADO-RS";
    return r;
}

std::string DicomWebArchive::store(const std::string& file) const {
    quietDcmtk();
    DcmFileFormat ff;
    if (ff.loadFileUntilTag(file.c_str(), EXS_Unknown, EGL_noChange, DCM_MaxReadLength,
                            ERM_autoDetect, DCM_PixelData)
            .bad())
        throw InputError(file + ": not a DICOM file that can be sent");
    const std::string sop = dcmString(ff.getDataset(), DCM_SOPInstanceUID);
    if (sop.empty() || dcmString(ff.getDataset(), DCM_SOPClassUID).empty())
        throw InputError(file + ": has no SOP Class or SOP Instance UID to send it with");
    std::ifstream in(file, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (!in.good() && !in.eof())
        throw InputError(file + ": cannot be read");
    // A boundary that the file does not contain.
    std::mt19937_64 random{std::random_device{}()};
    std::string boundary;
    do {
        char buf[40];
        std::snprintf(buf, sizeof buf, "clearview-%016llx%08llx",
                      static_cast<unsigned long long>(random()),
                      static_cast<unsigned long long>(random() & 0xffffffffULL));
        boundary = buf;
    } while (bytes.find(boundary) != std::string::npos);
    const std::string post = "--" + boundary + "\r\nContent-Type: application/dicom\r\n\r\n" +
                             bytes + "\r\n--" + boundary + "--\r\n";
    const std::string what = "the STOW-RS of " + file + " (POST " + label_ + "/studies)";
    Request r(url_, label_, jsonBounds(settings_));
    const Answer a = r.send("/studies", what,
                            {kDicomJson,
                             "Content-Type: multipart/related; type=\"application/dicom\"; "
                             "boundary=" +
                                 boundary},
                            &post);
    // An error answer need not be JSON (its first 64 KB were read); a refusal's list is.
    json j = a.ok() ? parseAnswer(label_, what, a.body) : json::parse(a.body, nullptr, false);
    // PS3.18 10.5.3: Failed SOP Sequence (0008,1198), Referenced SOP Sequence (0008,1199).
    const auto items = [&](const char* tag) {
        if (j.is_object() && j.contains(tag) && j[tag].is_object() && j[tag].contains("Value") &&
            j[tag]["Value"].is_array())
            return j[tag]["Value"];
        return json::array();
    };
    const std::string answered = "the archive " + label_ + " answered " + what + " with ";
    for (const json& failed : items("00081198")) {
        std::string reason;
        try {
            if (const auto code = Attributes(failed, answered + "a failed instance")
                                      .integer("00081197", "Failure Reason", 0xffff)) {
                char hex[16];
                std::snprintf(hex, sizeof hex, "0x%04lX", static_cast<unsigned long>(*code));
                reason = std::string(", failure reason ") + hex;
            }
        } catch (const InputError& e) {  // refused all the same; why, it does not say well
            reason = "; " + std::string(e.what()).substr(answered.size());
        }
        throw InputError("the archive " + label_ + " refused to store " + file + " (HTTP " +
                         std::to_string(a.status) + reason + ")");
    }
    r.expectOk(a, what);
    bool stored = false;
    for (const json& ref : items("00081199"))
        stored = stored || Attributes(ref, answered + "a stored instance")
                                   .uid("00081155", "Referenced SOP Instance UID") == sop;
    if (!stored)
        throw InputError("the archive " + label_ + " did not confirm storing " + file + " (" + sop +
                         " is not in its answer to " + what + ")");
    return sop;
}

}  // namespace clearview::io::net
