// Our parser of MetaImage headers (.mha, .mhd): io/ImageHeaders.h says what the parsers share.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/Math.h"
#include "io/VoxelData.h"

namespace clearview::io {

struct MetaImageHeader {
    VoxelData data;      // parts' files as the header names them (not yet resolved)
    bool local = false;  // ElementDataFile = LOCAL: the data follow the header in this file
    std::uint64_t headerBytes = 0;  // where LOCAL data start
    std::array<double, 3> spacing{1, 1, 1};
    bool oriented = false;  // a TransformMatrix (or its synonyms Rotation, Orientation) is given
};

// `text`: the start of the file, at least up to the ElementDataFile line (and its list of files).
// Refuses: NDims other than 2 or 3 (or more with sizes of 1), sizes that are not positive
// integers, spacing that is zero, negative or not a number, several channels (colour, vectors),
// unknown or text (BinaryData = False) data, compressed lists of files, more than 100000 files.
MetaImageHeader parseMetaImageHeader(const std::string& text, const std::string& path);

}  // namespace clearview::io
