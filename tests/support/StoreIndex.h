// What the study store tests read back from a store (tests/archive): SQLite's own verdict on its
// index; and whole files written, read and garbled as bytes when a test damages one.
#pragma once

#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

namespace clearview::test {

// PRAGMA integrity_check of DIR/index.sqlite: "ok", or what SQLite finds wrong.
inline std::string indexIntegrity(const std::filesystem::path& store) {
    sqlite3* db = nullptr;
    std::string verdict;
    if (sqlite3_open_v2((store / "index.sqlite").c_str(), &db, SQLITE_OPEN_READONLY, nullptr) ==
        SQLITE_OK) {
        sqlite3_stmt* s = nullptr;
        if (sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &s, nullptr) == SQLITE_OK)
            while (sqlite3_step(s) == SQLITE_ROW)
                verdict += reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
        else
            verdict = sqlite3_errmsg(db);
        sqlite3_finalize(s);
    }
    sqlite3_close(db);
    return verdict;
}

inline void writeBytes(const std::filesystem::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
}

// Random bytes in place of the file's, as many.
inline void garbleFile(const std::filesystem::path& file) {
    std::string bytes(std::filesystem::file_size(file), '\0');
    std::mt19937 random(7);
    for (char& c : bytes)
        c = char(random());
    writeBytes(file, bytes);
}

// The file moved to `copy` (outside the store) and a symbolic link to it left in its place.
inline void replaceByLink(const std::filesystem::path& file, const std::filesystem::path& copy) {
    std::filesystem::copy_file(file, copy);
    std::filesystem::remove(file);
    std::filesystem::create_symlink(copy, file);
}

inline std::string readBytes(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace clearview::test
