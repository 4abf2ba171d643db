// A rendered image as a DICOM Secondary Capture in the source study: patient and study copied
// from the study's first slice (a new study UID where it has none), new series and instance UIDs,
// RGB 8-bit. Written atomically.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace clearview::io {

struct CaptureImage {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;  // top row first, 3 bytes a pixel
};

// `sourceFile`: a DICOM file of the study the image was made from. Throws InputError when it
// cannot be read, OutputError when the capture cannot be written (or exists and !overwrite).
// Returns a notice for the user, empty when there is nothing to say: a source without Study
// Instance UID (anonymised data) gives the capture a newly generated one, and the notice says so.
// What a report's header says of the series beyond io's StudyInfo (which has its Series Number),
// read from one of its files (its header only). Empty strings where the file has no such tag or
// cannot be read.
struct SeriesHeader {
    std::string studyTime, institution, bodyPart;
};
SeriesHeader readSeriesHeader(const std::string& sourceFile);

// What the capture says of itself.
struct CaptureDescription {
    std::string seriesDescription = "ClearView";  // the view (LO: at most 64 characters kept)
    // Every reconstruction the image shows (ST: at most 1024 characters kept), e.g. "gantry tilt
    // of 18.5 degrees corrected; no data between 19.4 and 110.4 mm".
    std::string derivationDescription;
    int seriesNumber = 9001;  // one series of one image per export, numbered apart in the study
    bool burnedInAnnotation = false;  // patient data drawn into the pixels
};

std::string writeSecondaryCapture(const std::string& path, const CaptureImage& image,
                                  const std::string& sourceFile,
                                  const CaptureDescription& description, bool overwrite);

}  // namespace clearview::io
