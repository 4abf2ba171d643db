// Runs clearview-render as a user runs it (a child process, core/Process.h) and collects its
// exit status, stdout, stderr and wall time. Shared by the CLI, bad-input and GL-failure tests.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace clearview::test {

struct CliResult {
    int status = -1;  // the exit status, or 128 + the signal that ended it
    std::string out, err;
    double seconds = 0;
};

// What a run is held to; nothing by default.
struct CliLimits {
    std::optional<std::uint64_t> addressSpaceBytes = {};  // RLIMIT_AS
    std::optional<std::uint64_t> fileSizeBytes = {};      // RLIMIT_FSIZE
    // Wall-clock seconds, 0 for none: then SIGTERM, and SIGKILL 10 s later (so that a hang is a
    // failure, not a stuck test).
    double seconds = 0;
};

std::string shellQuote(const std::string& s);

// `environment` entries ("NAME=value") are set for this run only; stdin is /dev/null.
CliResult runCli(const std::vector<std::string>& args,
                 const std::vector<std::string>& environment = {}, const CliLimits& limits = {});

}  // namespace clearview::test
