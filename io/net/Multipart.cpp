#include "io/net/Multipart.h"

#include <cctype>
#include <cstdlib>
#include <utility>

#include "core/Error.h"
#include "core/Text.h"
#include "io/net/Archive.h"

namespace clearview::io::net {

namespace {

constexpr std::size_t kMaxHeaders = std::size_t(64) * 1024;
// Text before the first boundary and after the last: a body of parts has little (RFC 2046 5.1.1
// allows it, nobody sends much).
constexpr std::size_t kMaxOutside = 1 << 20;

}  // namespace

std::string contentTypeParameter(const std::string& contentType, const std::string& name) {
    // media-type *( ";" name "=" ( token / quoted-string ) )
    std::size_t i = contentType.find(';');
    if (name.empty())
        return lower(trim(contentType.substr(0, i)));
    while (i != std::string::npos && i < contentType.size()) {
        ++i;  // past the ';'
        const std::size_t eq = contentType.find('=', i);
        if (eq == std::string::npos)
            return {};
        const std::string key = lower(trim(contentType.substr(i, eq - i)));
        std::size_t j = eq + 1;
        while (j < contentType.size() && (contentType[j] == ' ' || contentType[j] == '\t'))
            ++j;
        std::string value;
        if (j < contentType.size() && contentType[j] == '"') {
            for (++j; j < contentType.size() && contentType[j] != '"'; ++j) {
                if (contentType[j] == '\\' && j + 1 < contentType.size())
                    ++j;
                value += contentType[j];
            }
            i = contentType.find(';', j);
        } else {
            i = contentType.find(';', j);
            value = trim(contentType.substr(j, i == std::string::npos ? std::string::npos : i - j));
        }
        if (key == name)
            return value;
    }
    return {};
}

MultipartParser::MultipartParser(const std::string& boundary, Handler handler, std::string source)
    : delimiter_("\r\n--" + boundary), handler_(std::move(handler)), source_(std::move(source)) {
    if (boundary.empty() || boundary.size() > 70)
        fail("a multipart boundary of " + std::to_string(boundary.size()) +
             " characters (1 to 70)");
    buffer_ = "\r\n";  // so that a delimiter at the very start is found like any other
}

void MultipartParser::fail(const std::string& what) const {
    throw InputError(source_ + ": a multipart/related answer that is not well formed (" + what +
                     ")");
}

void MultipartParser::parseHeaders(const std::string& block) {
    PartHeaders headers;
    std::string last;
    std::size_t start = 0;
    while (start < block.size()) {
        std::size_t end = block.find("\r\n", start);
        if (end == std::string::npos)
            end = block.size();
        const std::string line = block.substr(start, end - start);
        start = end + 2;
        if (!line.empty() && (line[0] == ' ' || line[0] == '\t')) {  // a folded line
            if (last.empty())
                fail("a part's headers begin with a continuation line");
            headers[last] += " " + trim(line);
            continue;
        }
        const auto colon = line.find(':');
        if (colon == std::string::npos || colon == 0)
            fail("a part's header line \"" + remoteText(line, 60) + "\" has no name");
        last = lower(trim(line.substr(0, colon)));
        headers[last] = trim(line.substr(colon + 1));
    }
    partLength_ = -1;
    if (const auto it = headers.find("content-length"); it != headers.end()) {
        const std::string& v = it->second;
        if (v.empty() || v.size() > 15 || v.find_first_not_of("0123456789") != std::string::npos)
            fail("a part's Content-Length \"" + remoteText(v, 40) + "\" is not a number");
        partLength_ = std::strtoll(v.c_str(), nullptr, 10);
    }
    ++parts_;
    partBytes_ = 0;
    if (handler_.begin)
        handler_.begin(headers);
}

void MultipartParser::feed(const char* bytes, std::size_t n) {
    buffer_.append(bytes, n);
    for (;;) {
        switch (state_) {
            case State::Preamble: {
                const auto at = buffer_.find(delimiter_);
                if (at == std::string::npos) {  // keep what could be a delimiter's start
                    if (buffer_.size() >= delimiter_.size()) {
                        outside_ += buffer_.size() - (delimiter_.size() - 1);
                        buffer_.erase(0, buffer_.size() - (delimiter_.size() - 1));
                    }
                    if (outside_ > kMaxOutside)
                        fail("no boundary within its first MB");
                    return;
                }
                buffer_.erase(0, at + delimiter_.size());
                state_ = State::AfterDelimiter;
                break;
            }
            case State::AfterDelimiter: {
                if (buffer_.size() < 2)
                    return;
                if (buffer_.compare(0, 2, "--") == 0) {  // the close delimiter
                    state_ = State::Epilogue;
                    outside_ = buffer_.size() - 2;
                    buffer_.clear();
                    if (outside_ > kMaxOutside)
                        fail("more than a MB after its closing boundary");
                    return;
                }
                // Transport padding (spaces, tabs), then the line's end.
                const auto text = buffer_.find_first_not_of(" \t");
                if (text == std::string::npos)
                    return;
                if (buffer_[text] != '\r' ||
                    (text + 1 < buffer_.size() && buffer_[text + 1] != '\n'))
                    fail("a boundary followed by other text");
                if (text + 1 >= buffer_.size())
                    return;
                buffer_.erase(0, text + 2);
                state_ = State::Headers;
                break;
            }
            case State::Headers: {
                std::size_t end = 0;
                if (buffer_.compare(0, 2, "\r\n") == 0) {
                    end = 0;  // a part without headers
                } else {
                    end = buffer_.find("\r\n\r\n");
                    if (end == std::string::npos) {
                        if (buffer_.size() > kMaxHeaders)
                            fail("a part's headers longer than 64 KB");
                        return;
                    }
                }
                const std::string block = buffer_.substr(0, end);
                buffer_.erase(0, end + (end == 0 ? 2 : 4));
                state_ = State::Body;
                parseHeaders(block);
                break;
            }
            case State::Body: {
                const auto at = buffer_.find(delimiter_);
                const std::size_t give = at != std::string::npos ? at
                                         : buffer_.size() >= delimiter_.size()
                                             ? buffer_.size() - (delimiter_.size() - 1)
                                             : 0;
                if (give > 0) {
                    partBytes_ += give;
                    if (partLength_ >= 0 && partBytes_ > std::size_t(partLength_))
                        fail("part " + std::to_string(parts_) + " longer than its Content-Length " +
                             std::to_string(partLength_));
                    if (handler_.data)
                        handler_.data(buffer_.data(), give);
                    buffer_.erase(0, give);
                }
                if (at == std::string::npos)
                    return;
                if (partLength_ >= 0 && partBytes_ != std::size_t(partLength_))
                    fail("part " + std::to_string(parts_) + " of " + std::to_string(partBytes_) +
                         " bytes, its Content-Length " + std::to_string(partLength_));
                buffer_.erase(0, delimiter_.size());
                state_ = State::AfterDelimiter;
                if (handler_.end)
                    handler_.end();
                break;
            }
            case State::Epilogue:
                outside_ += buffer_.size();
                buffer_.clear();
                if (outside_ > kMaxOutside)
                    fail("more than a MB after its closing boundary");
                return;
        }
    }
}

void MultipartParser::finish() const {
    if (state_ == State::Epilogue)
        return;
    if (state_ == State::Preamble && parts_ == 0)
        fail("no part: the boundary never came");
    fail("it ended part-way, in part " + std::to_string(parts_ + (state_ == State::Body ? 0 : 1)) +
         ", before the closing boundary");
}

}  // namespace clearview::io::net
