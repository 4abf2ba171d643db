#include "io/net/DicomWebArchive.h"

#include <curl/curl.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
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
#include "io/data/Error.h"
#include "io/net/Multipart.h"

namespace cv::io::net {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string lower(std::string s) {
    for (char& c : s)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// QIDO-RS answers are lists of studies or series: more than this is not one.
constexpr std::size_t kMaxJsonAnswer = std::size_t(256) << 20;

// What a failed transfer means for the user, as the rest of a sentence naming the service.
std::string describe(CURLcode code, long osErrno, const std::string& detail, int timeoutSeconds) {
    const std::string seconds = std::to_string(timeoutSeconds) + " s";
    const std::string d = lower(detail);
    switch (code) {
        case CURLE_COULDNT_CONNECT:
            if (osErrno == ECONNREFUSED || d.find("refused") != std::string::npos)
                return "is not listening (connection refused): is the service running, and the "
                       "URL right?";
            return "cannot be reached (" + detail + ")";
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
        default:
            return "failed: " + (detail.empty() ? std::string(curl_easy_strerror(code)) : detail);
    }
}

void globalInit() {
    static std::once_flag once;
    std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

// The HTTP answer to one request.
struct Answer {
    long status = 0;
    std::string reason, contentType;
    std::string body;  // collected when the request has no body handler, or for an error status
    bool ok() const { return status >= 200 && status < 300; }
};

// One request of this service. `onBody` (when given) has the bytes of a 2xx answer as they
// arrive; what it throws ends the transfer and is thrown again by send().
class Request {
  public:
    using Body = std::function<void(const Answer&, const char*, std::size_t)>;

    Request(std::string service, int timeoutSeconds)
        : service_(std::move(service)), timeout_(timeoutSeconds) {}

    Answer send(const std::string& url, const std::string& what,
                const std::vector<std::string>& headers, const std::string* post = nullptr,
                const Body& onBody = {}) {
        globalInit();
        const std::unique_ptr<CURL, void (*)(CURL*)> curl(curl_easy_init(), curl_easy_cleanup);
        if (!curl)
            throw InputError("the archive " + service_ + ": cannot start a request (curl)");
        curl_slist* list = nullptr;
        for (const std::string& h : headers)
            list = curl_slist_append(list, h.c_str());
        list = curl_slist_append(list, "Expect:");  // no 100-continue round trip
        const std::unique_ptr<curl_slist, void (*)(curl_slist*)> owned(list, curl_slist_free_all);
        char error[CURL_ERROR_SIZE] = {0};
        answer_ = {};
        onBody_ = &onBody;
        failure_ = nullptr;
        CURL* c = curl.get();
        curl_easy_setopt(c, CURLOPT_URL, url.c_str());
        curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
        curl_easy_setopt(c, CURLOPT_PROTOCOLS_STR, "http,https");
        curl_easy_setopt(c, CURLOPT_REDIR_PROTOCOLS_STR, "http,https");
        curl_easy_setopt(c, CURLOPT_FOLLOWLOCATION, 1L);
        curl_easy_setopt(c, CURLOPT_MAXREDIRS, 5L);
        curl_easy_setopt(c, CURLOPT_CONNECTTIMEOUT, long(timeout_));
        // A service that stops sending (or taking) bytes for the timeout fails (onProgress:
        // libcurl's own low-speed limit averages over seconds past, and fires late).
        curl_easy_setopt(c, CURLOPT_NOPROGRESS, 0L);
        curl_easy_setopt(c, CURLOPT_XFERINFOFUNCTION, &Request::onProgress);
        curl_easy_setopt(c, CURLOPT_XFERINFODATA, this);
        lastMove_ = std::chrono::steady_clock::now();
        lastDown_ = lastUp_ = 0;
        stalled_ = false;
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
        if (stalled_) {
            curl_off_t connected = 0;
            curl_easy_getinfo(c, CURLINFO_CONNECT_TIME_T, &connected);
            const std::string seconds = std::to_string(timeout_) + " s";
            throw InputError("the archive " + service_ + " " +
                             (connected == 0
                                  ? "did not answer within " + seconds + " (no connection)"
                                  : "stopped answering (nothing within " + seconds + ")") +
                             " during " + what);
        }
        if (code != CURLE_OK) {
            long osErrno = 0;
            curl_easy_getinfo(c, CURLINFO_OS_ERRNO, &osErrno);
            throw InputError("the archive " + service_ + " " +
                             describe(code, osErrno, error, timeout_) + " during " + what);
        }
        curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &answer_.status);
        return answer_;
    }

    // Throws InputError unless the answer is a 2xx.
    void expectOk(const Answer& a, const std::string& what) const {
        if (a.ok())
            return;
        std::string text = a.body.substr(0, 300);
        if (const json j = json::parse(a.body, nullptr, false); j.is_object()) {
            if (j.contains("Message") && j["Message"].is_string())  // Orthanc's error object
                text = j["Message"].get<std::string>();
            else if (j.contains("message") && j["message"].is_string())
                text = j["message"].get<std::string>();
        }
        std::replace_if(
            text.begin(), text.end(), [](char ch) { return ch == '\n' || ch == '\r'; }, ' ');
        throw InputError("the archive " + service_ + " answered " + std::to_string(a.status) +
                         (a.reason.empty() ? "" : " " + a.reason) + " to " + what +
                         (a.status == 404 ? " (is the URL the service's root?)" : "") +
                         (text.find_first_not_of(" \t") == std::string::npos ? "" : ": " + text));
    }

  private:
    static std::size_t onHeader(char* data, std::size_t size, std::size_t n, void* self) {
        auto* r = static_cast<Request*>(self);
        std::string line(data, size * n);
        while (!line.empty() && (line.back() == '\n' || line.back() == '\r'))
            line.pop_back();
        if (line.compare(0, 5, "HTTP/") == 0) {  // a status line: a new answer (after 1xx, 3xx)
            r->answer_ = {};
            const auto sp = line.find(' ');
            if (sp != std::string::npos) {
                r->answer_.status = std::strtol(line.c_str() + sp + 1, nullptr, 10);
                const auto sp2 = line.find(' ', sp + 1);
                if (sp2 != std::string::npos)
                    r->answer_.reason = line.substr(sp2 + 1);
            }
        } else if (lower(line.substr(0, 13)) == "content-type:") {
            const auto v = line.find_first_not_of(" \t", 13);
            r->answer_.contentType = v == std::string::npos ? "" : line.substr(v);
        }
        return size * n;
    }

    static int onProgress(void* self, curl_off_t, curl_off_t down, curl_off_t, curl_off_t up) {
        auto* r = static_cast<Request*>(self);
        const auto now = std::chrono::steady_clock::now();
        if (down != r->lastDown_ || up != r->lastUp_) {
            r->lastDown_ = down;
            r->lastUp_ = up;
            r->lastMove_ = now;
        } else if (now - r->lastMove_ > std::chrono::seconds(r->timeout_)) {
            r->stalled_ = true;
            return 1;  // ends the transfer
        }
        return 0;
    }

    static std::size_t onWrite(char* data, std::size_t size, std::size_t n, void* self) {
        auto* r = static_cast<Request*>(self);
        const std::size_t bytes = size * n;
        try {
            if (r->answer_.ok() && r->onBody_ && *r->onBody_) {
                (*r->onBody_)(r->answer_, data, bytes);
            } else {
                if (r->answer_.body.size() + bytes > kMaxJsonAnswer)
                    throw InputError("the archive " + r->service_ +
                                     " sent an answer of more than " +
                                     std::to_string(kMaxJsonAnswer >> 20) + " MB");
                r->answer_.body.append(data, bytes);
            }
            return bytes;
        } catch (...) {
            r->failure_ = std::current_exception();
            return 0;  // ends the transfer
        }
    }

    std::string service_;
    int timeout_;
    Answer answer_;
    const Body* onBody_ = nullptr;
    std::exception_ptr failure_;
    std::chrono::steady_clock::time_point lastMove_;
    curl_off_t lastDown_ = 0, lastUp_ = 0;
    bool stalled_ = false;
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

// DICOM JSON (PS3.18 F.2): the first value of an attribute as text.
std::string text(const json& ds, const char* tag) {
    const auto it = ds.find(tag);
    if (it == ds.end() || !it->is_object())
        return {};
    const auto v = it->find("Value");
    if (v == it->end() || !v->is_array() || v->empty())
        return {};
    const json& first = (*v)[0];
    if (first.is_string())
        return first.get<std::string>();
    if (first.is_number_integer())
        return std::to_string(first.get<long long>());
    if (first.is_number())
        return std::to_string(first.get<double>());
    if (first.is_object() && first.contains("Alphabetic") && first["Alphabetic"].is_string())
        return first["Alphabetic"].get<std::string>();
    return {};
}

std::vector<std::string> texts(const json& ds, const char* tag) {
    std::vector<std::string> out;
    const auto it = ds.find(tag);
    if (it == ds.end() || !it->is_object() || !it->contains("Value") || !(*it)["Value"].is_array())
        return out;
    for (const json& v : (*it)["Value"])
        if (v.is_string() && !v.get<std::string>().empty())
            out.push_back(v.get<std::string>());
    return out;
}

std::optional<int> integer(const json& ds, const char* tag) {
    const std::string t = text(ds, tag);
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos)
        return std::nullopt;
    return std::stoi(t);
}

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

void fsyncFile(int fd, const std::string& path) {
    if (::fsync(fd) != 0)
        throw OutputError(path + ": cannot be flushed to disk (" + std::strerror(errno) + ")");
}

// The study's (or series') instances from a WADO-RS answer into files of their own.
class InstanceWriter {
  public:
    InstanceWriter(std::string folder, std::string studyUid, std::string seriesUid,
                   std::string service, const Progress& progress, int expected)
        : folder_(std::move(folder)),
          studyUid_(std::move(studyUid)),
          seriesUid_(std::move(seriesUid)),
          service_(std::move(service)),
          progress_(progress),
          expected_(expected) {}
    ~InstanceWriter() {
        if (fd_ >= 0)
            ::close(fd_);
    }
    InstanceWriter(const InstanceWriter&) = delete;
    InstanceWriter& operator=(const InstanceWriter&) = delete;

    void begin(const PartHeaders& headers) {
        if (const auto it = headers.find("content-type"); it != headers.end()) {
            const std::string type = contentTypeParameter(it->second, "");
            if (type != "application/dicom")
                throw InputError("the archive " + service_ + " sent a part of type \"" + type +
                                 "\", not application/dicom");
        }
        path_ = (fs::path(folder_) / ("w" + std::to_string(files_.size() + 1) + ".dcm")).string();
        fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd_ < 0)
            throw OutputError(path_ + ": cannot be written (" + std::strerror(errno) + ")");
    }
    void data(const char* bytes, std::size_t n) {
        while (n > 0) {
            const ssize_t w = ::write(fd_, bytes, n);
            if (w < 0 && errno == EINTR)
                continue;
            if (w <= 0)
                throw OutputError(path_ + ": cannot be written (" + std::strerror(errno) + ")");
            bytes += w;
            n -= std::size_t(w);
        }
    }
    void end() {
        fsyncFile(fd_, path_);
        ::close(fd_);
        fd_ = -1;
        quietDcmtk();
        DcmFileFormat ff;
        if (ff.loadFileUntilTag(path_.c_str(), EXS_Unknown, EGL_noChange, DCM_MaxReadLength,
                                ERM_autoDetect, DCM_PixelData)
                .bad())
            throw InputError("the archive " + service_ + " sent a part that is not DICOM");
        DcmDataset* ds = ff.getDataset();
        if (dcmString(ds, DCM_SOPInstanceUID).empty() ||
            dcmString(ds, DCM_StudyInstanceUID) != studyUid_ ||
            (!seriesUid_.empty() && dcmString(ds, DCM_SeriesInstanceUID) != seriesUid_))
            throw InputError("the archive " + service_ +
                             " sent an instance of another study or series than the one asked for");
        files_.push_back(path_);
        if (progress_ && !progress_(int(files_.size()), expected_))
            throw Cancelled();
    }
    const std::vector<std::string>& files() const { return files_; }

  private:
    std::string folder_, studyUid_, seriesUid_, service_;
    const Progress& progress_;
    int expected_;
    std::vector<std::string> files_;
    std::string path_;
    int fd_ = -1;
};

const char* kDicomJson = "Accept: application/dicom+json";

}  // namespace

std::string checkDicomWebUrl(const std::string& url, const std::string& option) {
    const std::string l = lower(url);
    const std::size_t scheme = l.compare(0, 7, "http://") == 0    ? 7
                               : l.compare(0, 8, "https://") == 0 ? 8
                                                                  : 0;
    const auto bad = [&](const std::string& why) {
        return UsageError(option + ": \"" + url + "\" is not a DICOMweb service's URL (" + why +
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
        const std::string port = hostPort.substr(colon + 1);
        if (port.empty() || port.size() > 5 ||
            port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) < 1 ||
            std::stoi(port) > 65535)
            throw bad("the port must be 1 to 65535");
    }
    std::string out = url;
    while (out.size() > scheme + 1 && out.back() == '/')
        out.pop_back();
    return out;
}

DicomWebArchive::DicomWebArchive(const std::string& url, int timeoutSeconds)
    : url_(checkDicomWebUrl(url)), timeoutSeconds_(timeoutSeconds) {}

void DicomWebArchive::echo() const {
    const std::string url = url_ + "/studies?limit=1";
    const std::string what = "a search (QIDO-RS GET " + url + ")";
    Request r(url_, timeoutSeconds_);
    const Answer a = r.send(url, what, {kDicomJson});
    r.expectOk(a, what);
    if (a.status != 204 && !json::parse(a.body, nullptr, false).is_array())
        throw InputError("the archive " + url_ + " answered " + what +
                         " with something else than DICOM JSON: is it a DICOMweb service?");
}

namespace {

// The DICOM JSON list of a QIDO-RS answer.
json qido(const std::string& service, int timeout, const std::string& url,
          const std::string& what) {
    Request r(service, timeout);
    const Answer a = r.send(url, what, {kDicomJson});
    r.expectOk(a, what);
    if (a.status == 204 || a.body.find_first_not_of(" \t\r\n") == std::string::npos)
        return json::array();
    json j = json::parse(a.body, nullptr, false);
    if (!j.is_array())
        throw InputError("the archive " + service + " answered " + what +
                         " with something else than a DICOM JSON list: is it a DICOMweb service?");
    return j;
}

}  // namespace

std::vector<StudyInfo> DicomWebArchive::findStudies(const FindKeys& keys) const {
    std::string query;
    for (const auto& [key, value] : keys) {
        checkFindKey(key, value);
        // The keyword as QIDO-RS takes it, with the same wildcards and ranges as C-FIND.
        query += (query.empty() ? "?" : "&") + key + "=" + escape(value);
    }
    // Study Description, Modalities in Study, Accession Number: not all in QIDO's default set.
    query += std::string(query.empty() ? "?" : "&") +
             "includefield=00081030&includefield=00080061&includefield=00080050";
    const std::string url = url_ + "/studies" + query;
    const json list =
        qido(url_, timeoutSeconds_, url, "the study search (QIDO-RS GET " + url + ")");
    std::vector<StudyInfo> studies;
    for (const json& ds : list) {
        if (!ds.is_object())
            continue;
        StudyInfo s;
        s.studyUid = text(ds, "0020000D");
        s.patientId = text(ds, "00100020");
        s.patientName = text(ds, "00100010");
        s.studyDate = text(ds, "00080020");
        s.accession = text(ds, "00080050");
        s.description = text(ds, "00081030");
        s.modalities = texts(ds, "00080061");
        if (!s.studyUid.empty())
            studies.push_back(std::move(s));
    }
    for (StudyInfo& s : studies)
        s.series = findSeries(s.studyUid);
    return studies;
}

std::vector<SeriesInfo> DicomWebArchive::findSeries(const std::string& studyUid) const {
    const std::string url = url_ + "/studies/" + escape(studyUid) +
                            "/series?includefield=0008103E&includefield=00200011"
                            "&includefield=00201209";
    const json list =
        qido(url_, timeoutSeconds_, url, "the series search (QIDO-RS GET " + url + ")");
    std::vector<SeriesInfo> series;
    for (const json& ds : list) {
        if (!ds.is_object())
            continue;
        SeriesInfo s;
        s.seriesUid = text(ds, "0020000E");
        s.modality = text(ds, "00080060");
        s.description = text(ds, "0008103E");
        s.number = integer(ds, "00200011");
        s.instances = integer(ds, "00201209").value_or(0);
        if (!s.seriesUid.empty())
            series.push_back(std::move(s));
    }
    std::sort(series.begin(), series.end(), [](const SeriesInfo& x, const SeriesInfo& y) {
        return x.number.value_or(1 << 30) < y.number.value_or(1 << 30);
    });
    return series;
}

Retrieved DicomWebArchive::retrieve(const std::string& studyUid, const std::string& seriesUid,
                                    const std::string& folder, const Progress& progress) const {
    const std::string what = seriesUid.empty() ? "study " + studyUid : "series " + seriesUid;
    const std::string prefix = "the archive " + url_ + " ";
    const auto start = std::chrono::steady_clock::now();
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

    std::string url = url_ + "/studies/" + escape(studyUid);
    if (!seriesUid.empty())
        url += "/series/" + escape(seriesUid);
    const std::string during = "the WADO-RS retrieve of " + what + " (GET " + url + ")";
    InstanceWriter writer(folder, studyUid, seriesUid, url_, progress, expected);
    std::unique_ptr<MultipartParser> parser;
    const Request::Body body = [&](const Answer& a, const char* bytes, std::size_t n) {
        if (!parser) {  // the first bytes: the answer's type says how it is cut into parts
            const std::string type = contentTypeParameter(a.contentType, "");
            const std::string boundary = contentTypeParameter(a.contentType, "boundary");
            if (type != "multipart/related" || boundary.empty())
                throw InputError(prefix + "answered with \"" + a.contentType +
                                 "\", not multipart/related with a boundary");
            parser = std::make_unique<MultipartParser>(
                boundary,
                MultipartParser::Handler{[&](const PartHeaders& h) { writer.begin(h); },
                                         [&](const char* d, std::size_t k) { writer.data(d, k); },
                                         [&] { writer.end(); }},
                "the archive " + url_);
        }
        parser->feed(bytes, n);
    };
    const auto sofar = [&] {
        return " (" + std::to_string(writer.files().size()) +
               " instances had arrived; none was kept)";
    };
    Request request(url_, timeoutSeconds_);
    try {
        // The instances as stored; a service that cannot send them so (406) sends its default,
        // Explicit VR Little Endian.
        Answer a = request.send(
            url, during,
            {"Accept: multipart/related; type=\"application/dicom\"; transfer-syntax=*"}, nullptr,
            body);
        if (a.status == 406)
            a = request.send(url, during, {"Accept: multipart/related; type=\"application/dicom\""},
                             nullptr, body);
        if (a.status == 404)
            throw InputError(prefix + "holds no " + what + " to retrieve (404 to GET " + url + ")");
        request.expectOk(a, during);
        if (!parser)
            throw InputError(prefix + "answered " + during + " with an empty body");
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
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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
    const std::string url = url_ + "/studies";
    const std::string what = "the STOW-RS of " + file + " (POST " + url + ")";
    Request r(url_, timeoutSeconds_);
    const Answer a = r.send(url, what,
                            {kDicomJson,
                             "Content-Type: multipart/related; type=\"application/dicom\"; "
                             "boundary=" +
                                 boundary},
                            &post);
    const json j = json::parse(a.body, nullptr, false);
    // PS3.18 10.5.3: Failed SOP Sequence (0008,1198), Referenced SOP Sequence (0008,1199).
    const auto items = [&](const char* tag) {
        if (j.is_object() && j.contains(tag) && j[tag].is_object() && j[tag].contains("Value") &&
            j[tag]["Value"].is_array())
            return j[tag]["Value"];
        return json::array();
    };
    for (const json& failed : items("00081198")) {
        const std::string reason = failed.is_object() ? text(failed, "00081197") : "";
        std::string hex;
        if (!reason.empty() && reason.find_first_not_of("0123456789") == std::string::npos) {
            char buf[16];
            std::snprintf(buf, sizeof buf, "0x%04X", unsigned(std::stoul(reason)));
            hex = buf;
        }
        throw InputError("the archive " + url_ + " refused to store " + file + " (HTTP " +
                         std::to_string(a.status) + (hex.empty() ? "" : ", failure reason " + hex) +
                         ")");
    }
    r.expectOk(a, what);
    bool stored = false;
    for (const json& ref : items("00081199"))
        stored = stored || (ref.is_object() && text(ref, "00081155") == sop);
    if (!stored)
        throw InputError("the archive " + url_ + " did not confirm storing " + file + " (" + sop +
                         " is not in its answer to " + what + ")");
    return sop;
}

}  // namespace cv::io::net
