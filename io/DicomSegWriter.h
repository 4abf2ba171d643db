// Segments as a DICOM Segmentation (binary, one segment a label) through DCMTK's dcmseg, for a
// PACS: in the source series' study (patient, study and frame of reference copied from its first
// slice; a new series and instance), every frame referencing the slice it was made on (Derivation
// Image and Source Image Sequences) and the whole series listed in the Referenced Series
// Sequence; each segment with its label, recommended colour (CIELab), property category and type
// codes and algorithm. Frames only where a segment has voxels. Read back by io/DicomSeg.h with the
// same voxels.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/LabelMap.h"

namespace clearview::io {

// A coded concept: scheme ("SCT", "DCM"), code value, meaning.
struct CodedConcept {
    std::string scheme, value, meaning;
};

enum class SegmentAlgorithm { Automatic, SemiAutomatic, Manual };

struct SegSegment {
    int value = 0;            // the label value in the map (any layer)
    std::string label;        // Segment Label (at most 64 characters kept)
    std::string description;  // Segment Description ("" for none; at most 64 kept)
    std::array<uint8_t, 3> color{255, 255, 255};  // sRGB, written as CIELab
    CodedConcept category, type;
    std::optional<CodedConcept> typeModifier;  // a side: "Left", "Right"
    SegmentAlgorithm algorithm = SegmentAlgorithm::SemiAutomatic;
    std::string algorithmName;  // required unless Manual (at most 64 kept)
};

struct SegDescription {
    std::string seriesDescription = "ClearView segments";
    int seriesNumber = 9100;  // numbered apart from the study's own series and captures
};

// Writes `map` (on the grid of the series of `sourceFiles`, the files Volume::study.files lists)
// to `path`, atomically. Every segment must have a voxel, and every slice a frame is written for
// must be one of the series' own (InputError otherwise, e.g. for a volume resampled to correct a
// tilt or reduced to fit the GPU: its planes are no slices of the series). Returns a notice, empty
// when there is nothing to say: a source without Study Instance UID gives the segmentation a new
// one, and the notice says so. Throws InputError for sources that cannot be read, OutputError when
// the file cannot be written (or exists and !overwrite).
std::string writeDicomSegmentation(const std::string& path, const LabelMap& map,
                                   const std::vector<SegSegment>& segments,
                                   const std::vector<std::string>& sourceFiles,
                                   const SegDescription& description, bool overwrite);

}  // namespace clearview::io
