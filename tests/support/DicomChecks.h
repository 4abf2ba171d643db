// Checks of the DICOM files the programs write, shared by the CLI, report, hostile-input and window
// tests: dicom3tools' dciodvfy (Debian's dicom3tools, installed by scripts/clearview.sh) on one
// file, and one Secondary Capture of every DICOM series the shared data holds.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "support/RunCli.h"

namespace clearview::test {

// Whether dciodvfy is on the PATH.
bool haveDciodvfy();

struct DciodvfyReport {
    std::string text;                 // all it printed (stdout and stderr)
    std::vector<std::string> errors;  // its lines that start with "Error"
};
// dciodvfy on `file`; the report is also kept beside it as FILE.dciodvfy.
DciodvfyReport dciodvfy(const std::string& file);

// Every DICOM series of the shared data and the bundled samples: each folder under ct/, the bundled
// head, and each single-file image under syntax/ copied into a folder of its own under `scratch`.
std::vector<std::string> everySharedSeries(const std::filesystem::path& scratch);

// A Secondary Capture of each of everySharedSeries(scratch), made by clearview-render with
// `options` (besides --dicom and --dicom-sc) into `scratch`, each run expected to succeed and each
// capture to pass dciodvfy without an error; `check` then sees the series folder, the capture and
// the run. A single-file syntax the reader refuses (exit 3, tests/data/SyntaxTest.cpp) is passed
// over. Returns how many captures were made.
int captureEverySharedSeries(
    const std::filesystem::path& scratch, const std::vector<std::string>& options,
    const std::function<void(const std::string& folder, const std::filesystem::path& capture,
                             const CliResult& run)>& check);

}  // namespace clearview::test
