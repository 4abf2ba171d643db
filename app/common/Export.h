// Exports of a rendered frame into the patient's record: a DICOM Secondary Capture in the study
// the frame was made from. Shared by the window and the CLI.
#pragma once

#include <array>
#include <string>

#include "app/common/PngFile.h"
#include "app/common/Study.h"

namespace cv::app {

// The image (straight alpha) over `background` as RGB, filed into the study's DICOM study.
// Throws InputError when the study was not read from DICOM, OutputError when writing fails.
// Returns a notice for the user, empty when none (io::writeSecondaryCapture: a new study UID).
std::string exportSecondaryCapture(const std::string& path, const render::RgbaImage& image,
                                   const Study& study, const std::array<float, 3>& background,
                                   bool overwrite);

}  // namespace cv::app
