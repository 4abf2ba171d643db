// Our parser of VTK XML image headers (.vti) and its data blocks (raw, base64, zlib):
// io/ImageHeaders.h says what the parsers share.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/Math.h"
#include "io/VoxelData.h"

namespace clearview::io {

struct VtiHeader {
    std::array<long long, 6> wholeExtent{};
    Vec3 origin, spacing{1, 1, 1};
    Mat3 direction;
    std::string scalars;            // the name of the array read
    std::string format;             // ascii | binary | appended
    std::string appendedEncoding;   // raw | base64 (appended data only)
    std::uint64_t arrayOffset = 0;  // appended: offset of the array from the data's start
    std::uint64_t textBegin = 0, textEnd = 0;  // ascii / binary: the element's text in the file
    std::uint64_t appendedBegin = 0;           // appended: the byte after '_'
    VoxelType type = VoxelType::UInt8;
    bool bigEndian = false;
    bool header64 = false;    // header_type UInt64 (else UInt32)
    bool compressed = false;  // vtkZLibDataCompressor
    bool directionGiven =
        false;  // the ImageData has a Direction (VTK 9); else its axes are x, y, z
    std::array<std::size_t, 3> dims() const {
        return {std::size_t(wholeExtent[1] - wholeExtent[0] + 1),
                std::size_t(wholeExtent[3] - wholeExtent[2] + 1),
                std::size_t(wholeExtent[5] - wholeExtent[4] + 1)};
    }
};

// `xml`: the file up to its appended data (or the whole file). Refuses: not an ImageData file,
// extents that are empty or absurd, several pieces, no scalar array, several components, LZ4 or
// LZMA compression, unknown types or formats.
VtiHeader parseVtiHeader(const std::string& xml, const std::string& path);

// The data of the header's scalar array, reading block headers from `file` (the whole file's
// bytes for ascii/binary/base64 data, else only what is needed is read from `path`): every block
// size checked against the file's size and the array's declared size. Throws InputError.
VoxelData vtiVoxelData(const VtiHeader& h, const std::string& path, std::uint64_t fileSize,
                       const std::shared_ptr<const std::string>& fileBytes);

}  // namespace clearview::io
