// Our own NRRD header parser and reader. Every NRRD header is checked here before ITK sees it, and
// the voxels of raw and gzip files are always decoded here (io/VoxelData.h: sized against the
// volume budget first, data files only beside the header); the geometry is ours when ITK's NrrdIO
// refuses a header that is common in the wild (e.g. "spacings" given together with "space", as in
// the classic headsq quarter.nhdr). Attached and detached headers, single, listed or numbered
// data files.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/Volume.h"
#include "io/VoxelData.h"

namespace clearview::io {

struct NrrdHeader {
    std::array<int, 3> sizes{0, 0, 0};  // the three space axes
    int layers = 1;    // a 4-D file's leading list axis (Slicer's segmentation layers), else 1
    std::string type;  // canonical: int8 uint8 int16 uint16 int32 uint32 float double
    bool bigEndian = false;
    std::string encoding;  // raw | gzip
    Vec3 spacing{1, 1, 1};
    Vec3 origin{0, 0, 0};
    Mat3 direction;
    bool rasSpace = false;         // "space: right-anterior-superior" / RAS
    std::string space;             // the "space" field as written, empty when absent
    bool spaceDirections = false;  // a "space directions" field gives the axes
    // Whether the header places its axes in the patient: a patient space (RAS, LAS, LPS, the
    // scanner's, with or without time) and space directions. Else they are taken as L, P, S.
    bool oriented() const;
    std::vector<std::string> dataFiles;  // empty: data follows the header in the same file
    std::size_t headerBytes = 0;         // where attached data starts
    long long byteSkip = 0;  // bytes skipped before the data (-1: the data end the file)
    long lineSkip = 0;       // lines skipped before the data
    std::map<std::string, std::string> keyValues;  // "key:=value" lines (Slicer's segment fields)
    int bytesPerVoxel() const;
};

// Parses the header text (up to the blank line). Throws InputError naming `path`. With
// anyEncoding, encodings this reader cannot decode (bzip2, ascii, hex) pass: used to check the
// geometry of headers that ITK will read, since ITK quietly takes 1 mm for a spacing it cannot
// parse.
NrrdHeader parseNrrdHeader(const std::string& text, const std::string& path,
                           bool anyEncoding = false);

// Reads just the header of a .nrrd or .nhdr file (a regular file; at most 16 MB of header) and
// checks its geometry fields and that every data file it names lies beside it and can be read.
// Throws InputError.
NrrdHeader checkNrrdGeometry(const std::string& path);

// The header's grid in LPS (RAS headers converted; the identity direction where the header is not
// oriented()).
Grid nrrdGrid(const NrrdHeader& h);

// The notice for a header that is not oriented() (io/ImageHeaders.h, orientationUnknown), or "".
std::string nrrdOrientationNotice(const NrrdHeader& h, const std::string& path);

// Where the header's voxels lie (data files resolved beside `path`, line and byte skips), for
// io/VoxelData.h. Throws InputError for encodings other than raw and gzip.
VoxelData nrrdVoxelData(const NrrdHeader& h, const std::string& path);

// Reads header and data; the result's grid is in LPS. The size is checked against the volume
// budget (io/VoxelData.h) before anything is allocated. Throws InputError (also for several
// layers, NaN or infinite voxels) or Cancelled.
Volume readNrrd(const std::string& path, std::size_t budgetBytes = 0,
                const std::function<bool(double)>& progress = {});

// A label NRRD of one or more layers (a 4-D Slicer .seg.nrrd: the list axis first): per layer the
// label values, all on `grid` (LPS); every value checked by io/LabelValues.h. Throws InputError.
struct NrrdLabelLayers {
    Grid grid;
    std::vector<std::vector<uint16_t>> layers;
    NrrdHeader header;
};
NrrdLabelLayers readNrrdLabelLayers(const std::string& path, std::size_t budgetBytes = 0,
                                    const std::function<bool(double)>& progress = {});

}  // namespace clearview::io
