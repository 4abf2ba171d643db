// A multipart/related body (RFC 2046, RFC 2387) parsed as it arrives, part by part, as a WADO-RS
// retrieve answers: the boundary from the Content-Type, each part's headers, each part's bytes
// handed on in pieces (never the whole body in memory), the delimiters found wherever the reads
// split them. Malformed bodies throw InputError naming `source` (the URL); what the body says
// joins the message cleaned (remoteText). The preamble and the epilogue take at most a MB each.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <string>

namespace clearview::io::net {

// Header names in lower case -> values (folded lines unfolded, spaces trimmed).
using PartHeaders = std::map<std::string, std::string>;

// The value of a Content-Type's parameter (`name` in lower case), quoted or not; empty when it
// has none. Also the media type itself in lower case with name "" ("multipart/related").
std::string contentTypeParameter(const std::string& contentType, const std::string& name);

class MultipartParser {
  public:
    struct Handler {
        std::function<void(const PartHeaders&)> begin;       // a part's headers read
        std::function<void(const char*, std::size_t)> data;  // some of its bytes, in order
        std::function<void()> end;                           // its last byte given
    };

    // `boundary` as the Content-Type's boundary parameter gives it (1-70 characters).
    MultipartParser(const std::string& boundary, Handler handler, std::string source);

    // The next bytes of the body. Throws InputError on a malformed body (and whatever the
    // handler throws).
    void feed(const char* bytes, std::size_t n);
    // The body ended: throws InputError unless the close delimiter was seen (a body cut off).
    void finish() const;

    bool closed() const { return state_ == State::Epilogue; }
    int parts() const { return parts_; }

  private:
    enum class State { Preamble, AfterDelimiter, Headers, Body, Epilogue };
    void parseHeaders(const std::string& block);
    [[noreturn]] void fail(const std::string& what) const;

    std::string delimiter_;  // CRLF "--" boundary
    Handler handler_;
    std::string source_;
    State state_ = State::Preamble;
    std::string buffer_;  // bytes not yet handed on (at most a delimiter's length in Body)
    int parts_ = 0;
    std::size_t partBytes_ = 0;
    std::size_t outside_ = 0;    // bytes of the preamble and the epilogue
    long long partLength_ = -1;  // the part's Content-Length, -1 without one
};

}  // namespace clearview::io::net
