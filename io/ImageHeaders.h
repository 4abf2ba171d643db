// What our own parsers of volume file headers share (io/NiftiHeader.h, io/MetaImageHeader.h,
// io/VtiHeader.h; the NRRD reader's orientation notice too). The parsers check everything a
// header declares (dimensions, voxel type, spacing, where the data lies and in which files)
// before any voxel is read, and describe the data for io/VoxelData.h to decode. They are pure
// functions of the header bytes (no file access, no ITK or VTK): what the fuzzing targets
// exercise. Every problem is an InputError naming the file.
#pragma once

#include <string>
#include <vector>

namespace clearview::io {

// The notice for a file that places its voxels in no patient frame (`why`: "its NIfTI qform and
// sform codes are both 0"), read with its axes taken as L, P, S (Volume::orientationKnown):
// "orientation unknown: assumed the file's axes run to the patient's left, posterior and superior
// (LPS); orientation letters are not drawn (PATH: WHY)".
std::string orientationUnknown(const std::string& path, const std::string& why);

// The printable start of a value from a header (at most 60 characters), for messages.
std::string shownValue(const std::string& s);

// Whitespace-separated numbers; NaN for a token that is not one (at most 1000).
std::vector<double> numbersIn(const std::string& s);

}  // namespace clearview::io
