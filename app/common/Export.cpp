#include "app/common/Export.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "io/SecondaryCapture.h"
#include "io/data/Error.h"
#include "render/ScreenScale.h"

namespace cv::app {

int exportTilePx(int width, int height) {
    return std::max(kMinExportTilePx, ((std::max(width, height) + 3) / 4 + 1) & ~1);
}

std::vector<ExportTile> exportTiles(int width, int height, int tilePx) {
    tilePx = std::max(2, (tilePx > 0 ? tilePx : exportTilePx(width, height)) & ~1);
    // Even, so that every rendered region starts on an even column and GL row.
    const int margin = (render::screenReachPx(height) + 3) & ~1;
    std::vector<ExportTile> tiles;
    for (int y = 0; y < height; y += tilePx)
        for (int x = 0; x < width; x += tilePx) {
            const int x1 = std::min(width, x + tilePx), y1 = std::min(height, y + tilePx);
            const int rx = std::max(0, x - margin);
            const int rx1 = std::min(width, x1 + margin);
            const int ry = std::max(0, y - margin);
            int ry1 = std::min(height, y1 + margin);
            if ((height - ry1) % 2 != 0)
                ++ry1;  // the GL row of the region's bottom edge even (a 2x2 quad's first)
            tiles.push_back({{rx, ry, rx1 - rx, ry1 - ry}, {x, y, x1 - x, y1 - y}});
        }
    return tiles;
}

render::RgbaImage renderTiled(render::Renderer& renderer, int width, int height,
                              const io::Progress& progress, int tilePx) {
    const std::vector<ExportTile> tiles = exportTiles(width, height, tilePx);
    render::RgbaImage image;
    image.width = width;
    image.height = height;
    image.pixels.resize(std::size_t(width) * std::size_t(height) * 4);
    for (std::size_t i = 0; i < tiles.size(); ++i) {
        if (progress && !progress(double(i) / double(tiles.size())))
            throw Cancelled();
        renderer.setViewport(width, height);
        const auto [rx, ry, rw, rh] = tiles[i].rendered;
        const auto [kx, ky, kw, kh] = tiles[i].kept;
        const render::RgbaImage part = renderer.renderRegion(rx, ry, rw, rh);
        for (int y = 0; y < kh; ++y)
            std::memcpy(image.at(kx, ky + y), part.at(kx - rx, ky - ry + y), std::size_t(kw) * 4);
    }
    if (progress && !progress(1.0))
        throw Cancelled();
    return image;
}

std::vector<uint8_t> flattenOverBackground(const render::RgbaImage& image,
                                           const std::array<float, 3>& background) {
    std::vector<uint8_t> rgb;
    rgb.reserve(std::size_t(image.width) * std::size_t(image.height) * 3);
    for (std::size_t i = 0; i < image.pixels.size(); i += 4) {
        const double a = image.pixels[i + 3] / 255.0;
        for (int c = 0; c < 3; ++c)
            rgb.push_back(uint8_t(
                std::lround(image.pixels[i + c] * a + background[std::size_t(c)] * 255 * (1 - a))));
    }
    return rgb;
}

std::string exportSecondaryCapture(const std::string& path, const render::RgbaImage& image,
                                   const Study& study, const std::array<float, 3>& background,
                                   bool overwrite) {
    if (study.volume.study.files.empty())
        throw InputError(
            "a Secondary Capture is filed into the source study: open a DICOM series to export "
            "one");
    const io::CaptureImage capture{image.width, image.height,
                                   flattenOverBackground(image, background)};
    return io::writeSecondaryCapture(path, capture, study.volume.study.files.front(), "ClearView",
                                     overwrite);
}

}  // namespace cv::app
