// The 2D slice views' geometry: axial, coronal and sagittal planes through a point, in the
// patient's axes (LPS), whatever the volume's own orientation, in radiological convention (the
// patient's right on the viewer's left in axial and coronal views, anterior on the left in the
// sagittal), and the oblique plane across the 3D view's direction. Maps view pixels to LPS and
// back, zooms and pans, finds the slice a plane shows, and says which letter stands at each edge.
#pragma once

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "core/Grid.h"

namespace clearview::app {

enum class SliceOrientation { Axial, Coronal, Sagittal, Oblique };
// "axial", "coronal", "sagittal", "oblique" (as sessions name them); nullopt for another text.
const char* orientationName(SliceOrientation o);
std::optional<SliceOrientation> orientationNamed(std::string_view name);

// How the window lays out the 3D view and the slice views: the 3D view over the axial, coronal
// and sagittal views; axial, coronal, sagittal and oblique two by two; one slice view alone.
enum class SliceLayout { ThreeDAndSlices, TwoByTwo, Single };
// "3d-and-slices", "2x2", "single" (as sessions name them); nullopt for another text.
const char* layoutName(SliceLayout l);
std::optional<SliceLayout> layoutNamed(std::string_view name);

struct SlicePlane {
    SliceOrientation orientation = SliceOrientation::Axial;
    Vec3 centre;       // LPS mm shown at the view's centre; the plane passes through it
    Vec3 right, down;  // LPS unit vectors along screen +x and +y (y downwards)
    Vec3 normal;       // the plane's normal in LPS: S, P or L
    double mmPerPixel = 1;
    int width = 1, height = 1;

    Vec3 lpsAt(double px, double py) const;         // pixel centre at (px + 0.5, py + 0.5)
    std::array<double, 2> pixelOf(Vec3 lps) const;  // the point projected into the plane
    // Letters at the left, right, top and bottom edges ("R", "L", "A", "P", ...); for the oblique
    // plane the patient side each edge faces most ("R", "AS" ...).
    std::array<std::string, 4> edgeLetters() const;
};

// The plane of `orientation` through `centre`, scaled so that the volume's extent fits width x
// height.
SlicePlane makeSlicePlane(SliceOrientation orientation, Vec3 centre, const Grid& grid, int width,
                          int height);
// The oblique plane through `centre` with unit normal `normal` and screen axes `right`, `down`
// (unit LPS vectors, perpendicular to it and to each other: the 3D camera's), fitted the same way.
SlicePlane makeObliquePlane(Vec3 centre, Vec3 normal, Vec3 right, Vec3 down, const Grid& grid,
                            int width, int height);

// Zoom (> 1 enlarges) about the view's centre, then the shown region moved by pan (mm along the
// plane's right and down): what a slice view shows at its zoom and pan.
SlicePlane zoomedPlane(SlicePlane p, double zoom, double panRightMm, double panDownMm);

// The slice a plane shows: the voxel axis its normal runs along within maxTiltDeg (the nearest
// one), the nearest slice index (0-based) to the plane's centre along it and the number of
// slices; axis -1 when no axis is that near. The axial, coronal and sagittal views number their
// slices within kSliceNumberTiltDeg (a gantry-tilted series resampled along its slice normal
// still has slice numbers), the oblique view only when it lies on a slice.
struct SliceIndex {
    int axis = -1;
    int index = 0, count = 0;
};
inline constexpr double kSliceNumberTiltDeg = 30, kOnSliceTiltDeg = 0.01;
SliceIndex sliceIndexOf(const SlicePlane& p, const Grid& grid, double maxTiltDeg = kOnSliceTiltDeg);
// The plane moved along its normal onto the nearest slice's voxel centres (when it runs along a
// voxel axis within kOnSliceTiltDeg; as it is otherwise), so a view shows the slice's own voxels,
// not a blend of two.
SlicePlane snappedToSlice(SlicePlane p, const Grid& grid);
// The distance in mm between neighbouring slices along the unit `normal`: the spacing of the
// voxel axis it runs along, and in general 1 / |d index / d mm| along it.
double sliceStepMm(const Grid& grid, Vec3 normal);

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

}  // namespace clearview::app
