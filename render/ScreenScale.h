// Sizes on screen that keep a picture the same at any resolution (a 400x300 drag frame, the
// 800x600 view, a 4000x3000 export): stated in pixels of a reference frame 600 rows high and
// scaled to the image's rows. Used by the passes and by the CPU reference alike.
#pragma once

#include <algorithm>
#include <cmath>

namespace clearview::render {

constexpr int kReferenceRows = 600;

// How many of this image's pixels span one pixel of the reference frame (the curvature
// operator's neighbour distance, shaders/lib/curvature.glsl).
inline double curvatureScalePx(int rows) {
    return double(rows) / kReferenceRows;
}

// How far a pixel's value looks on screen: the curvature neighbours, round(curvatureScalePx) and
// at least one pixel away (the border ring's slope stays within the pixel's 2x2 quad). A region
// rendered by itself (Renderer::renderRegion) is exact this far inside its edges.
inline int screenReachPx(int rows) {
    return std::max(1, int(std::lround(curvatureScalePx(rows))));
}

// The focus border ring's width in pixels: two reference pixels, never under one.
inline double borderWidthPx(int rows) {
    return std::max(1.0, 2.0 * rows / kReferenceRows);
}

}  // namespace clearview::render
