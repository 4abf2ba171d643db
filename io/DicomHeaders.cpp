#include "io/DicomHeaders.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <cstdlib>

#include "io/DicomFile.h"
#include "io/LibraryLogs.h"
#include "io/data/Error.h"

namespace cv::io {

std::string dicomTransferSyntax(const std::string& file) {
    quietDcmtk();
    DcmFileFormat ff;
    if (loadDicomFile(ff, file, 1024).bad()) return {};
    DcmElement* pixels = nullptr;
    if (ff.getDataset()->findAndGetElement(DCM_PixelData, pixels).bad()) return {};
    const char* name = DcmXfer(ff.getDataset()->getOriginalXfer()).getXferName();
    return name ? name : "unknown";
}

PixelModule checkSlice(DcmDataset& dataset, const std::string& file) {
    DcmDataset* ds = &dataset;
    PixelModule m;
    Uint16 bits = 0, samples = 1;
    if (ds->findAndGetUint16(DCM_Rows, m.rows).bad() || ds->findAndGetUint16(DCM_Columns, m.columns).bad() ||
        ds->findAndGetUint16(DCM_BitsAllocated, bits).bad() || m.rows == 0 || m.columns == 0)
        throw InputError(file + ": the image has no rows, columns or bits allocated");
    ds->findAndGetUint16(DCM_SamplesPerPixel, samples);
    if (bits != 8 && bits != 16)
        throw InputError(file + ": " + std::to_string(bits) + "-bit pixels are not supported (8 or 16 bits)");
    if (samples != 1) throw InputError(file + ": colour images are not CT slices (" + std::to_string(samples) + " samples per pixel)");
    Float64 spacing = 1;
    for (unsigned i = 0; i < 2; ++i)
        if (ds->findAndGetFloat64(DCM_PixelSpacing, spacing, i).good() && !(spacing > 0))
            throw InputError(file + ": pixel spacing " + std::to_string(spacing) + " mm is not positive");
    DcmElement* pixels = nullptr;
    if (ds->findAndGetElement(DCM_PixelData, pixels).bad() || !pixels)
        throw InputError(file + ": the file holds no pixel data");
    const E_TransferSyntax xfer = ds->getOriginalXfer();
    Uint16 bitsStored = bits;
    ds->findAndGetUint16(DCM_BitsStored, bitsStored);
    // Debian's GDCM decodes JPEG with an 8-bit libjpeg only: 12-bit JPEG Extended would come out empty.
    if (xfer == EXS_JPEGProcess2_4 && bitsStored > 8)
        throw InputError(file + ": " + std::to_string(bitsStored) + "-bit JPEG Extended (transfer syntax " +
                         DcmXfer(xfer).getXferName() + ") cannot be decoded by this build");
    if (!DcmXfer(xfer).isEncapsulated()) {
        OFString framesText;
        long frames = 1;
        if (ds->findAndGetOFString(DCM_NumberOfFrames, framesText).good())
            frames = std::clamp(std::atol(framesText.c_str()), 1L, 1L << 20);
        const std::size_t expected = std::size_t(m.rows) * m.columns * (bits / 8) * std::size_t(frames);
        const std::size_t stored = pixels->getLength();
        if (stored < expected)
            throw InputError(file + ": the pixel data holds " + std::to_string(stored) + " bytes where " +
                             std::to_string(m.rows) + "x" + std::to_string(m.columns) + " pixels of " +
                             std::to_string(bits) + " bits need " + std::to_string(expected));
    }
    return m;
}

PixelModule checkSliceFile(const std::string& file) {
    quietDcmtk();
    DcmFileFormat ff;
    const OFCondition loaded = loadDicomFile(ff, file, 1024);
    if (loaded.bad()) throw InputError(file + ": damaged DICOM file (" + loaded.text() + ")");
    return checkSlice(*ff.getDataset(), file);
}

std::optional<SlicePlacement> placementOf(DcmDataset& dataset) {
    DcmDataset* ds = &dataset;
    Float64 ipp[3], iop[6], ps[2];
    for (int i = 0; i < 3; ++i)
        if (ds->findAndGetFloat64(DCM_ImagePositionPatient, ipp[i], unsigned(i)).bad()) return std::nullopt;
    for (int i = 0; i < 6; ++i)
        if (ds->findAndGetFloat64(DCM_ImageOrientationPatient, iop[i], unsigned(i)).bad()) return std::nullopt;
    for (int i = 0; i < 2; ++i)
        if (ds->findAndGetFloat64(DCM_PixelSpacing, ps[i], unsigned(i)).bad()) return std::nullopt;
    SlicePlacement p;
    p.position = {ipp[0], ipp[1], ipp[2]};
    p.rowDirection = normalize(Vec3{iop[0], iop[1], iop[2]});
    p.colDirection = normalize(Vec3{iop[3], iop[4], iop[5]});
    p.rowSpacing = ps[0];  // PixelSpacing: between rows, then between columns
    p.columnSpacing = ps[1];
    if (!(p.rowSpacing > 0) || !(p.columnSpacing > 0) || length(cross(p.rowDirection, p.colDirection)) < 0.5)
        return std::nullopt;
    return p;
}

std::optional<SlicePlacement> readPlacement(const std::string& file) {
    quietDcmtk();
    DcmFileFormat ff;
    if (loadDicomFile(ff, file, 1024).bad()) return std::nullopt;
    return placementOf(*ff.getDataset());
}

}  // namespace cv::io
