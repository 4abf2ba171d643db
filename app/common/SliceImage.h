// A slice view's picture without a window: the volume sampled on a slice plane (SlicePlane.h),
// thin or as a thick slab (maximum, minimum or mean intensity projection), in a window/level, the
// stretches without data hatched, and the label map's segments over it. The window's slice views
// (app/gui/SliceView.h) and the CLI's --slice draw with it, so both show the same pixels
// (docs/CLI.md, "Slices for reports").
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "app/common/SlicePlane.h"
#include "core/LabelMap.h"
#include "core/Volume.h"
#include "render/PngImage.h"

namespace clearview::app {

// Where along the plane's normal (mm from the plane) a slab takes its samples: every
// sliceStepMm() from the plane out to half the thickness, both ways. On a plane that lies on a
// slice (snappedToSlice) these are exactly the voxel slices whose centres lie within +-MM/2;
// an oblique plane is sampled at the same step along its normal. {0} for the plane alone.
std::vector<double> slabOffsetsMm(const SlicePlane& plane, const Grid& grid, const Slab& slab);

// What a pixel of a slice shows.
enum class SliceSample : uint8_t { Outside, Data, NoData };

struct SliceSamples {
    int width = 0, height = 0;
    std::vector<float> values;      // the volume's value (HU for CT) where kind is Data
    std::vector<SliceSample> kind;  // row by row, top first
    // The pixels of kind NoData lie within x0..x1, y0..y1 (x1 < x0 when there are none).
    int noDataX0 = 0, noDataY0 = 0, noDataX1 = -1, noDataY1 = -1;
};

// The volume sampled trilinearly at each pixel centre of `plane` (and, for a slab, at each of
// slabOffsetsMm() along its normal, the samples combined by the slab's mode). A pixel none of
// whose samples lies in the volume is Outside; one with any sample in a stretch without slices
// (core/NoData.h) is NoData: a slab across missing slices is not made up from the slices that
// are there (docs/RENDERING.md, "No data").
SliceSamples sampleSlice(const Volume& volume, const SlicePlane& plane, const Slab& slab);

// The samples in grey through window/level (windowed()), outside black, no data hatched in
// diagonal stripes stripePx wide; opaque RGBA.
render::RgbaImage sliceGreyImage(const SliceSamples& samples, double window, double level,
                                 int stripePx = 6);

// The label value at each pixel centre of `plane` (the nearest voxel of `labels`, on the volume's
// grid; 0 where none or outside, and where the value is `hidden`). The first layer that carries
// a value wins.
std::vector<int> sliceLabelValues(const LabelMap& labels, const SlicePlane& plane, int hidden = 0);

// The segments' colours over `image` where labelAt (one value a pixel) names one of `segments`:
// mixed in at opacity times the segment's own opacity, every labelled pixel, or (outline) only
// those with a differently labelled neighbour.
void overlaySegments(render::RgbaImage& image, const std::vector<int>& labelAt,
                     const std::vector<Segment>& segments, double opacity, bool outline);

}  // namespace clearview::app
