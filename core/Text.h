// Text helpers every layer shares: numbers written the same way in every message, file and
// header, independent of the user's locale (std::to_chars: a German desktop still writes "0.5",
// never "0,5", into a session or a DICOM header), and the trims and case folds of header parsing.
#pragma once

#include <string>
#include <string_view>

namespace clearview {

// `v` with at most `significant` significant digits, as C's "%g" would write it, except that a
// whole number below 1e15 is written whole ("512", "1234567", never "1.23457e+06") and -0 as 0.
std::string formatNumber(double v, int significant = 6);

// `v` with exactly `decimals` digits after the point ("12.50").
std::string formatFixed(double v, int decimals);

// The shortest text that reads back as exactly `v` (for files we read again: sessions, sidecars).
std::string formatExact(double v);

// Blank characters: what trim() removes by default.
inline constexpr std::string_view kBlanks = " \t\r\n\f\v";

// `s` without leading and trailing characters of `strip`.
std::string trim(std::string_view s, std::string_view strip = kBlanks);

// `s` with ASCII letters in lower case (protocol names, header keys; not for patient text).
std::string lower(std::string s);

}  // namespace clearview
