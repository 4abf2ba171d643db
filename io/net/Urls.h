// The URLs of DICOMweb services: which ones we take, how messages show them, which redirects we
// follow (docs/CLI.md, Archives).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace clearview::io::net {

// A DICOMweb service root as the user gives it: http:// or https://, a host, then an optional
// port and path; returned without a trailing slash. Throws UsageError naming `option` otherwise
// (the URL in it with its credentials masked).
std::string checkDicomWebUrl(const std::string& url, const std::string& option = "--dicomweb");

// The URL as messages, logs and views show it: a password in it (http://user:pass@host) as
// "***", and credentials without a user name ("http://token@host") too.
std::string maskedUrl(const std::string& url);

// Why a redirect from `from` to `location` (absolute or relative to `from`) is not followed: to
// another host, from https to http, or to something that is no http(s) URL. Empty when it may
// be followed.
std::string redirectProblem(const std::string& from, const std::string& location);

// The parts of an absolute http(s) URL, or of `location` resolved against it.
struct UrlParts {
    bool ok = false;
    std::string url, scheme, host;
};
UrlParts urlParts(const std::string& base, const std::string& location = "");

// A decimal header value (Content-Length); nullopt for anything else or past 2^63.
std::optional<std::uint64_t> decimal(const std::string& s);

}  // namespace clearview::io::net
