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
// and sagittal views; axial, coronal, sagittal and oblique two by two; one slice view alone; the
// 3D view alone; axial, coronal and sagittal side by side (one row of three).
enum class SliceLayout { ThreeDAndSlices, TwoByTwo, Single, ThreeDAlone, OneByThree };
// "3d-and-slices", "2x2", "single", "3d", "1x3" (as sessions name them); nullopt for another text.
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

// A free oblique plane's axes, set by the reader with the oblique view's handles instead of the
// 3D camera (README.md, the slice views): unit normal and screen right, perpendicular; screen
// down is cross(normal, right), as the camera's is, so the view is never mirrored.
struct ObliqueAxes {
    Vec3 normal, right;
    Vec3 down() const { return cross(normal, right); }
    bool operator==(const ObliqueAxes&) const = default;
};
// How a handle turns the plane: about its own down axis (positive: its right side tips toward
// the reader, -normal), about its right axis (positive: its lower side toward the reader), or
// within itself about the normal (positive: right turns toward down, clockwise on the screen).
enum class ObliqueTurn { AboutDown, AboutRight, InPlane };
// The axes turned by `radians`, kept orthonormal.
ObliqueAxes turned(const ObliqueAxes& axes, ObliqueTurn turn, double radians);

// The lowest and highest dot(P, unit) over the volume's voxel centres (its corners): how far the
// volume reaches along a direction, in mm.
std::array<double, 2> extentAlong(const Grid& grid, Vec3 unit);

// The plane `axes` (as made above: its orientation, normal, right and down) through `centre`
// with one pixel for each voxel: square pixels as wide as the finer voxel spacing along right and
// down, the volume's voxel centres from the first pixel's centre to the last's (at most
// maxSidePx a side, the pixels widened to fit). On an axial plane of an unrotated grid pixel
// (x, y) is voxel (i, j) of the slice.
SlicePlane voxelSizedPlane(const SlicePlane& axes, Vec3 centre, const Grid& grid,
                           int maxSidePx = 8192);

// Zoom (> 1 enlarges) about the view's centre, then the shown region moved by pan (mm along the
// plane's right and down): what a slice view shows at its zoom and pan.
SlicePlane zoomedPlane(SlicePlane p, double zoom, double panRightMm, double panDownMm);
// The zooms a slice view takes (and a session keeps).
inline constexpr double kSliceZoomMin = 0.25, kSliceZoomMax = 40;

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

// How a slab's samples along the normal make one value: their maximum (MIP), minimum (MinIP) or
// mean.
enum class SlabMode { Mip, MinIp, Mean };
// "mip", "minip", "mean" (as the CLI and sessions name them); nullopt for another text.
const char* slabModeName(SlabMode m);
std::optional<SlabMode> slabModeNamed(std::string_view name);
// "MIP", "MinIP", "Mean" (as the views' headers say it).
const char* slabModeTitle(SlabMode m);

// A thick slab about the plane: thicknessMm 0 is the plane alone.
struct Slab {
    double thicknessMm = 0;
    SlabMode mode = SlabMode::Mip;
    bool thick() const { return thicknessMm > 0; }
    bool operator==(const Slab&) const = default;
};
// The thickest slab a view or the CLI takes, in mm.
inline constexpr double kMaxSlabMm = 500;
// "MIP 20 mm"; empty for the plane alone.
std::string slabText(const Slab& slab);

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
