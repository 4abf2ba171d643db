#include "app/common/Export.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "app/common/CaptureSeries.h"
#include "core/Error.h"
#include "io/SecondaryCapture.h"
#include "render/ScreenScale.h"

namespace clearview::app {

int exportTilePx(int width, int height) {
    return std::max(kMinExportTilePx, ((std::max(width, height) + 3) / 4 + 1) & ~1);
}

namespace {

// The rendered span along one axis of `size` pixels, `span` long, about [at - margin, end + margin)
// and shifted inward where that leaves the image. `span` is such that `size - span` is even: a
// region flush with the far edge then starts on an even pixel too.
int spanLength(int size, int tilePx, int margin) {
    int span = std::min(size, tilePx + 2 * margin);
    if ((size - span) % 2 != 0)
        ++span;
    return std::min(size, span);
}

}  // namespace

std::vector<ExportTile> exportTiles(int width, int height, int tilePx) {
    tilePx = std::max(2, (tilePx > 0 ? tilePx : exportTilePx(width, height)) & ~1);
    // Even, so that every rendered region starts on an even column and GL row.
    const int margin = (render::screenReachPx(height) + 3) & ~1;
    // Every region the same size: the renderer keeps its layer images from tile to tile instead
    // of making new ones for each (a fresh 100 MB costs about 0.2 s on llvmpipe).
    const int rw = spanLength(width, tilePx, margin), rh = spanLength(height, tilePx, margin);
    std::vector<ExportTile> tiles;
    for (int y = 0; y < height; y += tilePx)
        for (int x = 0; x < width; x += tilePx) {
            const int x1 = std::min(width, x + tilePx), y1 = std::min(height, y + tilePx);
            const int rx = std::clamp(x - margin, 0, width - rw);
            const int ry = std::clamp(y - margin, 0, height - rh);
            tiles.push_back({{rx, ry, rw, rh}, {x, y, x1 - x, y1 - y}});
        }
    return tiles;
}

render::RgbaImage renderTiled(render::Renderer& renderer, int width, int height,
                              const Progress& progress, int tilePx) {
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

std::string captureSeriesDescription(const render::ViewSettings& view) {
    const bool turned =
        std::abs(view.camera.azimuthDeg) > 0.05 || std::abs(view.camera.elevationDeg) > 0.05;
    return std::string("ClearView 3D ") + render::toString(view.camera.view) +
           (turned ? " turned" : "") + " - research, not for diagnosis";
}

namespace {

// The image over `background` filed into the study as its own series (described by d, whose
// series number is set here).
std::string fileCapture(const std::string& path, const render::RgbaImage& image,
                        const std::array<float, 3>& background, const Study& study,
                        io::CaptureDescription d, bool patientDataBurnt, bool overwrite) {
    if (study.volume.study.files.empty())
        throw InputError(
            "a Secondary Capture is filed into the source study: open a DICOM series to export "
            "one");
    const io::CaptureImage capture{image.width, image.height,
                                   flattenOverBackground(image, background)};
    d.burnedInAnnotation = patientDataBurnt && (!study.volume.study.patientName.empty() ||
                                                !study.volume.study.patientId.empty());
    d.seriesNumber = nextCaptureSeriesNumber(study.volume.study.studyUid);
    return io::writeSecondaryCapture(path, capture, study.volume.study.files.front(), d, overwrite);
}

}  // namespace

std::string exportSecondaryCapture(const std::string& path, const render::RgbaImage& image,
                                   const Study& study, const render::ViewSettings& view,
                                   const AnnotationOptions& annotations, bool overwrite) {
    io::CaptureDescription d;
    d.seriesDescription = captureSeriesDescription(view);
    std::string derivation =
        "ClearView focus+context rendering of series " + study.volume.study.seriesUid;
    for (const std::string& line : reconstructionLines(view, study.volume))
        derivation += "; " + line;
    d.derivationDescription = derivation;
    return fileCapture(path, image, view.background, study, d, annotations.patientId, overwrite);
}

std::string exportSliceCapture(const std::string& path, const render::RgbaImage& image,
                               const Study& study, const std::string& view,
                               const std::string& slice, bool patientDataBurnt, bool overwrite) {
    io::CaptureDescription d;
    d.seriesDescription = "ClearView " + view + " - research, not for diagnosis";
    std::string derivation =
        "ClearView slice (" + slice + ") of series " + study.volume.study.seriesUid;
    // The volume's own reconstructions; a slice has no crop, clip or hotspot of the 3D view.
    render::ViewSettings plain;
    plain.layers.clear();
    plain.hasFocusPoint = false;
    for (const std::string& line : reconstructionLines(plain, study.volume))
        derivation += "; " + line;
    d.derivationDescription = derivation;
    return fileCapture(path, image, {0, 0, 0}, study, d, patientDataBurnt, overwrite);
}

}  // namespace clearview::app
