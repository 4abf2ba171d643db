#include "io/ImageHeaders.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace clearview::io {

std::string orientationUnknown(const std::string& path, const std::string& why) {
    return "orientation unknown: assumed the file's axes run to the patient's left, posterior and "
           "superior (LPS); orientation letters are not drawn (" +
           path + ": " + why + ")";
}

// The printable start of a value from a header, for messages.
std::string shownValue(const std::string& s) {
    std::string out;
    for (char c : s.substr(0, 60))
        out += (c >= 32 && c < 127) ? c : '?';
    return s.size() > 60 ? out + "..." : out;
}

// Whitespace-separated numbers; NaN for a token that is not one.
std::vector<double> numbersIn(const std::string& s) {
    std::vector<double> out;
    std::istringstream in(s);
    std::string tok;
    while (in >> tok && out.size() < 1000) {
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        out.push_back(end != tok.c_str() && *end == '\0' ? v : std::nan(""));
    }
    return out;
}

}  // namespace clearview::io
