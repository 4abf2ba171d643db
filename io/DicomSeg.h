// DICOM Segmentation objects (binary and fractional) read through DCMTK's dcmseg into a LabelMap:
// segment numbers become label values, names come from Segment Label, colours from the recommended
// CIELab display values; frames go to their slices by their Image Position (Patient), so sparse
// objects (frames only where a segment is) land where they belong; segments that overlap go to
// further layers of the map (LabelMap::moreLayers) and stay separate segments.
#pragma once

#include <array>
#include <string>

#include "core/LabelMap.h"
#include "io/DicomHeaders.h"

class DcmDataset;

namespace clearview::io {

// Whether `path` is a DICOM file whose SOP class is a Segmentation Storage, binary/fractional or
// label map (reads the meta header only).
bool isDicomSegmentation(const std::string& path);

// The SeriesInstanceUID the segmentation was made on (its Referenced Series Sequence), or empty.
std::string referencedSeriesUid(const std::string& path);

// Throws InputError naming the file and the problem (not a SEG, an unsupported type, frames that
// do not form a grid, pixel data shorter than the header claims, a fractional SEG whose maximum
// is 0, a segment number defined twice, a frame of an undefined segment, ...). Segment numbers are
// the label values (gaps kept), each with its own name. The frames, the label grid and its overlap
// layers are sized against the volume budget (`budgetBytes`, 0 for the default: io/VoxelData.h,
// checkReadAllowance) before anything is allocated; a failed allocation is "not enough memory".
LabelMap readDicomSegmentation(const std::string& path, std::size_t budgetBytes = 0);
// The same from a parsed dataset (the fuzzer's way in); `path` names it in messages.
LabelMap readDicomSegmentation(DcmDataset& dataset, const std::string& path,
                               std::size_t budgetBytes = 0);

// DICOM's CIELab (each of L*, a*, b* scaled to 0..65535; D65) as 8-bit sRGB.
std::array<uint8_t, 3> dicomLabToRgb(uint16_t L, uint16_t a, uint16_t b);

}  // namespace clearview::io
