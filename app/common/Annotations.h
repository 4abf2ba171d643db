// Burnt-in annotations for exported images (PNG, DICOM Secondary Capture, movie frames): the
// patient directions at the image edges (A/P/L/R/S/I, from the study's direction cosines through
// the camera; none where the file gave no orientation), a scale bar in mm labelled with the depth
// it holds at (the hotspot's, else the volume centre's: the rendering is a perspective one), on
// request a header block (study date, series, modality, the cut faces' window/level, the layers,
// the hotspot) and only when asked the patient's name and ID. Drawn with DejaVu Sans through
// FreeType (app/common/TextFont.h), antialiased, sized to the image's height, white over a dark
// outline; the CLI links no Qt.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/LabelMap.h"
#include "core/Volume.h"
#include "render/Camera.h"
#include "render/PngImage.h"

namespace clearview::app {

// One row of the segment legend: the layer's colour, its name and the volume it holds.
struct LegendEntry {
    std::array<float, 3> color{1, 1, 1};
    std::string name;
    double volumeMl = 0;
};

struct AnnotationOptions {
    bool orientation = true;
    bool scaleBar = true;
    bool patientId = false;  // patient name and ID (patient data): only when asked
    bool header = false;     // the header block, beside the body or in a strip above the image
    // The segment legend (--annotate-legend): legendEntries() of the view, placed as the header.
    std::vector<LegendEntry> legend{};
    // Above 0: the header and legend go into a strip this many pixels high above the image,
    // whatever the picture (a movie's frames keep one size: orbitStripPx()).
    int stripPx = 0;

    bool any() const { return orientation || scaleBar || patientId || header || !legend.empty(); }
};

// A box of pixels, x0 and y0 inclusive, x1 and y1 exclusive.
struct PixelBox {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool empty() const { return x1 <= x0 || y1 <= y0; }
    bool overlaps(const PixelBox& o) const {
        return !empty() && !o.empty() && x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1;
    }
};

// The box of what the rendering drew: the pixels that differ from the view's background colour
// (by more than 2 of 255), or with a transparent background are not transparent. Empty where
// nothing was drawn. The body's projected bounds, the hotspot inside them.
PixelBox drawnBounds(const render::RgbaImage& image, const render::ViewSettings& view);

// Where burnAnnotations() puts the header and the legend on `image` (as rendered, before any
// annotation): beside the drawn bounds (left or right of them above the edge letters' middle, or
// above or below them clear of the top and bottom letters and the scale bar), wrapped to the room
// there; where no such room holds a block, in a strip of stripPx rows added above the image
// (docs/CLI.md, "Report images"). The boxes are in the final image's pixels; empty when not drawn.
struct ReportLayout {
    int stripPx = 0;
    PixelBox header, legend;
};
ReportLayout reportLayout(const render::RgbaImage& image, const render::ViewSettings& view,
                          const Volume& volume, const AnnotationOptions& options);

// The letters at the left, right, top and bottom edges of an image taken by `camera`: the LPS
// axis each screen direction mostly points along ("R" at the left of an anterior view).
std::array<std::string, 4> edgeLetters(const render::CameraFrame& camera);

// The scale bar's length: a round number of mm (1, 2, 5 x 10^n) near a fifth of the image width,
// for `mmPerPixel` at the chosen depth.
double scaleBarMm(double mmPerPixel, int imageWidth);

// "50 mm at the hotspot's depth" or "50 mm at the volume's centre": a perspective image has no
// single scale, so the label says where the bar's length is true.
std::string scaleBarLabel(double mm, bool atHotspot);

// Sizes for an image `height` pixels high, all in pixels: the em size of the edge letters and of
// the other text, and the margin to the image's edges. Proportional to the height (about 1/22
// and 1/50), never below a legible minimum (16 and 12 pixels).
struct AnnotationSizes {
    int letterPx = 0, textPx = 0, marginPx = 0;
};
AnnotationSizes annotationSizes(int height);

// The header block's lines, top to bottom: the patient's name and ID when options.patientId,
// and with options.header the study (modality, date and time, description), the series (number,
// description, slices), the view direction, the layers front to back, the hotspot (radius, shape,
// importance), the window/level of cut faces and reconstructionLines(). Lines the study has
// nothing for are left out.
std::vector<std::string> headerLines(const render::ViewSettings& view, const Volume& volume,
                                     const AnnotationOptions& options);

// What the picture shows that was assumed or reconstructed rather than read, one line each: the
// volume's reconstructions (tilt corrected, resampled, a stretch of no data or interpolated, the
// budget's reduction, table removal, an unknown orientation), values that are not HU, and the
// view's crop box, clip planes and cut at the hotspot. The header block ends with them, and a
// Secondary Capture's Derivation Description lists them.
std::vector<std::string> reconstructionLines(const render::ViewSettings& view,
                                             const Volume& volume);

// The legend's rows: each visible focus segment layer with its colour, its name and its volume in
// mL on the label map's own grid.
std::vector<LegendEntry> legendEntries(const render::ViewSettings& view, const LabelMap& labels);

// The strip an orbit movie's frames carry for the header and legend (0 without them): the
// highest any frame's needs, in even rows (H.264 4:2:0), so that every frame has one size.
int orbitStripPx(int width, int height, const render::ViewSettings& view, const Volume& volume,
                 const AnnotationOptions& options, int frames);

// Draws onto `image` (RGBA, top row first), the whole image once, taken by `camera` with `view`
// of `volume`; the image grows by reportLayout()'s strip where it has one. Throws OutputError
// when the annotation font cannot be read.
void burnAnnotations(render::RgbaImage& image, const render::CameraFrame& camera,
                     const render::ViewSettings& view, const Volume& volume,
                     const AnnotationOptions& options);

}  // namespace clearview::app
