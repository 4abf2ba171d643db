// A study's segments (from its label map and made in ClearView) written for other programs, on the
// volume's grid: --save-segments as a 3D Slicer segmentation (.seg.nrrd, names and colours;
// app/common/SegmentSidecar.h) and --export-seg as a DICOM Segmentation in the source study
// (io/DicomSegWriter.h), each segment with the DICOM codes its name has in the anatomical table
// (resources/segment-colors/anatomy-codes.tsv). Both read back through --labels with the same
// voxels. Written to the temporary path of an output (app/common/OutputPolicy.h).
#pragma once

#include <string>

#include "app/common/Study.h"
#include "io/DicomSegWriter.h"

namespace clearview::app {

// The codes of a segment's name: the anatomical table's where it knows the structure ("liver",
// "Kidney left", "aorta"), its generic words (bone, vessel, tumour, lesion, tissue), else
// Tissue / Tissue (3D Slicer's default for a new segment).
struct SegmentCodes {
    io::CodedConcept category, type;
    std::optional<io::CodedConcept> modifier;
    bool known = false;  // from the table
};
SegmentCodes segmentCodes(const std::string& name);

// --save-segments. Throws InputError when the study has no segments, OutputError.
void saveStudySegments(const std::string& path, const Study& study);

// --export-seg: every segment that holds a voxel. Returns a notice for the user (empty when there
// is none). Throws InputError when the study is no DICOM series, has no segments, or its volume
// is not on the series' own slices; OutputError.
std::string exportStudySegmentation(const std::string& path, const Study& study);

}  // namespace clearview::app
