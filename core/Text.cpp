#include "core/Text.h"

#include <charconv>
#include <cmath>

namespace clearview {
namespace {

template <typename... Format>
std::string toChars(double v, Format... format) {
    char buffer[64];
    const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, v, format...);
    return error == std::errc() ? std::string(buffer, end) : std::string("?");
}

}  // namespace

std::string formatNumber(double v, int significant) {
    if (v == 0)
        return "0";
    if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15)
        return std::to_string(static_cast<long long>(v));
    return toChars(v, std::chars_format::general, significant);
}

std::string formatFixed(double v, int decimals) {
    return toChars(v, std::chars_format::fixed, decimals);
}

std::string formatExact(double v) {
    return v == 0 ? std::string("0") : toChars(v);
}

std::string trim(std::string_view s, std::string_view strip) {
    const auto first = s.find_first_not_of(strip);
    if (first == std::string_view::npos)
        return {};
    const auto last = s.find_last_not_of(strip);
    return std::string(s.substr(first, last - first + 1));
}

std::string lower(std::string s) {
    for (char& c : s)
        if (c >= 'A' && c <= 'Z')
            c = char(c - 'A' + 'a');
    return s;
}

}  // namespace clearview
