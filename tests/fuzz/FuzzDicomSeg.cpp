// libFuzzer target: DICOM Segmentation import (io/DicomSeg.cpp through DCMTK's dcmseg), from a file
// as the application reads one. Any input must give a label map or throw cv::InputError.
#include <cstddef>
#include <cstdint>

#include "fuzz/DicomFuzzFile.h"
#include "io/DicomSeg.h"
#include "io/data/Error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    const std::string file = cv::fuzz::writeInput(data, size, ".dcm");
    (void)cv::io::isDicomSegmentation(file);
    (void)cv::io::referencedSeriesUid(file);
    try {
        const cv::LabelMap m = cv::io::readDicomSegmentation(file);
        (void)m;
    } catch (const cv::InputError&) {
    }
    return 0;
}
