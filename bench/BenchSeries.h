// DICOM series the benchmarks write at benchmark time from the Philips phantom's 28 slices
// (../shared/data/ct/philips-phantom-5mm): each slice a copy of one of the phantom's (pixels and
// tags) with its own position, instance number and UIDs, so that the result is one regular
// 512x512 series of any length.
#pragma once

#include <filesystem>
#include <string>

namespace clearview::bench {

struct PhantomSeries {
    int slices = 141;
    double sliceMm = 1;   // spacing and thickness
    double firstZ = 600;  // the first slice's z in mm
    // false: slice k copies the phantom's slice k mod 28 (the phantom repeated);
    // true: slice k copies slice k * 28 / slices (the phantom stretched along z).
    bool stretch = false;
};

// Writes the series into `dir` (IM00000.dcm, ...) unless a "done" file there says an earlier run
// wrote it whole. Returns true when it wrote it. Throws std::runtime_error naming the file when
// the phantom cannot be read or a slice cannot be written.
bool writePhantomSeries(const std::filesystem::path& dir, const std::string& sharedData,
                        const PhantomSeries& plan);

}  // namespace clearview::bench
