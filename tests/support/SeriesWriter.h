// A DICOM CT series written at test time from a volume: one file a slice (k), with the volume's
// geometry as Image Position and Orientation (Patient), stored values = (value - intercept) /
// slope as signed 16-bit. For tests that need a real body as DICOM where ../shared holds it in
// another form (the LIDC chest is a MetaImage of bytes), and series with slices taken out.
#pragma once

#include <filesystem>
#include <set>

#include "core/Volume.h"

namespace clearview::test {

struct SeriesOptions {
    double slope = 1, intercept = 0;  // Rescale Slope and Intercept written
    std::set<int> leaveOut;           // slice indices (k) not written
};

// Writes slice k of `volume` to folder/slice-NNNN.dcm (the folder is made); the values as they
// are, which with slope and intercept become value * slope + intercept in the reader's HU.
void writeCtSeries(const Volume& volume, const std::filesystem::path& folder,
                   const SeriesOptions& options = {});
// writeCtSeries once per test output folder: a folder whose marker (folder + ".written") exists
// was written whole before, by an earlier test or run, and is used as it is. Returns the folder.
std::filesystem::path writeCtSeriesOnce(const Volume& volume, const std::filesystem::path& folder,
                                        const SeriesOptions& options = {});

}  // namespace clearview::test
