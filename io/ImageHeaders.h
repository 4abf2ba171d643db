// Our own parsers of the headers of NIfTI-1 (.nii, .nii.gz), MetaImage (.mha, .mhd) and VTK XML
// image (.vti) files: they check everything a header declares (dimensions, voxel type, spacing,
// where the data lies and in which files) before any voxel is read, and describe the data for
// io/VoxelData.h to decode. Pure functions of the header bytes (no file access, no ITK or VTK):
// they are what the fuzzing targets exercise. Every problem is an InputError naming `path`.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/VoxelData.h"
#include "core/Math.h"

namespace clearview::io {

// ---- Orientation ---------------------------------------------------------------------------

// The notice for a file that places its voxels in no patient frame (`why`: "its NIfTI qform and
// sform codes are both 0"), read with its axes taken as L, P, S (Volume::orientationKnown):
// "orientation unknown: assumed the file's axes run to the patient's left, posterior and superior
// (LPS); orientation letters are not drawn (PATH: WHY)".
std::string orientationUnknown(const std::string& path, const std::string& why);

// ---- NIfTI-1 -------------------------------------------------------------------------------

inline constexpr std::size_t kNiftiHeaderBytes = 348;
inline constexpr std::uint64_t kMaxNiftiExtensionBytes = std::uint64_t(64) << 20;

struct NiftiPlacement {
    int code = 0;  // NIFTI_XFORM_*: 0 = none
    Mat3 matrix;   // index -> LPS mm (spacing included)
    Vec3 offset;   // LPS mm of voxel (0, 0, 0)
};

struct NiftiHeader {
    VoxelData data;  // one part: `path` from vox_offset (compressed for .nii.gz)
    std::array<double, 3> pixdim{1, 1, 1};
    NiftiPlacement qform, sform;
    double unitMm = 1;  // the file's spatial unit in mm (xyzt_units)
};

// `bytes`: at least the first 348 bytes of the (decompressed) file. `compressed`: a .nii.gz.
// Refuses: not NIfTI-1 (or NIfTI-2, a header/image pair), dimensions that are not positive, 4-D
// and larger images with more than one volume, RGB, complex and other voxel types that are not
// one scalar, a voxel size that is zero or not a number, a data offset that is not a byte offset
// (or, compressed, leaves more than 64 MB of header extensions).
NiftiHeader parseNiftiHeader(const std::string& bytes, const std::string& path, bool compressed);

// The largest distance (mm) between where the sform and the qform put the grid's corner voxels;
// 0 when the file does not give both.
double niftiPlacementDisagreementMm(const NiftiHeader& h);

// ---- MetaImage -----------------------------------------------------------------------------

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

// ---- VTK XML image -------------------------------------------------------------------------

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

// Standard base64 (whitespace skipped; '=' padding may end any group of four, as VTK writes a
// header and its data as two encodings). Throws InputError naming `path` for other characters.
std::string decodeBase64(const char* text, std::size_t n, const std::string& path);

}  // namespace clearview::io
