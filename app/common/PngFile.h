// PNG files of rendered images (libpng): the renderer returns pixels (render/PngImage.h,
// RgbaImage) and writes no file; the application reads and writes them here.
#pragma once

#include <string>

#include "render/PngImage.h"

namespace cv::app {

// Throws cv::InputError naming the file when it is missing or not a PNG.
render::RgbaImage readPng(const std::string& path);

// Writes atomically: a temporary file in the target folder, then a rename, so a failure never
// leaves a partial file. Throws cv::OutputError.
void writePng(const std::string& path, const render::RgbaImage& image);

}  // namespace cv::app
