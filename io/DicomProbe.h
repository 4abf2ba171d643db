// What a file is, decided before DCMTK or GDCM parse it: a regular file (FIFOs and devices are
// never opened, so nothing blocks), readable (the real reason when not: permission, a path too
// long for the system), and DICOM by a bounded walk over its data element headers (the 128-byte
// preamble and "DICM", or a raw data set that starts as one; then every element's tag and length
// against the file, values skipped unread). A 4 GB file of zeros is told apart in microseconds
// instead of being parsed element by element for minutes.
#pragma once

#include <cstdint>
#include <string>

namespace clearview::io {

struct DicomProbe {
    enum class Kind {
        Dicom,       // element structure holds together (DCMTK may still find damage in values)
        NotDicom,    // no DICOM structure at its start
        Damaged,     // starts as DICOM, then breaks (cut short, garbage, absurd lengths)
        Unreadable,  // cannot be opened or read: `reason` says why (permission, path length, ...)
        NotRegular,  // a FIFO, device, socket or folder: never opened
    };
    Kind kind = Kind::NotDicom;
    std::string reason;     // for all kinds but Dicom: what a user reads, without the file name
    std::string seriesUid;  // Series Instance UID, when it was seen before any damage
    std::string studyUid, sopUid;  // Study and SOP Instance UIDs, likewise
    uint64_t bytes = 0;            // the file's size
    bool ok() const { return kind == Kind::Dicom; }
};

DicomProbe probeDicomFile(const std::string& path);

// The reason an open() of `path` failed with `error` (errno), in words: "permission denied", "the
// path is 4200 characters long, more than this system opens (4095)", ...
std::string openFailure(const std::string& path, int error);

}  // namespace clearview::io
