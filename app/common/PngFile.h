// PNG files of rendered images (libpng): the renderer returns pixels (render/PngImage.h,
// RgbaImage) and writes no file; the application reads and writes them here.
#pragma once

#include <string>

#include "render/PngImage.h"

namespace clearview::app {

// Throws clearview::InputError naming the file when it is missing or not a PNG.
render::RgbaImage readPng(const std::string& path);

// Writes atomically: a temporary file in the target folder, then a rename, so a failure never
// leaves a partial file. Throws clearview::OutputError.
void writePng(const std::string& path, const render::RgbaImage& image);

}  // namespace clearview::app
