#include "app/common/SlicePlane.h"

#include <algorithm>
#include <cmath>

namespace cv::app {

Vec3 SlicePlane::lpsAt(double px, double py) const {
    return centre + right * ((px + 0.5 - width / 2.0) * mmPerPixel) +
           down * ((py + 0.5 - height / 2.0) * mmPerPixel);
}

std::array<double, 2> SlicePlane::pixelOf(Vec3 lps) const {
    const Vec3 d = lps - centre;
    return {dot(d, right) / mmPerPixel + width / 2.0 - 0.5,
            dot(d, down) / mmPerPixel + height / 2.0 - 0.5};
}

std::array<const char*, 4> SlicePlane::edgeLetters() const {
    switch (orientation) {
        case SliceOrientation::Axial:
            return {"R", "L", "A", "P"};
        case SliceOrientation::Coronal:
            return {"R", "L", "S", "I"};
        case SliceOrientation::Sagittal:
            return {"A", "P", "S", "I"};
    }
    return {"", "", "", ""};
}

SlicePlane makeSlicePlane(SliceOrientation o, Vec3 centre, const Grid& grid, int width,
                          int height) {
    SlicePlane p;
    p.orientation = o;
    p.width = std::max(1, width);
    p.height = std::max(1, height);
    // LPS: +x left, +y posterior, +z superior. Screen x runs toward the patient's left (axial,
    // coronal) or posterior (sagittal); screen y downwards toward posterior (axial) or inferior.
    switch (o) {
        case SliceOrientation::Axial:
            p.right = {1, 0, 0};
            p.down = {0, 1, 0};
            p.normal = {0, 0, 1};
            break;
        case SliceOrientation::Coronal:
            p.right = {1, 0, 0};
            p.down = {0, 0, -1};
            p.normal = {0, 1, 0};
            break;
        case SliceOrientation::Sagittal:
            p.right = {0, 1, 0};
            p.down = {0, 0, -1};
            p.normal = {1, 0, 0};
            break;
    }
    // The volume's LPS bounding box: its centre in-plane, the plane through `centre` along the
    // normal.
    Vec3 lo{1e30, 1e30, 1e30}, hi{-1e30, -1e30, -1e30};
    for (const Vec3& c : grid.cornersLps())
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], c[a]);
            hi[a] = std::max(hi[a], c[a]);
        }
    const Vec3 mid = (lo + hi) * 0.5, extent = hi - lo;
    const double ex = std::abs(dot(extent, p.right)), ey = std::abs(dot(extent, p.down));
    p.mmPerPixel = std::max({ex / p.width, ey / p.height, 1e-3}) * 1.05;
    p.centre = mid + p.normal * dot(centre - mid, p.normal);
    return p;
}

const std::array<WindowLevel, 4>& windowLevelPresets() {
    static const std::array<WindowLevel, 4> presets = {
        {{"Soft tissue", 400, 40}, {"Bone", 1800, 400}, {"Lung", 1500, -600}, {"Brain", 80, 40}}};
    return presets;
}

}  // namespace cv::app
