// Reading CT studies and label maps into our own types (core). ITK (DICOM through GDCM, NIfTI,
// NRRD, MetaImage), DCMTK (DICOM metadata) and VTK (.vti) stay behind this header; every failure
// comes out as clearview::InputError naming the file and the problem.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/LabelMap.h"
#include "core/Progress.h"
#include "core/Volume.h"
#include "io/DicomScan.h"
#include "io/DicomSeries.h"

namespace clearview::io {

// DICOM series (listDicomSeries, chooseSeries, readDicomSeries): io/DicomSeries.h.

// NIfTI (.nii, .nii.gz), NRRD (.nrrd, .nhdr), MetaImage (.mha, .mhd) or VTK XML image (.vti);
// a single DICOM file. Only regular files are read (core/BoundedFile.h); the header is checked
// by our own parser (io/ImageHeaders.h) and the image's size against twice the volume budget
// (`budgetBytes`, 0 for the default: io/VoxelData.h) before anything is allocated; the voxels are
// decoded by io/VoxelData.h (never zero-filled: data that end early are refused, compressed data
// that cannot hold what the header declares before anything is allocated). NaN or infinite
// voxels are refused; values beyond 16 bits are clipped with a warning, as is a NIfTI whose sform
// and qform disagree. A file that gives no orientation (NIfTI qform and sform codes 0, a NRRD
// without a patient space or space directions, a MetaImage without TransformMatrix, a .vti
// without Direction, a DICOM image without Image Orientation) is read with its axes taken as L, P,
// S: Volume::orientationKnown is false and a warning starting "orientation unknown: assumed"
// (io/ImageHeaders.h, orientationUnknown) says so. Throws InputError naming the file (also "not
// enough memory to read FILE (N MB needed)"), or Cancelled. `onGrid`, when given, learns the grid
// once the header is checked and before the voxels are decoded (a renderer may allocate the
// volume's texture meanwhile); files that ITK reads call it after the read.
Volume readVolumeFile(const std::string& path, const Progress& progress = {},
                      std::size_t budgetBytes = 0,
                      const std::function<void(const Grid&)>& onGrid = {});

// A label map (NIfTI, NRRD, Slicer .seg.nrrd, MetaImage; a DICOM Segmentation, io/DicomSeg.h),
// read as readVolumeFile() reads volumes; every value must be a label value (io/LabelValues.h:
// NaN, negative, fractional or larger values, and CTs given as label maps, are refused naming the
// value). Segments are named "label N" until names are applied (a SEG and a Slicer .seg.nrrd
// carry their own: io/SlicerSegments.h). LabelMap::orientationKnown as for volumes.
LabelMap readLabelMap(const std::string& path, const Progress& progress = {},
                      std::size_t budgetBytes = 0);

// Names from a TSV of `label<TAB>name` lines (io/LabelValues.h: parseLabelNames; at most 16 MB, a
// regular file). Throws InputError naming the file and line.
void applyLabelNames(LabelMap& labels, const std::string& tsvPath);

// The largest volume we accept, in voxels, checked from headers before anything is allocated.
constexpr std::size_t kMaxVoxels = std::size_t(1) << 31;

}  // namespace clearview::io
