// What one DICOM slice's header says, checked before any decoder sees its pixels: the pixel module
// against the pixel data (native: its length; compressed: the size the JPEG, JPEG-LS or JPEG 2000
// code stream itself declares, and what RLE data can hold), the decoded size against the volume
// budget, and the slice's placement in the patient (LPS). DCMTK stays behind this header (its
// types are only named); the dataset forms let the fuzzers feed parsed bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/SliceGeometry.h"

class DcmDataset;

namespace clearview::io {

// The most one file's decoded pixels may take when the caller names no limit: twice the default
// volume budget of 2 GB (io/VoxelData.h: a read holds at most twice the budget at once).
constexpr std::size_t kDefaultMaxDecodedBytes = std::size_t(4) << 30;

struct PixelModule {
    uint16_t rows = 0, columns = 0;
    uint32_t frames = 1;
    std::size_t decodedBytes() const {
        return std::size_t(rows) * columns * frames * sizeof(int16_t);
    }
};

// Refuses (InputError naming `file`) a slice whose pixel module cannot be what its pixel data
// holds: no rows or columns, unsupported bits or samples, non-positive spacing, truncated native
// pixel data, a compressed image whose code stream is another size than Rows x Columns (GDCM
// asserts or allocates what the header claims), 12-bit JPEG this build cannot decode, or more
// decoded bytes (as 16-bit voxels) than `maxDecodedBytes`.
PixelModule checkSlice(DcmDataset& dataset, const std::string& file,
                       std::size_t maxDecodedBytes = kDefaultMaxDecodedBytes);
PixelModule checkSliceFile(
    const std::string& file,
    std::size_t maxDecodedBytes = kDefaultMaxDecodedBytes);  // also refuses a damaged file

// The compressed-pixel part of checkSlice() for any image (colour, 1-bit): refuses (InputError
// naming `file`) pixel data without a fragment, a JPEG, JPEG-LS or JPEG 2000 code stream of
// another size than Columns x Rows, RLE data whose segments do not fit `samples` x `bits` or that
// cannot hold the frames. Nothing for native pixel data.
void checkEncapsulatedPixels(DcmDataset& dataset, const PixelModule& m, unsigned bits,
                             unsigned samples, const std::string& file);
// Whether a fragment begins a JPEG, JPEG-LS or JPEG 2000 code stream (or a JP2 file): `head` is
// its first bytes.
bool startsCodeStream(const std::vector<uint8_t>& head);

// The geometry tags of one slice: Image Position and Orientation (Patient), Pixel Spacing.
struct PlacementTags {
    std::optional<SlicePlacement> placement;  // all present and valid (orientation orthonormalised)
    bool absent = false;                      // one of them is missing: the slice cannot be placed
    std::string problem;                      // present but invalid, or which is missing: in words
};
PlacementTags placementTagsOf(DcmDataset& dataset);
PlacementTags readPlacementTags(const std::string& file);

// The placement when every tag is present and valid, else empty.
std::optional<SlicePlacement> placementOf(DcmDataset& dataset);
std::optional<SlicePlacement> readPlacement(const std::string& file);

// The transfer syntax's name when `file` is a DICOM file with pixel data, else empty.
std::string dicomTransferSyntax(const std::string& file);

}  // namespace clearview::io
