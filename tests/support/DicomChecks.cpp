#include "support/DicomChecks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "app/common/Study.h"
#include "support/Paths.h"

namespace clearview::test {

namespace fs = std::filesystem;

bool haveDciodvfy() {
    return std::system("command -v dciodvfy >/dev/null 2>&1") == 0;
}

DciodvfyReport dciodvfy(const std::string& file) {
    const std::string path = file + ".dciodvfy";
    const int status =
        std::system(("dciodvfy " + shellQuote(file) + " >" + shellQuote(path) + " 2>&1").c_str());
    (void)status;  // dciodvfy's status says nothing more than its Error lines
    std::ifstream in(path);
    DciodvfyReport r;
    r.text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    std::size_t start = 0;
    while (start < r.text.size()) {
        const std::size_t end = std::min(r.text.find('\n', start), r.text.size());
        const std::string line = r.text.substr(start, end - start);
        if (line.rfind("Error", 0) == 0)
            r.errors.push_back(line);
        start = end + 1;
    }
    return r;
}

std::vector<std::string> everySharedSeries(const fs::path& scratch) {
    std::vector<std::string> folders;
    for (const auto& e : fs::directory_iterator(sharedData("ct")))
        if (e.is_directory())
            folders.push_back(e.path().string());
    std::sort(folders.begin(), folders.end());
    folders.push_back(app::samplesFolder() + "/head");
    std::vector<fs::path> singles;
    for (const auto& e : fs::recursive_directory_iterator(sharedData("syntax")))
        if (e.is_regular_file() && e.path().extension() == ".dcm")
            singles.push_back(e.path());
    std::sort(singles.begin(), singles.end());
    for (const fs::path& file : singles) {
        const fs::path one = scratch / ("syntax-" + file.stem().string());
        fs::remove_all(one);
        fs::create_directories(one);
        fs::copy_file(file, one / file.filename());
        folders.push_back(one.string());
    }
    return folders;
}

int captureEverySharedSeries(
    const fs::path& scratch, const std::vector<std::string>& options,
    const std::function<void(const std::string&, const fs::path&, const CliResult&)>& check) {
    fs::create_directories(scratch);
    int captured = 0;
    for (const std::string& folder : everySharedSeries(scratch)) {
        const fs::path sc = scratch / ("sc-" + std::to_string(captured) + ".dcm");
        fs::remove(sc);
        std::vector<std::string> args = {"--dicom", folder};
        args.insert(args.end(), options.begin(), options.end());
        args.insert(args.end(), {"--dicom-sc", sc.string()});
        const CliResult r = runCli(args);
        if (r.status == 3 && fs::path(folder).filename().string().rfind("syntax-", 0) == 0)
            continue;
        if (r.status != 0) {
            ADD_FAILURE() << folder << ": exit " << r.status << ": " << r.err;
            continue;
        }
        const DciodvfyReport report = dciodvfy(sc.string());
        EXPECT_FALSE(report.text.empty()) << "dciodvfy said nothing about " << sc;
        for (const std::string& line : report.errors)
            ADD_FAILURE() << folder << ": " << line;
        check(folder, sc, r);
        ++captured;
    }
    return captured;
}

}  // namespace clearview::test
