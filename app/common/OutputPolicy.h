// Where outputs may go: never into a folder the study was read from, never over an existing file
// unless the user said so. Checked before any work is done.
#pragma once

#include <string>
#include <vector>

namespace cv::app {

// Throws cv::OutputError naming the file and the reason.
void checkOutputPath(const std::string& path, const std::vector<std::string>& inputFolders,
                     bool overwrite);

}  // namespace cv::app
