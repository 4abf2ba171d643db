#include "io/net/Archive.h"

#include <algorithm>
#include <cstdint>

#include "core/Error.h"

namespace clearview::io::net {

namespace {

bool allDigits(const std::string& s) {
    return !s.empty() &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// The next code point of UTF-8 `s` at `i` (advanced past it); -1 for a byte that does not begin
// a well-formed sequence (overlong forms, surrogates and values past U+10FFFF included).
long nextCodePoint(const std::string& s, std::size_t& i) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char b = byte(i);
    int extra = 0;
    long cp = 0, least = 0;
    if (b < 0x80) {
        ++i;
        return b;
    } else if ((b & 0xe0) == 0xc0) {
        extra = 1, cp = b & 0x1f, least = 0x80;
    } else if ((b & 0xf0) == 0xe0) {
        extra = 2, cp = b & 0x0f, least = 0x800;
    } else if ((b & 0xf8) == 0xf0) {
        extra = 3, cp = b & 0x07, least = 0x10000;
    } else {
        ++i;
        return -1;
    }
    if (i + std::size_t(extra) >= s.size()) {
        ++i;
        return -1;
    }
    for (int k = 1; k <= extra; ++k) {
        if ((byte(i + std::size_t(k)) & 0xc0) != 0x80) {
            ++i;
            return -1;
        }
        cp = (cp << 6) | (byte(i + std::size_t(k)) & 0x3f);
    }
    if (cp < least || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) {
        ++i;
        return -1;
    }
    i += std::size_t(extra) + 1;
    return cp;
}

void appendUtf8(std::string& out, long cp) {
    if (cp < 0x80) {
        out += char(cp);
    } else if (cp < 0x800) {
        out += char(0xc0 | (cp >> 6));
        out += char(0x80 | (cp & 0x3f));
    } else if (cp < 0x10000) {
        out += char(0xe0 | (cp >> 12));
        out += char(0x80 | ((cp >> 6) & 0x3f));
        out += char(0x80 | (cp & 0x3f));
    } else {
        out += char(0xf0 | (cp >> 18));
        out += char(0x80 | ((cp >> 12) & 0x3f));
        out += char(0x80 | ((cp >> 6) & 0x3f));
        out += char(0x80 | (cp & 0x3f));
    }
}

// Text cleaned as remoteText says, stopping once `maxBytes` are reached; `cut` says whether
// anything was left. A message (`message`) also has its runs of blanks made one.
std::string clean(const std::string& text, std::size_t maxBytes, bool message, bool& cut) {
    std::string out;
    cut = false;
    std::size_t i = 0;
    while (i < text.size()) {
        long cp = nextCodePoint(text, i);
        if (cp < 0) {
            cp = 0xfffd;
        } else if (cp == '\t' || cp == '\n' || cp == '\r' || cp == 0x0b || cp == 0x0c) {
            cp = ' ';
        } else if (cp < 0x20 || cp == 0x7f || (cp >= 0x80 && cp < 0xa0) ||
                   (cp >= 0x202a && cp <= 0x202e) || (cp >= 0x2066 && cp <= 0x2069)) {
            continue;  // a terminal's or a layout's control, not text
        }
        if (message && cp == ' ' && (out.empty() || out.back() == ' '))
            continue;
        if (out.size() + 4 > maxBytes) {
            cut = true;
            break;
        }
        appendUtf8(out, cp);
    }
    while (message && !out.empty() && out.back() == ' ')
        out.pop_back();
    return out;
}

}  // namespace

std::string remoteText(const std::string& text, std::size_t maxBytes) {
    bool cut = false;
    std::string out = clean(text, std::max<std::size_t>(maxBytes, 8), true, cut);
    if (cut)
        out += "... (" + std::to_string(text.size()) + " bytes in all)";
    return out;
}

std::string remoteValue(const std::string& text) {
    bool cut = false;
    return clean(text, SIZE_MAX, false, cut);
}

const std::vector<std::string>& findKeyNames() {
    static const std::vector<std::string> names = {"PatientID",         "PatientName",
                                                   "StudyDate",         "AccessionNumber",
                                                   "ModalitiesInStudy", "StudyInstanceUID"};
    return names;
}

void checkFindKey(const std::string& key, const std::string& value) {
    const auto& keys = findKeyNames();
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
        std::string names;
        for (const std::string& k : keys)
            names += (names.empty() ? "" : ", ") + k;
        throw UsageError("--find: unknown key \"" + key + "\" (the keys: " + names + ")");
    }
    if (value.empty() || value.size() > 64 || value.find('\\') != std::string::npos)
        throw UsageError("--find " + key + "=: a value of 1 to 64 characters without backslash");
    if (key == "StudyDate") {
        const auto dash = value.find('-');
        const bool ok = dash == std::string::npos
                            ? value.size() == 8 && allDigits(value)
                            : dash == 8 && value.size() == 17 && allDigits(value.substr(0, 8)) &&
                                  allDigits(value.substr(9));
        if (!ok)
            throw UsageError("--find StudyDate=" + value +
                             ": expected YYYYMMDD or YYYYMMDD-YYYYMMDD");
    }
}

}  // namespace clearview::io::net
