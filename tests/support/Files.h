// Counting what a folder holds, for tests that check nothing was left behind (a store's
// "incoming" after a cancelled retrieve) or nothing was written (a user's DICOM folder).
#pragma once

#include <filesystem>
#include <system_error>

namespace clearview::test {

// Regular files anywhere under `dir`; 0 when it does not exist.
inline int filesUnder(const std::filesystem::path& dir) {
    int n = 0;
    std::error_code ec;
    for (const auto& f : std::filesystem::recursive_directory_iterator(dir, ec))
        n += f.is_regular_file() ? 1 : 0;
    return n;
}

}  // namespace clearview::test
