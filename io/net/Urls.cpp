#include "io/net/Urls.h"

#include <curl/curl.h>

#include <algorithm>
#include <memory>

#include "core/Error.h"
#include "core/Text.h"
#include "io/net/Archive.h"

namespace clearview::io::net {

namespace {

// The service root's scheme length (7 or 8), 0 when it is no http(s) URL.
std::size_t schemeLength(const std::string& url) {
    const std::string l = lower(url.substr(0, 8));
    return l.compare(0, 7, "http://") == 0 ? 7 : l == "https://" ? 8 : 0;
}

}  // namespace

UrlParts urlParts(const std::string& base, const std::string& location) {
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

std::optional<std::uint64_t> decimal(const std::string& s) {
    if (s.empty() || s.size() > 18 || s.find_first_not_of("0123456789") != std::string::npos)
        return std::nullopt;
    std::uint64_t v = 0;
    for (char c : s)
        v = v * 10 + std::uint64_t(c - '0');
    return v;
}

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

}  // namespace clearview::io::net
