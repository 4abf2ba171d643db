// Measurements drawn on a slice view: a length, an angle, an ellipse or a polygon ROI, kept as
// points in LPS mm on the plane they were drawn on, with the figures a radiologist reads off
// them: mm, degrees, and over a ROI the mean, SD, minimum and maximum HU and the area. Shared by
// the window (drawn on the views, listed, exported) and sessions (kept, read by the CLI too).
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

#include "app/common/SlicePlane.h"
#include "core/Volume.h"

namespace clearview::app {

enum class MeasurementKind { Length, Angle, Ellipse, Polygon };
// "length", "angle", "ellipse", "polygon" (as sessions and exports name them).
const char* kindName(MeasurementKind k);

struct Measurement {
    MeasurementKind kind = MeasurementKind::Length;
    SliceOrientation view = SliceOrientation::Axial;  // the view it was drawn in
    Vec3 normal{0, 0, 1};                             // its plane's unit normal (LPS)
    // LPS mm, all on the plane. Length: the two ends. Angle: one end, the vertex, the other end.
    // Ellipse: the centre, the end of one semi-axis, the end of the other (perpendicular to the
    // first). Polygon: its vertices in order (three or more), closed from the last to the first.
    std::vector<Vec3> points;

    bool isRoi() const {
        return kind == MeasurementKind::Ellipse || kind == MeasurementKind::Polygon;
    }
    bool operator==(const Measurement&) const = default;
};

// The figures of a ROI over the voxels inside it.
struct RoiStats {
    std::size_t voxels = 0;       // how many voxel centres lie inside
    double meanHu = 0, sdHu = 0;  // SD over those voxels (population: divided by their number)
    double minHu = 0, maxHu = 0;  // of the voxels' own values (no interpolation)
    double areaMm2 = 0;           // the shape's area on its plane (ellipse pi a b, polygon's)
    double voxelAreaMm2 = 0;      // the voxels' share of it: count x voxel volume / slice step
};

// Which voxels a ROI takes (the exact rule): those whose centre c lies in the slab of one slice
// step h (sliceStepMm of the plane's normal) about the plane, -h/2 <= (c - p0).n < h/2 with p0 the
// first point, and whose centre projected onto the plane lies inside the shape (on its border
// counts as inside for the ellipse; the polygon by the even-odd rule on the projected centre).
// On an axial, coronal or sagittal view of a volume whose axes run along the patient's, whose
// plane lies on a slice (SliceView snaps it so), that is the voxels of that slice inside the shape.
bool roiContains(const Measurement& roi, Vec3 lps);
RoiStats roiStats(const Measurement& roi, const Volume& volume);

double lengthMm(const Measurement& m);  // Length: between the ends
double angleDeg(const Measurement& m);  // Angle: at the vertex, 0 to 180
double areaMm2(const Measurement& m);   // Ellipse, Polygon: the shape's area

// Whether the measurement lies on `plane`: the same normal (either sign) and its points within
// half a slice step of the plane.
bool liesOn(const Measurement& m, const SlicePlane& plane, const Grid& grid);

// The figures as a view shows them: "42.3 mm", "118.5°", "mean 45.2 HU  SD 12.1  min 3
// max 88  area 1234 mm² (1290 voxels)".
std::string figuresText(const Measurement& m, const Volume& volume);

// Sessions: {"kind", "view", "normal": [x, y, z], "points": [[x, y, z], ...]}. Reading checks
// kind and view names, point counts (2, 3, 3, at least 3) and numbers; throws InputError naming
// `what` and the problem.
nlohmann::ordered_json measurementToJson(const Measurement& m);
Measurement measurementFromJson(const nlohmann::json& j, const std::string& what);

// One row per measurement with its figures: index, kind, view, slice (1-based, empty when
// oblique), length_mm, angle_deg, mean_hu, sd_hu, min_hu, max_hu, area_mm2, voxels, points (LPS
// mm, "x y z; x y z").
std::string measurementsCsv(const std::vector<Measurement>& list, const Volume& volume);

}  // namespace clearview::app
