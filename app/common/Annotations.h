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

#include "core/Volume.h"
#include "render/Camera.h"
#include "render/PngImage.h"

namespace clearview::app {

struct AnnotationOptions {
    bool orientation = true;
    bool scaleBar = true;
    bool patientId = false;  // patient name and ID (patient data): only when asked
    bool header = false;     // the header block at the top left

    bool any() const { return orientation || scaleBar || patientId || header; }
};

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

// Draws onto `image` (RGBA, top row first), the whole image once, taken by `camera` with `view`
// of `volume`. Throws OutputError when the annotation font cannot be read.
void burnAnnotations(render::RgbaImage& image, const render::CameraFrame& camera,
                     const render::ViewSettings& view, const Volume& volume,
                     const AnnotationOptions& options);

}  // namespace clearview::app
