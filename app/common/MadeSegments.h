// Segments made on a study's volume grid, for the window's Segment Editor and the CLI's
// --segment-add alike (docs/CLI.md, "Making segments"): a recipe NAME:RULE[:RULE...] parsed and
// applied rule by rule with the Segment Editor's core (segmentation/SegmentEditing.h), and the
// result put into the study's label map as a segment of its own, usable at once as
// segment:NAME in any layer, with --closest, --measure and distance importance. The window and
// the CLI replay the same voxels from the same recipe; a session keeps the recipes
// (StudyRequest::segmentRecipes) and, for segments edited by hand, their voxels in a .seg.nrrd
// beside it (StudyRequest::madeSegmentsFile).
//
// The rules, applied in order to a segment that starts empty (values in HU, or in the volume's own
// values where they are not HU; points LPS mm; lengths mm):
//   threshold=LO..HI   the voxels from LO to HI (first rule); later, only those of the segment
//   seed=X,Y,Z         keep the part connected to that point (26-connected); seed rules in a row
//                      keep the parts connected to any of their points
//   islands=seeded|largest|all|Vml
//                      keep the islands of the last seeds, the largest, all, or those of V mL
//                      or more (without an islands rule a seed has kept its own island already)
//   margin=MM          grow (shrink when negative) by MM, exactly (Euclidean)
//   fill-holes         fill the enclosed cavities
//   plus=SEGMENT, minus=SEGMENT, within=SEGMENT
//                      add, subtract, intersect another segment (by name or label value, one of
//                      the label map's or one made before)
//   hollow=MM          keep a shell of MM inside the surface
//   median=MM, opening=MM, closing=MM
//                      smooth by MM
//   color=#rrggbb      the segment's colour (else the anatomical table's, else a distinct one)
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "app/common/Study.h"
#include "segmentation/BitMask.h"
#include "segmentation/SegmentEditing.h"

namespace clearview::app {

struct SegmentRule {
    enum class Kind {
        Threshold,
        Seed,
        Islands,
        Margin,
        FillHoles,
        Plus,
        Minus,
        Within,
        Hollow,
        Median,
        Opening,
        Closing,
        Color
    };
    enum class Keep { Seeded, Largest, All, AtLeast };
    Kind kind = Kind::Threshold;
    std::string text;       // as written: "threshold=150..600"
    seg::ValueRange range;  // threshold
    Vec3 lps;               // seed
    Keep keep = Keep::All;  // islands
    double number = 0;      // mm (margin, hollow, median, opening, closing); mL (islands=Vml)
    std::string segment;    // plus, minus, within
    std::array<uint8_t, 3> color{};
};

struct SegmentRecipe {
    std::string text;  // NAME:RULE:... as given
    std::string name;
    std::vector<SegmentRule> rules;
    std::optional<std::array<uint8_t, 3>> color;  // color=
};

// Throws UsageError naming the recipe and the rule that does not parse, or the name when it is no
// segment name.
SegmentRecipe parseSegmentRecipe(const std::string& text);
// A made segment's name: 1 to 64 characters, not a number alone (segment:5 names label 5), none
// of ':' (rules), ',' and '+' (layer specifications), '=' or control characters. Throws
// UsageError.
void checkSegmentName(const std::string& name);

// The recipe's voxels on the study's volume grid, planes without data left out. Throws InputError
// naming the recipe and the rule: a seed outside the volume or outside the segment so far (with
// its value against the threshold), a segment it names that the study lacks, a rule that leaves
// nothing.
seg::BitMask makeSegmentMask(const Study& study, const SegmentRecipe& recipe);

// Puts a made segment into the study's label map (made on the volume's grid when the study has
// none; in labelsAsStored too where that lies on the same grid): the next free label value, in
// the first layer it overlaps nothing of, its colour `color`, else the anatomical table's for its
// name, else one by its value. Returns its label value. Throws InputError for a name a segment of
// the study has already, an empty mask, a mask on another grid, or no label value left.
int addMadeSegment(Study& study, const std::string& name, const seg::BitMask& mask,
                   const std::string& recipe = "",
                   const std::optional<std::array<uint8_t, 3>>& color = std::nullopt);
// Replaces the voxels of made segment `value` (the window after an edit: it is then one made by
// hand, its recipe cleared). Throws InputError for a value that is no made segment.
void setMadeSegmentVoxels(Study& study, int value, const seg::BitMask& mask);

// A segment of the study (from the label map or made), named as segment:NAME names it, as a mask
// on the volume's grid. Throws InputError naming what the study has.
seg::BitMask studySegmentMask(const Study& study, const std::string& nameOrValue);
seg::BitMask studySegmentMask(const Study& study, int value);

// What loadStudy() does last: the request's madeSegmentsFile, then its recipes, as made
// segments. Throws InputError naming the file or the recipe.
void applyMadeSegments(Study& study, const StudyRequest& request);

// Where a session keeps its segments made by hand: SESSION.segments.seg.nrrd beside it.
std::string madeSegmentsFileFor(const std::string& sessionPath);
// The study's made segments alone as a Slicer .seg.nrrd (names and colours), what
// StudyRequest::madeSegmentsFile reads. Throws InputError when there are none, OutputError.
void writeMadeSegments(const std::string& path, const Study& study);

}  // namespace clearview::app
