// 8-bit RGBA images and PNG files (libpng). Rows top to bottom, pixels RGBA, straight alpha.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cv::render {

struct RgbaImage {
    int width = 0, height = 0;
    std::vector<uint8_t> pixels;  // width * height * 4

    const uint8_t* at(int x, int y) const { return &pixels[(std::size_t(y) * width + x) * 4]; }
    uint8_t* at(int x, int y) { return &pixels[(std::size_t(y) * width + x) * 4]; }
};

// Throws cv::InputError naming the file when it is missing or not a PNG.
RgbaImage readPng(const std::string& path);
RgbaImage decodePng(const unsigned char* data, std::size_t size, const std::string& what);

// Writes atomically: a temporary file in the target folder, then a rename, so a failure never
// leaves a partial file. Throws cv::OutputError.
void writePng(const std::string& path, const RgbaImage& image);

}  // namespace cv::render
