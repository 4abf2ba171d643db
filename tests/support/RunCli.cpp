#include "support/RunCli.h"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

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
                 const std::string& shellPrefix) {
    static int n = 0;
    const fs::path dir = fs::path(outputDir()) / "cli";
    fs::create_directories(dir);
    const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(n++);
    const fs::path out = dir / ("out-" + tag), err = dir / ("err-" + tag);
    std::string cmd = shellPrefix.empty() ? "" : shellPrefix + " ";
    if (!environment.empty()) {
        cmd.append("env");
        for (const auto& e : environment)
            cmd.append(" ").append(shellQuote(e));
        cmd.append(" ");
    }
    cmd.append(shellQuote(CLEARVIEW_RENDER_EXE));
    for (const auto& a : args)
        cmd.append(" ").append(shellQuote(a));
    cmd.append(" >")
        .append(shellQuote(out.string()))
        .append(" 2>")
        .append(shellQuote(err.string()));
    cmd.append(" </dev/null");
    const auto start = std::chrono::steady_clock::now();
    const int raw = std::system(cmd.c_str());
    CliResult r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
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
