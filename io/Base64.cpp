#include "io/Base64.h"

#include "core/Error.h"

namespace clearview::io {

std::string decodeBase64(const char* text, std::size_t n, const std::string& path) {
    auto value = [](char c) -> int {
        if (c >= 'A' && c <= 'Z')
            return c - 'A';
        if (c >= 'a' && c <= 'z')
            return c - 'a' + 26;
        if (c >= '0' && c <= '9')
            return c - '0' + 52;
        if (c == '+')
            return 62;
        if (c == '/')
            return 63;
        return -1;
    };
    std::string out;
    out.reserve(n / 4 * 3);
    int group[4];
    int filled = 0, pads = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const char c = text[i];
        if (c == ' ' || c == '\n' || c == '\r' || c == '\t')
            continue;
        if (c == '=') {
            if (filled < 2)
                throw InputError(path + ": the base64 data is damaged");
            group[filled++] = 0;
            ++pads;
        } else {
            const int v = value(c);
            if (v < 0 || pads > 0)
                throw InputError(path + ": the base64 data is damaged (character " +
                                 std::to_string(i) + ")");
            group[filled++] = v;
        }
        if (filled == 4) {
            const unsigned bits = unsigned(group[0]) << 18 | unsigned(group[1]) << 12 |
                                  unsigned(group[2]) << 6 | unsigned(group[3]);
            out += char((bits >> 16) & 0xff);
            if (pads < 2)
                out += char((bits >> 8) & 0xff);
            if (pads < 1)
                out += char(bits & 0xff);
            filled = 0;
            pads = 0;
        }
    }
    if (filled != 0)
        throw InputError(path + ": the base64 data is cut short");
    return out;
}

}  // namespace clearview::io
