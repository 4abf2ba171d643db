// Base64 (RFC 4648), as VTK XML files carry their data.
#pragma once

#include <cstddef>
#include <string>

namespace clearview::io {

// Standard base64 (whitespace skipped; '=' padding may end any group of four, as VTK writes a
// header and its data as two encodings). Throws InputError naming `path` for other characters.
std::string decodeBase64(const char* text, std::size_t n, const std::string& path);

}  // namespace clearview::io
