#include "support/ImageCompare.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace clearview::test {

namespace fs = std::filesystem;

ImageDiff compareImages(const render::RgbaImage& a, const render::RgbaImage& b, int tolerance) {
    ImageDiff d;
    d.width = a.width;
    d.height = a.height;
    if (a.width != b.width || a.height != b.height) {
        d.maxChannelDiff = 255;
        d.fractionOverTolerance = 1;
        return d;
    }
    std::size_t over = 0;
    for (std::size_t i = 0; i < a.pixels.size(); i += 4) {
        int m = 0;
        for (int c = 0; c < 4; ++c)
            m = std::max(m, std::abs(int(a.pixels[i + c]) - int(b.pixels[i + c])));
        d.maxChannelDiff = std::max(d.maxChannelDiff, m);
        if (m > tolerance)
            ++over;
    }
    d.fractionOverTolerance = double(over) / double(std::max<std::size_t>(1, a.pixels.size() / 4));
    return d;
}

namespace {

render::RgbaImage differenceImage(const render::RgbaImage& a, const render::RgbaImage& b,
                                  int tolerance) {
    render::RgbaImage diff = a;
    if (a.width != b.width || a.height != b.height)
        return diff;
    for (std::size_t i = 0; i < diff.pixels.size(); i += 4) {
        int m = 0;
        for (int c = 0; c < 3; ++c)
            m = std::max(m, std::abs(int(a.pixels[i + c]) - int(b.pixels[i + c])));
        const uint8_t v = uint8_t(std::min(255, m * 4));
        diff.pixels[i] = v;
        diff.pixels[i + 1] = m > tolerance ? 0 : v;
        diff.pixels[i + 2] = m > tolerance ? 0 : v;
        diff.pixels[i + 3] = 255;
    }
    return diff;
}

}  // namespace

void writeComparison(const std::string& name, const render::RgbaImage& a,
                     const render::RgbaImage& b) {
    const fs::path dir = outputDir();
    app::writePng((dir / (name + ".gl.png")).string(), a);
    app::writePng((dir / (name + ".reference.png")).string(), b);
    app::writePng((dir / (name + ".diff.png")).string(), differenceImage(a, b, 2));
}

std::string matchesBaseline(const render::RgbaImage& image, const std::string& name, int tolerance,
                            double allowedFraction) {
    const fs::path baseline = fs::path(CLEARVIEW_BASELINES) / (name + ".png");
    const fs::path candidate = fs::path(outputDir()) / (name + ".png");
    if (const char* u = std::getenv("CLEARVIEW_UPDATE_BASELINES"); u && std::string(u) == "1") {
        app::writePng(baseline.string(), image);
        return {};
    }
    if (!fs::exists(baseline)) {
        app::writePng(candidate.string(), image);
        return "no baseline " + baseline.string() + "; the candidate is " + candidate.string();
    }
    const render::RgbaImage expected = app::readPng(baseline.string());
    const ImageDiff d = compareImages(image, expected, tolerance);
    if (d.fractionOverTolerance <= allowedFraction)
        return {};
    app::writePng(candidate.string(), image);
    const render::RgbaImage diff = differenceImage(image, expected, tolerance);
    const fs::path diffPath = fs::path(outputDir()) / (name + ".diff.png");
    app::writePng(diffPath.string(), diff);
    std::ostringstream msg;
    msg << name << ": " << d.fractionOverTolerance * 100 << "% of pixels differ by more than "
        << tolerance << " (max " << d.maxChannelDiff << "), allowed " << allowedFraction * 100
        << "%; candidate " << candidate.string() << ", diff " << diffPath.string();
    return msg.str();
}

}  // namespace clearview::test
