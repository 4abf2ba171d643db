// Writing output files so that a failure never leaves a partial file behind: the bytes go to a
// temporary file in the target folder, which is then renamed over the target.
#pragma once

#include <string>
#include <string_view>

namespace cv {

// Throws cv::OutputError naming the file. With overwrite false an existing target is refused.
void writeFileAtomic(const std::string& path, std::string_view bytes, bool overwrite = true);

}  // namespace cv
