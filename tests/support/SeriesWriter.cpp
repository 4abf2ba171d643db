#include "support/SeriesWriter.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace clearview::test {

namespace {

std::string decimal(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6f", v);
    return b;
}

std::string uid() {
    char b[100];
    return dcmGenerateUniqueIdentifier(b, SITE_INSTANCE_UID_ROOT);
}

}  // namespace

void writeCtSeries(const Volume& v, const std::filesystem::path& folder, const SeriesOptions& o) {
    std::filesystem::create_directories(folder);
    const Grid& g = v.grid;
    const std::string study = uid(), series = uid(), frame = uid();
    const Vec3 row = g.direction * Vec3{1, 0, 0}, col = g.direction * Vec3{0, 1, 0};
    const std::string orientation = decimal(row.x) + "\\" + decimal(row.y) + "\\" + decimal(row.z) +
                                    "\\" + decimal(col.x) + "\\" + decimal(col.y) + "\\" +
                                    decimal(col.z);
    const std::size_t plane = std::size_t(g.dims[0]) * std::size_t(g.dims[1]);
    for (int k = 0; k < g.dims[2]; ++k) {
        if (o.leaveOut.count(k))
            continue;
        DcmFileFormat file;
        DcmDataset* ds = file.getDataset();
        auto put = [&](const DcmTagKey& key, const std::string& value) {
            if (ds->putAndInsertString(key, value.c_str()).bad())
                throw std::runtime_error("cannot set a DICOM tag");
        };
        put(DCM_SOPClassUID, UID_CTImageStorage);
        put(DCM_SOPInstanceUID, uid());
        put(DCM_StudyInstanceUID, study);
        put(DCM_SeriesInstanceUID, series);
        put(DCM_FrameOfReferenceUID, frame);
        put(DCM_Modality, "CT");
        put(DCM_PatientName, "Test^Chest");
        put(DCM_PatientID, "TEST-CHEST");
        put(DCM_StudyDate, "20261224");
        put(DCM_SeriesNumber, "2");
        put(DCM_InstanceNumber, std::to_string(k + 1));
        put(DCM_ImageType, "ORIGINAL\\PRIMARY\\AXIAL");
        const Vec3 p = g.indexToLps({0, 0, double(k)});
        put(DCM_ImagePositionPatient, decimal(p.x) + "\\" + decimal(p.y) + "\\" + decimal(p.z));
        put(DCM_ImageOrientationPatient, orientation);
        // Pixel Spacing: between rows (along a column), then between columns.
        put(DCM_PixelSpacing, decimal(g.spacing.y) + "\\" + decimal(g.spacing.x));
        put(DCM_SliceThickness, decimal(g.spacing.z));
        put(DCM_RescaleIntercept, decimal(o.intercept));
        put(DCM_RescaleSlope, decimal(o.slope));
        put(DCM_PhotometricInterpretation, "MONOCHROME2");
        ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
        ds->putAndInsertUint16(DCM_Rows, Uint16(g.dims[1]));
        ds->putAndInsertUint16(DCM_Columns, Uint16(g.dims[0]));
        ds->putAndInsertUint16(DCM_BitsAllocated, 16);
        ds->putAndInsertUint16(DCM_BitsStored, 16);
        ds->putAndInsertUint16(DCM_HighBit, 15);
        ds->putAndInsertUint16(DCM_PixelRepresentation, 1);
        std::vector<Uint16> pixels(plane);
        for (std::size_t n = 0; n < plane; ++n)
            pixels[n] = Uint16(v.voxels[std::size_t(k) * plane + n]);
        ds->putAndInsertUint16Array(DCM_PixelData, pixels.data(),
                                    static_cast<unsigned long>(plane));
        char name[32];
        std::snprintf(name, sizeof name, "slice-%04d.dcm", k);
        if (file.saveFile((folder / name).c_str(), EXS_LittleEndianExplicit).bad())
            throw std::runtime_error("cannot write " + (folder / name).string());
    }
}

std::filesystem::path writeCtSeriesOnce(const Volume& v, const std::filesystem::path& folder,
                                        const SeriesOptions& o) {
    const std::filesystem::path done = folder.string() + ".written";
    if (!std::filesystem::exists(done)) {
        std::filesystem::remove_all(folder);  // a run stopped part-way
        writeCtSeries(v, folder, o);
        std::ofstream(done) << "1\n";
    }
    return folder;
}

}  // namespace clearview::test
