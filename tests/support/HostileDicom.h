// Hostile DICOM series made at test time from the shared series by editing tags with DCMTK
// (docs/TESTING.md, Hostile inputs): orientations that are no pair of perpendicular unit vectors,
// slices off the line or without a position, all slices in one place, compressed slices whose
// Rows and Columns lie. Each comes with the words its refusal must hold. The window's test
// (tests/app/GuiTest.cpp) opens them through the window's own folder path.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

class DcmDataset;

namespace clearview::test::dicom {

// A writable copy in `to` of a shared series (its DICOMDIR and licence files left out), or of its
// first `count` files (sorted by name).
std::filesystem::path copyOfSeries(const std::filesystem::path& to,
                                   const std::string& shared = "ct/philips-phantom-5mm",
                                   std::size_t count = 0);
// The regular files of a folder, sorted by name.
std::vector<std::filesystem::path> slicesOf(const std::filesystem::path& folder);
// Loads a file wholly, lets `change` edit it and saves it in its own transfer syntax (in place,
// or to `to`). Throws std::runtime_error when DCMTK cannot load or save it.
void modify(const std::filesystem::path& file, const std::function<void(DcmDataset&)>& change,
            const std::filesystem::path& to = {});
void modifyAll(const std::filesystem::path& folder, const std::function<void(DcmDataset&)>& change);

struct HostileSeries {
    std::filesystem::path folder;
    std::vector<std::string> words;  // each must appear in the refusal
};

// The series above, each in its own folder under dir.
std::vector<HostileSeries> hostileSeries(const std::filesystem::path& dir);

}  // namespace clearview::test::dicom
