// Exports of a rendered frame: images at any size made tile by tile (the memory of one tile,
// progress and cancel between tiles), and the frame filed into the patient's record as a DICOM
// Secondary Capture in the study it was made from. Shared by the window and the CLI.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "app/common/Annotations.h"
#include "app/common/PngFile.h"
#include "app/common/Study.h"
#include "io/DicomSeries.h"
#include "render/Renderer.h"

namespace clearview::app {

// The inner side of an export tile, pixels (even): about four tiles across and at least
// kMinExportTilePx, so that the margins cost a larger image no more than a smaller one (about 7 %
// at 2000x1500, 5 % at 4000x3000). Each tile is rendered with a margin of
// render::screenReachPx(height) + 2 pixels that is then dropped, so the image equals the one
// rendered whole. All the rendered regions of an image are the same size (those at its edges
// shifted inward), so the renderer's layer images are made once for all the tiles.
constexpr int kMinExportTilePx = 512;
int exportTilePx(int width, int height);

// The tiles of a width x height image, each {x, y, w, h} (pixels, origin top-left) as rendered
// (with its margin, x and the GL row even: Renderer::renderRegion) and the part of it kept.
struct ExportTile {
    std::array<int, 4> rendered, kept;
};
// tilePx 0: exportTilePx(width, height).
std::vector<ExportTile> exportTiles(int width, int height, int tilePx = 0);

// The renderer's current settings at width x height pixels, tile by tile (sets its viewport).
// `progress` is called before each tile with the fraction done; returning false cancels
// (clearview::Cancelled is thrown). It may let the caller's event loop run: the viewport is set
// again before each tile. Throws GraphicsError.
render::RgbaImage renderTiled(render::Renderer& renderer, int width, int height,
                              const Progress& progress = {}, int tilePx = 0);

// The image (straight alpha) over `background` (0..1) as RGB, 3 bytes a pixel, top row first.
std::vector<uint8_t> flattenOverBackground(const render::RgbaImage& image,
                                           const std::array<float, 3>& background);

// The image (straight alpha) over the view's background as RGB, filed into the study's DICOM
// study as a series of its own (app/common/CaptureSeries.h), its Series Description naming the
// view, its Derivation Description every reconstruction (reconstructionLines, Annotations.h),
// Burned In Annotation YES where `annotations` drew patient data. Throws InputError when the study
// was not read from DICOM, OutputError when writing fails. Returns a notice for the user, empty
// when none (io::writeSecondaryCapture: a new study UID).
std::string exportSecondaryCapture(const std::string& path, const render::RgbaImage& image,
                                   const Study& study, const render::ViewSettings& view,
                                   const AnnotationOptions& annotations, bool overwrite);

// A slice view's image (clearview-render --slice, opaque) filed the same way, described as the
// slice it shows: `view` in the Series Description ("ClearView axial MIP 20 mm - research, not
// for diagnosis", within the 64 characters the tag holds), `slice` in full ("axial 58/112, MIP
// 20 mm (7 samples), W 400 L 40") in the Derivation Description with the volume's
// reconstructions.
std::string exportSliceCapture(const std::string& path, const render::RgbaImage& image,
                               const Study& study, const std::string& view,
                               const std::string& slice, bool patientDataBurnt, bool overwrite);

// "ClearView 3D anterior - research, not for diagnosis": a capture's Series Description.
std::string captureSeriesDescription(const render::ViewSettings& view);

}  // namespace clearview::app
