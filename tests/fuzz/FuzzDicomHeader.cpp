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
    const std::string file = cv::fuzz::writeInput(data, size, ".dcm");
    try {
        (void)cv::io::checkSliceFile(file);
    } catch (const cv::InputError&) {
    }
    (void)cv::io::dicomTransferSyntax(file);
    const auto p = cv::io::readPlacement(file);
    if (!p)
        return 0;
    // Spacing from the fuzzed bytes' tail, so that distances of every size are tried.
    double spacing = 1;
    if (size >= 8)
        std::memcpy(&spacing, data + size - 8, 8);
    std::vector<cv::io::SlicePlacement> slices;
    const cv::Vec3 n = cv::normalize(cv::cross(p->rowDirection, p->colDirection));
    for (int k : {2, 0, 1}) {
        cv::io::SlicePlacement s = *p;
        s.position = p->position + n * (spacing * k);
        slices.push_back(s);
    }
    cv::fuzz::assembleTinySeries(slices, 3, 2, 7);
    return 0;
}
