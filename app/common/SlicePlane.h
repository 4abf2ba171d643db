// The 2D slice views' geometry: axial, coronal and sagittal planes through a point, in the
// patient's axes (LPS), whatever the volume's own orientation, in radiological convention (the
// patient's right on the viewer's left in axial and coronal views, anterior on the left in the
// sagittal). Maps view pixels to LPS and back, and says which letter stands at each edge.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "io/data/Grid.h"

namespace cv::app {

enum class SliceOrientation { Axial, Coronal, Sagittal };

struct SlicePlane {
    SliceOrientation orientation = SliceOrientation::Axial;
    Vec3 centre;       // LPS mm shown at the view's centre; the plane passes through it
    Vec3 right, down;  // LPS unit vectors along screen +x and +y (y downwards)
    Vec3 normal;       // the plane's normal in LPS: S, P or L
    double mmPerPixel = 1;
    int width = 1, height = 1;

    Vec3 lpsAt(double px, double py) const;         // pixel centre at (px + 0.5, py + 0.5)
    std::array<double, 2> pixelOf(Vec3 lps) const;  // the point projected into the plane
    // Letters at the left, right, top and bottom edges ("R", "L", "A", "P", ...).
    std::array<const char*, 4> edgeLetters() const;
};

// The plane of `orientation` through `centre`, scaled so that the volume's extent fits width x
// height.
SlicePlane makeSlicePlane(SliceOrientation orientation, Vec3 centre, const Grid& grid, int width,
                          int height);

// Window/level presets in HU: soft tissue 400/40, bone 1800/400, lung 1500/-600, brain 80/40.
struct WindowLevel {
    const char* name;
    double window, level;
};
const std::array<WindowLevel, 4>& windowLevelPresets();
// HU to 0..255 for a window/level.
inline int windowed(double hu, double window, double level) {
    const double v = (hu - (level - window / 2)) / window * 255.0;
    return v <= 0 ? 0 : v >= 255 ? 255 : int(std::lround(v));
}

}  // namespace cv::app
