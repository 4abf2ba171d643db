#include "app/common/SlicePlane.h"

#include "app/common/Annotations.h"
#include "render/Camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace clearview::app {

Vec3 SlicePlane::lpsAt(double px, double py) const {
    return centre + right * ((px + 0.5 - width / 2.0) * mmPerPixel) +
           down * ((py + 0.5 - height / 2.0) * mmPerPixel);
}

std::array<double, 2> SlicePlane::pixelOf(Vec3 lps) const {
    const Vec3 d = lps - centre;
    return {dot(d, right) / mmPerPixel + width / 2.0 - 0.5,
            dot(d, down) / mmPerPixel + height / 2.0 - 0.5};
}

namespace {

// Centre and scale for a plane whose axes are set: the volume's LPS bounding box fits, its
// centre in-plane, the plane through `centre` along the normal.
void fitToVolume(SlicePlane& p, Vec3 centre, const Grid& grid) {
    Vec3 lo{1e30, 1e30, 1e30}, hi{-1e30, -1e30, -1e30};
    double loR = 1e30, hiR = -1e30, loD = 1e30, hiD = -1e30;
    for (const Vec3& c : grid.cornersLps()) {
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], c[a]);
            hi[a] = std::max(hi[a], c[a]);
        }
        loR = std::min(loR, dot(c, p.right));
        hiR = std::max(hiR, dot(c, p.right));
        loD = std::min(loD, dot(c, p.down));
        hiD = std::max(hiD, dot(c, p.down));
    }
    const Vec3 mid = (lo + hi) * 0.5;
    p.mmPerPixel = std::max({(hiR - loR) / p.width, (hiD - loD) / p.height, 1e-3}) * 1.05;
    p.centre = mid + p.normal * dot(centre - mid, p.normal);
}

}  // namespace

std::array<std::string, 4> SlicePlane::edgeLetters() const {
    switch (orientation) {
        case SliceOrientation::Axial:
            return {"R", "L", "A", "P"};
        case SliceOrientation::Coronal:
            return {"R", "L", "S", "I"};
        case SliceOrientation::Sagittal:
            return {"A", "P", "S", "I"};
        case SliceOrientation::Oblique: {  // the letters of the 3D view it is seen from
                                           // (app/common/Annotations.h)
            render::CameraFrame seen;
            seen.right = right;
            seen.up = -down;
            return app::edgeLetters(seen);
        }
    }
    return {"", "", "", ""};
}

const char* orientationName(SliceOrientation o) {
    static const char* names[] = {"axial", "coronal", "sagittal", "oblique"};
    return names[int(o)];
}

std::optional<SliceOrientation> orientationNamed(std::string_view name) {
    for (SliceOrientation o : {SliceOrientation::Axial, SliceOrientation::Coronal,
                               SliceOrientation::Sagittal, SliceOrientation::Oblique})
        if (name == orientationName(o))
            return o;
    return std::nullopt;
}

const char* layoutName(SliceLayout l) {
    static const char* names[] = {"3d-and-slices", "2x2", "single", "3d", "1x3"};
    return names[int(l)];
}

std::optional<SliceLayout> layoutNamed(std::string_view name) {
    for (SliceLayout l : {SliceLayout::ThreeDAndSlices, SliceLayout::TwoByTwo, SliceLayout::Single,
                          SliceLayout::ThreeDAlone, SliceLayout::OneByThree})
        if (name == layoutName(l))
            return l;
    return std::nullopt;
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
        case SliceOrientation::Oblique:  // without a camera: as the sagittal
            p.right = {0, 1, 0};
            p.down = {0, 0, -1};
            p.normal = {1, 0, 0};
            break;
    }
    fitToVolume(p, centre, grid);
    return p;
}

SlicePlane makeObliquePlane(Vec3 centre, Vec3 normal, Vec3 right, Vec3 down, const Grid& grid,
                            int width, int height) {
    SlicePlane p;
    p.orientation = SliceOrientation::Oblique;
    p.width = std::max(1, width);
    p.height = std::max(1, height);
    p.normal = normal;
    p.right = right;
    p.down = down;
    fitToVolume(p, centre, grid);
    return p;
}

ObliqueAxes turned(const ObliqueAxes& axes, ObliqueTurn turn, double radians) {
    const double c = std::cos(radians), s = std::sin(radians);
    const Vec3 n = axes.normal, r = axes.right, d = axes.down();
    ObliqueAxes out = axes;
    switch (turn) {
        case ObliqueTurn::AboutDown:
            out = {n * c + r * s, r * c - n * s};
            break;
        case ObliqueTurn::AboutRight:  // down becomes d * c - n * s
            out = {n * c + d * s, r};
            break;
        case ObliqueTurn::InPlane:
            out = {n, r * c + d * s};
            break;
    }
    // Many small turns must not let the axes drift off unit length or off perpendicular.
    out.normal = normalize(out.normal);
    out.right = normalize(out.right - out.normal * dot(out.right, out.normal));
    return out;
}

std::array<double, 2> extentAlong(const Grid& grid, Vec3 unit) {
    std::array<double, 2> e{1e30, -1e30};
    for (const Vec3& c : grid.cornersLps()) {
        e[0] = std::min(e[0], dot(c, unit));
        e[1] = std::max(e[1], dot(c, unit));
    }
    return e;
}

SlicePlane voxelSizedPlane(const SlicePlane& axes, Vec3 centre, const Grid& grid, int maxSidePx) {
    SlicePlane p = axes;
    const auto [loR, hiR] = extentAlong(grid, p.right);
    const auto [loD, hiD] = extentAlong(grid, p.down);
    double mm = std::max(std::min(sliceStepMm(grid, p.right), sliceStepMm(grid, p.down)), 1e-3);
    const double side = std::max(hiR - loR, hiD - loD);
    if (side / mm + 1 > maxSidePx)
        mm = side / (maxSidePx - 1);
    p.mmPerPixel = mm;
    p.width = std::max(1, int(std::lround((hiR - loR) / mm)) + 1);
    p.height = std::max(1, int(std::lround((hiD - loD) / mm)) + 1);
    // The first pixel's centre on the lowest corner along right and down (the axes are
    // orthonormal: a point is the sum of its three components).
    p.centre = p.right * (loR + (p.width - 1) * mm / 2) + p.down * (loD + (p.height - 1) * mm / 2) +
               p.normal * dot(centre, p.normal);
    return p;
}

SlicePlane zoomedPlane(SlicePlane p, double zoom, double panRightMm, double panDownMm) {
    p.mmPerPixel /= std::max(zoom, 1e-6);
    p.centre = p.centre + p.right * panRightMm + p.down * panDownMm;
    return p;
}

SliceIndex sliceIndexOf(const SlicePlane& p, const Grid& grid, double maxTiltDeg) {
    SliceIndex s;
    const double minCos = std::cos(maxTiltDeg * 3.14159265358979323846 / 180);
    double best = 0;
    for (int a = 0; a < 3; ++a) {
        const double c = std::abs(dot(grid.direction.column(a), p.normal));
        if (c < std::min(minCos, 1 - 1e-8) || c <= best)
            continue;
        best = c;
        s.axis = a;
        s.count = grid.dims[a];
        const double at = grid.lpsToIndex(p.centre)[a];
        s.index = std::clamp(int(std::lround(at)), 0, std::max(0, s.count - 1));
    }
    return s;
}

SlicePlane snappedToSlice(SlicePlane p, const Grid& grid) {
    const SliceIndex s = sliceIndexOf(p, grid);
    if (s.axis < 0)
        return p;
    Vec3 idx = grid.lpsToIndex(p.centre);
    idx[s.axis] = s.index;
    p.centre = p.centre + p.normal * dot(grid.indexToLps(idx) - p.centre, p.normal);
    return p;
}

double sliceStepMm(const Grid& grid, Vec3 normal) {
    const Mat3 toIndex = inverse(grid.indexToLpsMatrix());
    for (int a = 0; a < 3; ++a)
        if (std::abs(std::abs(dot(grid.direction.column(a), normal)) - 1) < 1e-4)
            return grid.spacing[a];
    return 1.0 / std::max(1e-9, length(toIndex * normal));
}

const char* slabModeName(SlabMode m) {
    static const char* names[] = {"mip", "minip", "mean"};
    return names[int(m)];
}

std::optional<SlabMode> slabModeNamed(std::string_view name) {
    for (SlabMode m : {SlabMode::Mip, SlabMode::MinIp, SlabMode::Mean})
        if (name == slabModeName(m))
            return m;
    return std::nullopt;
}

const char* slabModeTitle(SlabMode m) {
    static const char* titles[] = {"MIP", "MinIP", "Mean"};
    return titles[int(m)];
}

std::string slabText(const Slab& slab) {
    if (!slab.thick())
        return {};
    char mm[32];
    std::snprintf(mm, sizeof mm, "%g", std::round(slab.thicknessMm * 10) / 10);
    return std::string(slabModeTitle(slab.mode)) + " " + mm + " mm";
}

const std::array<WindowLevel, 4>& windowLevelPresets() {
    static const std::array<WindowLevel, 4> presets = {
        {{"Soft tissue", 400, 40}, {"Bone", 1800, 400}, {"Lung", 1500, -600}, {"Brain", 80, 40}}};
    return presets;
}

}  // namespace clearview::app
