// Image comparison for the image tests: per-channel tolerance, and on failure the candidate and a
// difference image are written next to the build's test output. A missing baseline fails and
// writes the candidate (copy it into tests/baselines/ once you have looked at it).
#pragma once

#include <string>

#include "app/common/PngFile.h"
#include "support/Paths.h"

namespace clearview::test {

struct ImageDiff {
    int width = 0, height = 0;
    int maxChannelDiff = 0;
    double fractionOverTolerance = 0;  // pixels with any channel differing by more than tolerance
};

ImageDiff compareImages(const render::RgbaImage& a, const render::RgbaImage& b, int tolerance);

// Compares `image` with tests/baselines/<name>.png. Returns an empty string on success, else a
// message saying what differs and where the candidate and diff images were written.
// CLEARVIEW_UPDATE_BASELINES=1 writes the candidate into tests/baselines/ instead.
std::string matchesBaseline(const render::RgbaImage& image, const std::string& name, int tolerance,
                            double allowedFraction);

// Writes <name>.gl.png, <name>.reference.png and <name>.diff.png into outputDir().
void writeComparison(const std::string& name, const render::RgbaImage& a,
                     const render::RgbaImage& b);

}  // namespace clearview::test
