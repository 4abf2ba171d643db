// What one DICOM slice's header says, checked before any decoder sees its pixels: the pixel module
// against the pixel data, and the slice's placement in the patient (LPS). DCMTK stays behind this
// header (its types are only named); the dataset forms let the fuzzers feed parsed bytes.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "io/SliceGeometry.h"

class DcmDataset;

namespace cv::io {

struct PixelModule {
    uint16_t rows = 0, columns = 0;
};

// Refuses (InputError naming `file`) a slice whose pixel module cannot be what its pixel data
// holds: no rows or columns, unsupported bits or samples, non-positive spacing, truncated native
// pixel data, 12-bit JPEG this build cannot decode (GDCM asserts on some such contradictions).
PixelModule checkSlice(DcmDataset& dataset, const std::string& file);
PixelModule checkSliceFile(const std::string& file);  // also refuses a damaged file

// The geometry tags of one slice; empty when a tag is missing or invalid (ITK's geometry stands).
std::optional<SlicePlacement> placementOf(DcmDataset& dataset);
std::optional<SlicePlacement> readPlacement(const std::string& file);

// The transfer syntax's name when `file` is a DICOM file with pixel data, else empty.
std::string dicomTransferSyntax(const std::string& file);

}  // namespace cv::io
