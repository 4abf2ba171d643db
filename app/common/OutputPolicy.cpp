#include "app/common/OutputPolicy.h"

#include <filesystem>

#include "io/data/Error.h"

namespace cv::app {

namespace fs = std::filesystem;

void checkOutputPath(const std::string& path, const std::vector<std::string>& inputFolders,
                     bool overwrite) {
    std::error_code ec;
    const fs::path target = fs::absolute(path, ec);
    const fs::path folder = target.parent_path();
    if (!fs::is_directory(folder, ec))
        throw OutputError(path + ": the folder " + folder.string() + " does not exist");
    if (fs::is_directory(target, ec)) throw OutputError(path + ": is a folder");
    if (!overwrite && fs::exists(target, ec))
        throw OutputError(path + ": the file exists already (use --force to replace it)");
    const fs::path canonicalFolder = fs::weakly_canonical(folder, ec);
    for (const std::string& in : inputFolders) {
        if (in.empty()) continue;
        const fs::path input = fs::weakly_canonical(fs::absolute(in, ec), ec);
        auto rel = canonicalFolder.lexically_relative(input);
        if (!rel.empty() && *rel.begin() != "..")
            throw OutputError(path + ": refusing to write into the input folder " + input.string());
    }
}

}  // namespace cv::app
