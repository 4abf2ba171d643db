// 8-bit RGBA images, what the renderer returns (Renderer::renderImage). Rows top to bottom, pixels
// RGBA, straight alpha. The renderer decodes PNG data (its built-in LUTs, render/Luts.h) but
// reads and writes no PNG file: that is the application's (app/common/PngFile.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace clearview::render {

struct RgbaImage {
    int width = 0, height = 0;
    std::vector<uint8_t> pixels;  // width * height * 4

    const uint8_t* at(int x, int y) const { return &pixels[(std::size_t(y) * width + x) * 4]; }
    uint8_t* at(int x, int y) { return &pixels[(std::size_t(y) * width + x) * 4]; }
};

// PNG data in memory. Throws clearview::InputError naming `what` when it is not a readable PNG.
RgbaImage decodePng(const unsigned char* data, std::size_t size, const std::string& what);

}  // namespace clearview::render
