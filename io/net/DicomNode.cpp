#include "io/net/DicomNode.h"

#include <cstdlib>

#include "core/Error.h"

namespace clearview::io::net {

void checkAeTitle(const std::string& aet, const std::string& option) {
    bool printable = !aet.empty() && aet.size() <= 16;
    bool onlySpaces = true;
    for (char c : aet) {
        printable &= c >= 0x20 && c < 0x7f && c != '\\';
        onlySpaces &= c == ' ';
    }
    if (!printable || onlySpaces)
        throw UsageError(option + ": \"" + aet +
                         "\" is no AE title (1 to 16 characters, no backslash)");
}

DicomNode parseDicomNode(const std::string& text, const std::string& option) {
    const std::string form =
        option + ": expected AET@HOST:PORT (e.g. ORTHANC@127.0.0.1:4242), got \"" + text + "\"";
    const auto at = text.find('@');
    const auto colon = text.rfind(':');
    if (at == std::string::npos || colon == std::string::npos || colon < at || at == 0 ||
        colon == at + 1 || colon + 1 == text.size())
        throw UsageError(form);
    DicomNode node;
    node.aet = text.substr(0, at);
    node.host = text.substr(at + 1, colon - at - 1);
    const std::string port = text.substr(colon + 1);
    char* end = nullptr;
    const long p = std::strtol(port.c_str(), &end, 10);
    if (*end != '\0' || p < 1 || p > 65535)
        throw UsageError(option + ": port \"" + port + "\" is not a number from 1 to 65535");
    node.port = int(p);
    checkAeTitle(node.aet, option);
    return node;
}

}  // namespace clearview::io::net
