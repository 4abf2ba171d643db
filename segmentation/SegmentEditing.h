// The Segment Editor's rules: one implementation of each, pure algorithms on our types, shared by
// the window's Segment Editor and the CLI's --segment-add (app/common/MadeSegments.h), so that a
// session replays the same voxels. Every operation works on a BitMask on the CT's grid
// (segmentation/BitMask.h) and uses every core (core/Parallel.h); the result does not
// depend on the number of threads.
//
// Units: values are the volume's own (Volume::voxels: HU for a CT, the file's values where
// Volume::values says they are not HU); lengths are mm, points LPS mm, voxels (i, j, k) indices
// of the grid. Distances are exact Euclidean mm between voxel centres (the grid's spacing on
// each axis, segmentation/DistanceTransform.h), never voxel steps; a binary segment's surface
// lies halfway between its voxels and the others, taken as half the finest spacing from the
// voxel centres.
//
// Connectivity: voxels of a segment are connected through faces, edges and corners (26
// neighbours) unless an operation is told Faces (6 neighbours); the background, where an
// operation needs its connectivity (fill holes), is 6-connected, the complement of 26, so that a
// closed 26-connected shell encloses its inside.
//
// Errors: InputError with a message saying what was asked and why it cannot be done (a seed
// outside the volume or outside the segment); the masks given are left as they were.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "core/Volume.h"
#include "segmentation/BitMask.h"

namespace clearview::seg {

enum class Connectivity { Faces = 6, Full = 26 };

// A closed range of the volume's values, LO..HI (HU for a CT).
struct ValueRange {
    double lo = 0, hi = 0;
    bool contains(double v) const { return v >= lo && v <= hi; }
};

// ---- Threshold

// The voxels whose value lies in `range`.
BitMask threshold(const Volume& volume, ValueRange range);
// The same into `out` (on the volume's grid), its memory reused: the window's live preview
// recomputes this on every move of the threshold slider.
void thresholdInto(const Volume& volume, ValueRange range, BitMask& out);

// ---- Seeds and islands (connected components)

// The voxel whose centre is nearest to an LPS point; empty when the point lies outside the
// volume (more than half a voxel beyond its outer voxel centres).
std::optional<std::array<int, 3>> voxelAt(const Grid& grid, Vec3 lps);

// The part of `mask` connected to `seed` (a set voxel; InputError otherwise).
BitMask keepConnected(const BitMask& mask, const std::array<int, 3>& seed,
                      Connectivity c = Connectivity::Full);
// The parts connected to any of `seeds` (grow from several seeds at once).
BitMask keepConnected(const BitMask& mask, const std::vector<std::array<int, 3>>& seeds,
                      Connectivity c = Connectivity::Full);
// The largest island (ties: the first in index order); empty for an empty mask.
BitMask keepLargestIsland(const BitMask& mask, Connectivity c = Connectivity::Full);
// Removes the islands of less than `minMl` mL.
BitMask removeSmallIslands(const BitMask& mask, double minMl, Connectivity c = Connectivity::Full);

// Every island of a mask, largest first: the window's island list and "keep the clicked one".
struct Island {
    std::size_t voxels = 0;
    double volumeMl = 0;
    std::array<int, 3> firstVoxel{};  // its first voxel in index order (k, then j, then i)
};
std::vector<Island> islands(const BitMask& mask, Connectivity c = Connectivity::Full);

// ---- Margin, hollow, holes, smoothing (mm)

// Grows (mm > 0: every voxel within mm of the segment's surface joins) or shrinks (mm < 0:
// every voxel within |mm| of it leaves; beyond the volume's edge counts as outside) by an exact
// Euclidean distance transform. A ball of radius R grows to one of R + mm. 0 returns the mask.
BitMask margin(const BitMask& mask, double mm);

// A shell of `thicknessMm` along the segment's surface: inside it, outside it, or half of it on
// either side (medial).
enum class ShellSide { Inside, Medial, Outside };
BitMask hollow(const BitMask& mask, double thicknessMm, ShellSide side = ShellSide::Inside);

// The segment with its enclosed cavities filled: every background voxel not connected (through
// faces) to the volume's edge joins.
BitMask fillHoles(const BitMask& mask);

// Median: a voxel is set where more than half of the box of half-size `mm` about it (in voxels,
// mm / spacing rounded, per axis) is; opening: shrink then grow by `mm` (removes what is thinner
// than 2 mm); closing: grow then shrink (fills gaps narrower than 2 mm).
enum class Smoothing { Median, Opening, Closing };
BitMask smooth(const BitMask& mask, Smoothing kind, double mm);

// ---- Scissors

// The region a polygon cuts along a view: the voxels whose centre projects into the polygon.
// The polygon's vertices (LPS mm, at least 3) lie in one plane; a voxel centre p projects onto
// that plane along `direction` (parallel projection: the slice views, an orthographic camera),
// or, with an `eye`, along the ray from the eye through p (the 3D view's pinhole camera: a cone
// from the eye, only in front of it). Inside by the even-odd rule (a self-crossing polygon's
// overlaps are outside). The window passes its camera: eye = camera.eye and, for each screen
// vertex (px, py), eye + rayDirection(px, py) / dot(rayDirection(px, py), forward) (the plane
// 1 mm in front of the eye); a slice view passes its plane's points and normal as direction.
struct ScissorsShape {
    std::vector<Vec3> polygonLps;
    Vec3 direction{0, 0, 1};  // parallel projection (ignored with an eye)
    std::optional<Vec3> eye;  // central projection from this point
};
// The voxels inside the shape. Throws InputError for fewer than 3 vertices or vertices on a line.
BitMask scissorsRegion(const Grid& grid, const ScissorsShape& shape);

// ---- Brushes

// A sphere, or with `discNormal` a disc of that normal one voxel thick (the slice view's brush:
// voxels within radius of the centre in the plane, and within half a voxel of it along the
// normal), radius in mm, centre in LPS mm.
struct Brush {
    Vec3 centerLps;
    double radiusMm = 5;
    std::optional<Vec3> discNormal;
};
// The voxels the brush covers (exact: voxel centres within the shape).
BitMask brushRegion(const Grid& grid, const Brush& brush);

// ---- Masking: where an edit may change the segment

// Editable where `inside` is set (when given) and where the volume's value lies in `values` (when
// given); everywhere when neither is given. Both pointers must outlive the call they go to.
struct EditMask {
    const BitMask* inside = nullptr;
    const Volume* volume = nullptr;  // with `values`
    std::optional<ValueRange> values;
    bool everywhere() const { return !inside && !values; }
};
// The editable voxels of `region`: region ∩ inside ∩ {value in range}.
void restrictToEditable(BitMask& region, const EditMask& editable);
// `target` takes `result`'s voxels where editable and keeps its own elsewhere.
void applyEdit(BitMask& target, const BitMask& result, const EditMask& editable);
// Paint (region's editable voxels set) and erase (cleared): a brush dab, a scissors cut.
void paint(BitMask& target, const BitMask& region, const EditMask& editable = {});
void erase(BitMask& target, const BitMask& region, const EditMask& editable = {});
// One dab of a stroke: sets (or with `erase` clears) the editable voxels the brush covers,
// touching only the rows it covers (a dab costs its own voxels, not the volume's).
void paintBrush(BitMask& target, const Brush& brush, bool erase, const EditMask& editable = {});

}  // namespace clearview::seg
