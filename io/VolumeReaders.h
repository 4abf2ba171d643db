// Reading CT studies and label maps into our own types (io/data). ITK (DICOM through GDCM, NIfTI,
// NRRD, MetaImage), DCMTK (DICOM metadata) and VTK (.vti) stay behind this header; every failure
// comes out as cv::InputError naming the file and the problem.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "io/DicomScan.h"
#include "io/data/LabelMap.h"
#include "io/data/Volume.h"

namespace cv::io {

// Called with the fraction done (0..1); returning false cancels (cv::Cancelled is thrown).
using Progress = std::function<bool(double fraction)>;


// Every DICOM image series under `folder` (io/DicomScan.h), in a stable order. Throws InputError if
// the folder is missing or holds no image series.
std::vector<SeriesEntry> listDicomSeries(const std::string& folder);

// Picks a series: `selector` is a SeriesInstanceUID, a 1-based number into listDicomSeries(), or
// empty for the CT series with the most slices (any modality if there is no CT).
// `choice` receives a sentence saying which series was taken and why.
std::size_t chooseSeries(const std::vector<SeriesEntry>& series, const std::string& selector,
                         std::string& choice);

// Reads one DICOM series as HU (int16) with its LPS geometry and study metadata.
Volume readDicomSeries(const std::string& folder, const std::string& selector,
                       const Progress& progress = {}, std::string* choice = nullptr);

// NIfTI (.nii, .nii.gz), NRRD (.nrrd, .nhdr), MetaImage (.mha, .mhd) or VTK XML image (.vti).
Volume readVolumeFile(const std::string& path, const Progress& progress = {});

// A label map (NIfTI, NRRD, MetaImage; a DICOM Segmentation, io/DicomSeg.h); segments named
// "label N" until names are applied (a SEG and a Slicer .seg.nrrd carry their own).
LabelMap readLabelMap(const std::string& path, const Progress& progress = {});

// Names from a TSV of `label<TAB>name` lines (a header line and # comments are skipped).
void applyLabelNames(LabelMap& labels, const std::string& tsvPath);

// The largest volume we accept, in voxels, checked from headers before anything is allocated.
constexpr std::size_t kMaxVoxels = std::size_t(1) << 31;

}  // namespace cv::io
