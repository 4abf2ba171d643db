// libFuzzer target: DICOM Segmentation import (io/DicomSeg.cpp through DCMTK's dcmseg), from a file
// as the application reads one. Any input must give a label map or throw clearview::InputError.
#include <cstddef>
#include <cstdint>

#include "core/Error.h"
#include "fuzz/DicomFuzzFile.h"
#include "io/DicomSeg.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    const std::string file = clearview::fuzz::writeInput(data, size, ".dcm");
    (void)clearview::io::isDicomSegmentation(file);
    (void)clearview::io::referencedSeriesUid(file);
    try {
        const clearview::LabelMap m = clearview::io::readDicomSegmentation(file);
        (void)m;
    } catch (const clearview::InputError&) {
    }
    return 0;
}
