#include "support/RunCli.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/Process.h"
#include "support/ImageCompare.h"

namespace clearview::test {

namespace fs = std::filesystem;

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) {
        if (c == '\'')
            q.append("'\\''");
        else
            q.push_back(c);
    }
    q.push_back('\'');
    return q;
}

CliResult runCli(const std::vector<std::string>& args, const std::vector<std::string>& environment,
                 const CliLimits& limits) {
    static int n = 0;
    const fs::path dir = fs::path(outputDir()) / "cli";
    fs::create_directories(dir);
    const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(n++);
    const fs::path out = dir / ("out-" + tag), err = dir / ("err-" + tag);
    std::vector<std::string> argv{CLEARVIEW_RENDER_EXE};
    argv.insert(argv.end(), args.begin(), args.end());
    ProcessOptions options;
    options.out = ChildStream::file(out.string());
    options.err = ChildStream::file(err.string());
    options.environment = environment;
    options.addressSpaceBytes = limits.addressSpaceBytes;
    options.fileSizeBytes = limits.fileSizeBytes;
    std::optional<std::chrono::milliseconds> timeLimit;
    if (limits.seconds > 0)
        timeLimit = std::chrono::milliseconds(std::int64_t(limits.seconds * 1000));
    const auto start = std::chrono::steady_clock::now();
    const ChildEnd end = runProcess(argv, options, timeLimit);
    CliResult r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.status = end.status();
    auto slurp = [](const fs::path& p) {
        std::ifstream f(p);
        return std::string{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
    };
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
}

}  // namespace clearview::test
