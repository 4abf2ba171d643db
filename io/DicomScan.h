// Finding the DICOM series under a folder as they come from CDs and PACS exports: recursive,
// skipping what is not DICOM (a LICENSE or README among the slices, thumbnails, hidden files, a
// huge file of zeros: io/DicomProbe.h decides before DCMTK parses), what cannot be read (with the
// real reason), FIFOs and devices (never opened) and what DCMTK finds damaged, noting DICOMDIR
// index files, grouping the rest by patient, study and series (a series UID that several studies
// or frames of reference share is split by them) with the metadata a series browser shows. Only
// files DCMTK parses cleanly ever reach GDCM's decoder (Debian's GDCM aborts on some damaged
// files). Subfolders at paths longer than the system opens are not searched, but looked into to
// say how many DICOM files lie there and where (FolderScan::tooDeep).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/Progress.h"
#include "io/SeriesSummary.h"

namespace clearview::io {

// A series as a folder scan finds it: its summary (a SeriesSummary, io/SeriesSummary.h says why
// derived) and what the files say of its patient, study and acquisition.
struct SeriesEntry : SeriesSummary {
    std::string patientName, patientId;  // patient data: shown in the window, never logged
    std::string studyUid, studyDate, studyDescription;
    std::string frameOfReferenceUid;
    std::string bodyPart, kernel;
    double sliceThicknessMm = 0;
    bool images = true;         // a volume to show: pixel data, and not a segmentation
    bool segmentation = false;  // a DICOM Segmentation (labels for the series it references)
    int files = 0;
    std::vector<std::string> paths;  // the series' files, as found
    // Files of this series that DCMTK found damaged ("file: reason"): the series must not be shown
    // as if complete, so reading it is refused.
    std::vector<std::string> damaged;
    // What a reader should be told: files that were copies of others (one SOP Instance UID, read
    // once), a Series Instance UID shared by several studies or frames of reference (bad
    // anonymisers do this), which are then kept apart as separate series, never merged.
    std::vector<std::string> notices;
    int sharedUid = 1;  // how many series here carry this series' UID (more than 1: split)
};

// Subfolders at paths longer than the system opens (PATH_MAX): their files cannot be read by path,
// so they are not searched for series; they are looked into (relative to their parents) only to
// say how many DICOM files lie there, and where.
struct TooDeep {
    int folders = 0;               // such subfolders (each counted among the skipped files)
    int depth = 0;                 // how many levels below the folder the search went
    int dicomFiles = 0;            // files in them that start as DICOM ("DICM" after the preamble)
    std::string firstDicomFolder;  // the first folder holding any (its whole path)
    int firstDicomDepth = 0;       // its level below the folder
};

struct FolderScan {
    std::vector<SeriesEntry> series;  // by patient, study (date), series number
    int dicomFiles = 0;
    int skippedFiles = 0;     // not DICOM, damaged beyond telling their series, unreadable
    int unreadableFiles = 0;  // of those: unreadable, FIFOs, devices (never opened)
    std::vector<std::string> skippedExamples;  // the first few, with the reason
    int dicomdirs = 0;                         // DICOMDIR index files seen (not images themselves)
    TooDeep tooDeep;
    // "" when nothing was skipped; else how many files were skipped and examples, and first where
    // DICOM files lie too deep to be read (how deep the search went, and where they are).
    std::string notice(const std::string& folder) const;
};

// Throws InputError if the folder is missing. `progress`: the fraction of files read.
FolderScan scanDicomFolder(const std::string& folder, const Progress& progress = {});

}  // namespace clearview::io
