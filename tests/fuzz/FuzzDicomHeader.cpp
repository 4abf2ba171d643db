// libFuzzer target: a DICOM slice's header as the series assembly sees it: our checks of the pixel
// module and the slice placement on the file, then three slices placed from its tags (shifted along
// their normal by its own slice spacing) through sorting, survey and resampling.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz/AssembleSlices.h"
#include "fuzz/DicomFuzzFile.h"
#include "io/DicomHeaders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    const std::string file = clearview::fuzz::writeInput(data, size, ".dcm");
    try {
        (void)clearview::io::checkSliceFile(file);
    } catch (const clearview::InputError&) {
    }
    (void)clearview::io::dicomTransferSyntax(file);
    const auto p = clearview::io::readPlacement(file);
    if (!p)
        return 0;
    // Spacing from the fuzzed bytes' tail, so that distances of every size are tried.
    double spacing = 1;
    if (size >= 8)
        std::memcpy(&spacing, data + size - 8, 8);
    std::vector<clearview::io::SlicePlacement> slices;
    const clearview::Vec3 n =
        clearview::normalize(clearview::cross(p->rowDirection, p->colDirection));
    for (int k : {2, 0, 1}) {
        clearview::io::SlicePlacement s = *p;
        s.position = p->position + n * (spacing * k);
        slices.push_back(s);
    }
    clearview::fuzz::assembleTinySeries(slices, 3, 2, 7);
    return 0;
}
