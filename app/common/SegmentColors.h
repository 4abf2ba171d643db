// The default colours of segments whose file gives none, shared by the window and the CLI: a
// structure the anatomical colour table knows by name (resources/segment-colors/anatomy-colors.tsv,
// the recommended display colours of 3D Slicer's TotalSegmentator terminology, Apache-2.0) takes
// its colour; every other one a colour chosen to differ from those of the segments it touches.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/LabelMap.h"

namespace clearview::app {

// The table's colour for a structure name ("liver", "Kidney left", "left_kidney", "rib_left_3"),
// compared without case, with spaces, '-' and '_' alike and the side ("left", "right") in any
// place; a sided name the table lacks takes the colour of the structure without its side. Empty
// for a name the table does not know ("label 7").
std::optional<std::array<uint8_t, 3>> anatomicalColor(const std::string& name);
// The table's name of the structure a name matches as above ("Kidney left" -> "kidney_left"),
// empty where the table does not know it.
std::optional<std::string> anatomicalName(const std::string& name);
// A name as the table writes names: lower case, words joined by '_' ("Kidney left" ->
// "kidney_left").
std::string structureKey(const std::string& name);

// Which segment values touch which (share a face between voxels of the map's first layer): for
// each segment of map.segments, in that order, the indices of the segments it touches.
std::vector<std::vector<std::size_t>> touchingSegments(const LabelMap& map);

// CIE L*a*b* (D65) of an sRGB colour, and back; the CIE76 difference of two colours.
std::array<double, 3> rgbToLab(const std::array<uint8_t, 3>& rgb);
std::array<uint8_t, 3> labToRgb(const std::array<double, 3>& lab);
double colorDifference(const std::array<uint8_t, 3>& a, const std::array<uint8_t, 3>& b);

// The skin's colour as the skin shader draws a surface facing the light (resources/luts/skin.png
// at 0.8), and the least difference a default segment colour keeps from it: a focus seen through
// the cleared skin must not look like more skin (the table's liver, 221 130 101, lies 19 from it).
inline constexpr std::array<uint8_t, 3> kSkinReference{226, 170, 144};
inline constexpr double kMinSkinContrast = 35;
// `color` itself where it lies at least kMinSkinContrast from the skin; else the colour of the same
// hue made darker (down to L* 30), then more saturated away from the skin's, until it does.
std::array<uint8_t, 3> apartFromSkin(const std::array<uint8_t, 3>& color);

// Gives every segment without a colour of its own (Segment::colorGiven false) its default: the
// table's by name (apartFromSkin), else one of a palette of distinct hues, the one farthest from
// the colours of the segments it touches (and of its neighbours in label order). Colours the file
// gave stay.
void applyDefaultColors(LabelMap& map);

// The user's names, colours and opacities (a session's "input.segments") put onto the segments of
// the same label value; values the map lacks are ignored.
void applySegmentStyles(LabelMap& map, const std::vector<Segment>& styles);

}  // namespace clearview::app
