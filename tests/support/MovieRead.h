// Reads a movie back for the tests (libavformat + libavcodec): its frame count and size, and its
// first and last frames as RGBA, to compare with stills rendered at those camera angles.
#pragma once

#include <string>

#include "render/PngImage.h"

namespace clearview::test {

struct MovieContents {
    int width = 0, height = 0;
    int frames = 0;     // decoded
    double fps = 0;     // the stream's average frame rate
    std::string codec;  // "h264"
    render::RgbaImage first, last;
};

// Throws std::runtime_error naming the file when it cannot be read as a movie.
MovieContents readMovie(const std::string& path);

}  // namespace clearview::test
