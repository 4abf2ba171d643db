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

#include "core/Error.h"
#include "core/Text.h"
#include "io/DicomText.h"
#include "io/LibraryLogs.h"
#include "io/SeriesSummary.h"
#include "io/net/HttpRequest.h"
#include "io/net/InstanceWriter.h"
#include "io/net/Multipart.h"
#include "io/net/Urls.h"

namespace clearview::io::net {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// A search answer (QIDO-RS) is a list of studies or series, a STOW-RS answer a list of
// instances: more than these is no such list, and parsing it would cost many times its size
// (docs/CLI.md, Archives).
constexpr std::uint64_t kMaxJsonAnswer = std::uint64_t(64) << 20;
constexpr int kMaxJsonDepth = 32;
constexpr std::size_t kMaxJsonValues = 2'000'000;
// A text value of the study model (VRs LO and PN hold 64 characters).
constexpr std::size_t kMaxValueBytes = 1024;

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

    // A Series Number: a JSON whole number or the text of a DICOM IS (io/SeriesSummary.h), none
    // when absent or all spaces.
    std::optional<int> seriesNumber(const char* tag, const char* name) const {
        const json* v = first(tag, name);
        if (!v)
            return std::nullopt;
        if (!v->is_string() && !v->is_number_integer())  // unsigned numbers are integers too
            bad(tag, name,
                std::string("is ") + (v->is_number() ? v->dump() : jsonType(*v)) +
                    ", not a whole number");
        const std::string text = v->is_string() ? v->get<std::string>() : v->dump();
        if (text.find_first_not_of(' ') == std::string::npos)
            return std::nullopt;
        const std::optional<int> n = parseSeriesNumber(text);
        if (!n)
            bad(tag, name,
                "is " + (v->is_string() ? "\"" + remoteText(text, 40) + "\"" : text) +
                    ", not a whole number from -2147483648 to 2147483647");
        return n;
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

const char* kDicomJson = "Accept: application/dicom+json";

}  // namespace

DicomWebArchive::DicomWebArchive(const std::string& url, int timeoutSeconds)
    : DicomWebArchive(url, [timeoutSeconds] {
          AssociationSettings s;
          s.timeoutSeconds = timeoutSeconds;
          return s;
      }()) {}

DicomWebArchive::DicomWebArchive(const std::string& url, AssociationSettings settings)
    : url_(checkDicomWebUrl(url)), label_(maskedUrl(url_)), settings_(std::move(settings)) {}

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
        s.number = ds.seriesNumber("00200011", "Series Number");
        s.instances = int(
            ds.integer("00201209", "Number of Series Related Instances", 999'999'999).value_or(0));
        if (!s.seriesUid.empty())
            series.push_back(std::move(s));
    }
    sortBySeriesNumber(series);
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
                                    const std::string& folder,
                                    const InstanceProgress& progress) const {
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
    std::string sop = dicomString(ff.getDataset(), DCM_SOPInstanceUID);
    if (sop.empty() || dicomString(ff.getDataset(), DCM_SOPClassUID).empty())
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
