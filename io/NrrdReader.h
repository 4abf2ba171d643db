// Our own reader for NRRD volumes that ITK's NrrdIO refuses though they are common in the wild
// (e.g. "spacings" given together with "space", as in the classic headsq quarter.nhdr). Handles
// attached and detached headers, raw and gzip encodings, single or numbered data files.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "io/data/Volume.h"

namespace cv::io {

struct NrrdHeader {
    std::array<int, 3> sizes{0, 0, 0};  // the three space axes
    int layers = 1;  // a 4-D file's leading list axis (Slicer's segmentation layers), else 1
    std::string type;  // canonical: int8 uint8 int16 uint16 int32 uint32 float double
    bool bigEndian = false;
    std::string encoding;  // raw | gzip
    Vec3 spacing{1, 1, 1};
    Vec3 origin{0, 0, 0};
    Mat3 direction;
    bool rasSpace = false;              // "space: right-anterior-superior" / RAS
    std::vector<std::string> dataFiles;  // empty: data follows the header in the same file
    std::size_t headerBytes = 0;         // where attached data starts
    std::map<std::string, std::string> keyValues;  // "key:=value" lines (Slicer's segment fields)
    int bytesPerVoxel() const;
};

// Parses the header text (up to the blank line). Throws InputError naming `path`. With
// anyEncoding, encodings this reader cannot decode (bzip2, ascii, hex) pass: used to check the
// geometry of headers that ITK will read, since ITK quietly takes 1 mm for a spacing it cannot parse.
NrrdHeader parseNrrdHeader(const std::string& text, const std::string& path, bool anyEncoding = false);

// Reads just the header of a .nrrd or .nhdr file and checks its geometry fields. Throws InputError.
NrrdHeader checkNrrdGeometry(const std::string& path);

// Reads header and data; the result's grid is in LPS. Throws InputError (also for several layers).
Volume readNrrd(const std::string& path);

// A label NRRD of one or more layers (a 4-D Slicer .seg.nrrd: the list axis first): per layer the
// voxel values (0..65535), all on `grid` (LPS). Throws InputError.
struct NrrdLabelLayers {
    Grid grid;
    std::vector<std::vector<uint16_t>> layers;
    NrrdHeader header;
};
NrrdLabelLayers readNrrdLabelLayers(const std::string& path);

}  // namespace cv::io
