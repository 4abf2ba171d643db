// Antialiased text for burnt-in annotations: DejaVu Sans (Debian's fonts-dejavu-core) rasterised
// by FreeType, so the CLI draws the same letters as the window without linking Qt. Sizes are in
// image pixels; text is UTF-8 (invalid bytes are read as Latin-1, as older DICOM writes names).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "render/PngImage.h"

namespace clearview::app {

// Where the font is looked for: $CLEARVIEW_FONT when set, else Debian's path of DejaVu Sans.
std::string annotationFontPath();

class TextFont {
  public:
    // Throws OutputError naming the file and the package when the font cannot be read.
    TextFont();
    ~TextFont();
    TextFont(const TextFont&) = delete;
    TextFont& operator=(const TextFont&) = delete;

    struct Extent {
        int width = 0;    // advance of the whole string, pixels
        int ascent = 0;   // above the baseline, pixels (the font's, not the string's)
        int descent = 0;  // below the baseline, pixels (positive)
    };
    // `pixelHeight`: the em size in pixels (capital letters are about 0.73 of it).
    Extent measure(const std::string& text, int pixelHeight);

    // Draws `text` with its baseline's left end at (x, baseline) (pixels, origin top-left) in
    // `color`, over a dark outline `outlinePx` wide (0: none) that keeps it legible on any
    // rendering. Coverage is blended (antialiased); alpha becomes opaque where text is drawn.
    void draw(render::RgbaImage& image, const std::string& text, int x, int baseline,
              int pixelHeight, std::array<uint8_t, 3> color = {255, 255, 255}, int outlinePx = 0);

  private:
    struct Face;
    std::unique_ptr<Face> face_;
};

// Fills the rectangle {x, y, w, h} (pixels) with `color` at `opacity` (0..1) over the image.
void shadeRect(render::RgbaImage& image, int x, int y, int w, int h, std::array<uint8_t, 3> color,
               double opacity);

}  // namespace clearview::app
