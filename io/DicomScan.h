// Finding the DICOM series under a folder as they come from CDs and PACS exports: recursive,
// skipping what is not DICOM (a LICENSE or README among the slices, thumbnails, hidden files) and
// what DCMTK finds damaged, noting DICOMDIR index files, grouping the rest by patient, study and
// series with the metadata a series browser shows. Only files DCMTK parses cleanly ever reach
// GDCM's decoder (Debian's GDCM aborts the program on some damaged files).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace cv::io {

struct SeriesEntry {
    std::string uid;
    std::string modality;
    std::string description;
    std::string seriesNumber;
    std::string patientName, patientId;  // patient data: shown in the window, never logged
    std::string studyUid, studyDate, studyDescription;
    std::string bodyPart, kernel;
    double sliceThicknessMm = 0;
    bool images = true;              // a volume to show: pixel data, and not a segmentation
    bool segmentation = false;       // a DICOM Segmentation (labels for the series it references)
    int files = 0;
    std::vector<std::string> paths;  // the series' files, as found
    // Files of this series that DCMTK found damaged ("file: reason"): the series must not be shown
    // as if complete, so reading it is refused.
    std::vector<std::string> damaged;
};

struct FolderScan {
    std::vector<SeriesEntry> series;  // by patient, study (date), series number
    int dicomFiles = 0;
    int skippedFiles = 0;                      // not DICOM, or damaged beyond telling their series
    std::vector<std::string> skippedExamples;  // the first few, with the reason
    int dicomdirs = 0;                         // DICOMDIR index files seen (not images themselves)
    // "" when nothing was skipped; else how many files were skipped and examples.
    std::string notice(const std::string& folder) const;
};

// Throws InputError if the folder is missing. Progress: called with the fraction of files read;
// returning false cancels (cv::Cancelled).
FolderScan scanDicomFolder(const std::string& folder, const std::function<bool(double)>& progress = {});

}  // namespace cv::io
