// Loading a DICOM file through DCMTK, for io/ only. Every file is first probed (io/DicomProbe.h):
// only regular, readable files whose element structure holds together reach DCMTK, so a FIFO never
// blocks and a huge file of zeros is not parsed for minutes. DCMTK 3.6.7 can throw C++ exceptions
// on some damaged files (std::out_of_range from a mangled directory record, found by fuzzing); here
// they become a failed condition like any other damage, so one bad file never ends a folder scan.
#pragma once

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <exception>
#include <string>

#include "io/DicomProbe.h"

namespace clearview::io {

// What went wrong with a file, in words, without its name: "not DICOM", "cannot be read: permission
// denied", "damaged DICOM file (...)".
inline std::string loadFailure(const DicomProbe& probe, const OFCondition& condition) {
    switch (probe.kind) {
        case DicomProbe::Kind::Dicom:
            return std::string("damaged DICOM file (") + condition.text() + ")";
        case DicomProbe::Kind::Damaged:
            return "damaged DICOM file (" + probe.reason + ")";
        default:
            return probe.reason;
    }
}

// For a file probeDicomFile() has just found to be DICOM.
inline OFCondition loadProbedDicomFile(DcmFileFormat& file, const std::string& path,
                                       Uint32 maxReadLength = DCM_MaxReadLength,
                                       E_FileReadMode mode = ERM_autoDetect) {
    try {
        return file.loadFile(path.c_str(), EXS_Unknown, EGL_noChange, maxReadLength, mode);
    } catch (const std::exception& e) {
        return makeOFCondition(OFM_dcmdata, 1000, OF_error,
                               (std::string("DCMTK failed: ") + e.what()).c_str());
    }
}

// `probeOut` receives what the probe found (also when the load fails there).
inline OFCondition loadDicomFile(DcmFileFormat& file, const std::string& path,
                                 Uint32 maxReadLength = DCM_MaxReadLength,
                                 E_FileReadMode mode = ERM_autoDetect,
                                 DicomProbe* probeOut = nullptr) {
    const DicomProbe probe = probeDicomFile(path);
    if (probeOut)
        *probeOut = probe;
    if (!probe.ok())
        return makeOFCondition(OFM_dcmdata, 1001, OF_error, probe.reason.c_str());
    return loadProbedDicomFile(file, path, maxReadLength, mode);
}

}  // namespace clearview::io
