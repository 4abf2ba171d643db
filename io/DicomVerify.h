// Whether a DICOM file is one whole instance, as the study store checks each file before it takes
// it (docs/CLI.md, "The study store"): read to its end (io/DicomProbe.h walks every element
// against the file, then DCMTK parses it), an image's pixel data present and as long as its Rows,
// Columns, frames, samples and bits say, and compressed pixel data decoded frame by frame: JPEG,
// JPEG-LS and RLE through DCMTK's decoders, JPEG 2000 through GDCM (the decoder the readers use;
// DCMTK as packaged has none), every code stream first checked against the image's size (Debian's
// GDCM asserts otherwise) and to end with its end marker (libjpeg decodes a cut stream without
// complaint). Compressions no decoder here handles (1-bit RLE segmentations, HTJ2K, video) are
// checked for their fragments only.
#pragma once

#include <functional>
#include <string>

#include "io/DicomProbe.h"
#include "io/SeriesSummary.h"

namespace clearview::io {

// What files an instance in the study store, as its header says (empty where it says nothing).
struct InstanceHeader {
    std::string studyUid, sopUid, sopClassUid;
    SeriesSummary series;                // the series it belongs to (io/SeriesSummary.h)
    std::string patientId, patientName;  // patient data: indexed, never logged
    std::string studyDate, accession, studyDescription;
    bool directory = false;  // a DICOMDIR (Media Storage Directory), an index and not an instance
};

// A DICOM UID (PS3.5 section 9.1) that can become a file name or a URL path segment: digits and
// dots, 1 to 64 characters, no empty component (so never ".", "..", nor a leading or trailing
// dot). Components with a leading zero are let through: archives send them.
bool isDicomUid(const std::string& uid);

// The header of a DICOM file, read up to its pixel data; empty fields unless io/DicomProbe.h finds
// it whole DICOM (`probe` receives what it found) and DCMTK parses its header.
InstanceHeader readInstanceHeader(const std::string& path, DicomProbe* probe = nullptr);

// How a message names the file, given what its header says (fields may be empty when the file
// cannot be parsed): "the archive X: instance UID of study UID", the user's own file, ...
using InstanceName = std::function<std::string(const InstanceHeader&)>;

// Reads the whole of `path` as above. Returns its header; throws InputError "NAME: what is wrong"
// (not DICOM, cut short, pixel data missing or short, a code stream of another size or cut, a
// frame that does not decode) with `name` naming the file.
InstanceHeader verifyDicomInstance(const std::string& path, const InstanceName& name);

}  // namespace clearview::io
