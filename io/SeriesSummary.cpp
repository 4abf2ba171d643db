#include "io/SeriesSummary.h"

#include <charconv>
#include <string_view>
#include <system_error>

#include "core/Text.h"

namespace clearview::io {

std::optional<int> parseSeriesNumber(const std::string& text) {
    const std::string v = trim(text, " ");
    std::string_view digits = v;
    if (!digits.empty() && (digits.front() == '+' || digits.front() == '-'))
        digits.remove_prefix(1);
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string_view::npos)
        return std::nullopt;
    // std::from_chars takes a minus but no plus; the range check is its own (out_of_range).
    const char* first = v.front() == '+' ? v.data() + 1 : v.data();
    const char* last = v.data() + v.size();
    int n = 0;
    const auto [end, error] = std::from_chars(first, last, n);
    if (error != std::errc() || end != last)
        return std::nullopt;
    return n;
}

std::string seriesNumberText(const std::optional<int>& number) {
    return number ? std::to_string(*number) : std::string();
}

}  // namespace clearview::io
