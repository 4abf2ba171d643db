// Runs clearview-render as a user runs it (a child process through the shell) and collects its
// exit status, stdout, stderr and wall time. Shared by the CLI, bad-input and GL-failure tests.
#pragma once

#include <string>
#include <vector>

namespace clearview::test {

struct CliResult {
    int status = -1;  // the exit status, or 128 + the signal that ended it
    std::string out, err;
    double seconds = 0;
};

std::string shellQuote(const std::string& s);

// `environment` entries ("NAME=value") are set for this run only; `shellPrefix` runs before it in
// the same shell (e.g. "ulimit -v 3000000;").
CliResult runCli(const std::vector<std::string>& args,
                 const std::vector<std::string>& environment = {},
                 const std::string& shellPrefix = "");

}  // namespace clearview::test
