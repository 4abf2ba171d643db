// Loading a DICOM file through DCMTK, for io/ only. DCMTK 3.6.7 can throw C++ exceptions on some
// damaged files (std::out_of_range from a mangled directory record, found by fuzzing); here they
// become a failed condition like any other damage, so one bad file never ends a folder scan.
#pragma once

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <exception>
#include <string>

namespace cv::io {

inline OFCondition loadDicomFile(DcmFileFormat& file, const std::string& path, Uint32 maxReadLength = DCM_MaxReadLength,
                                 E_FileReadMode mode = ERM_autoDetect) {
    try {
        return file.loadFile(path.c_str(), EXS_Unknown, EGL_noChange, maxReadLength, mode);
    } catch (const std::exception& e) {
        return makeOFCondition(OFM_dcmdata, 1000, OF_error, (std::string("DCMTK failed: ") + e.what()).c_str());
    }
}

}  // namespace cv::io
