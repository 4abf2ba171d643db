#include "io/SecondaryCapture.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <unistd.h>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "core/AtomicFile.h"
#include "core/Error.h"
#include "io/DicomFile.h"
#include "io/DicomText.h"

namespace clearview::io {

namespace {

void copyTag(DcmDataset* from, DcmDataset* to, const DcmTagKey& key) {
    OFString v;
    if (from->findAndGetOFStringArray(key, v).good())
        to->putAndInsertString(key, v.c_str());
}

std::string newUid() {
    char uid[100];
    return dcmGenerateUniqueIdentifier(uid, SITE_INSTANCE_UID_ROOT);
}

}  // namespace

SeriesHeader readSeriesHeader(const std::string& sourceFile) {
    DcmFileFormat file;
    DicomProbe probe;
    if (loadDicomFile(file, sourceFile, 1024, ERM_autoDetect, &probe).bad())
        return {};
    DcmDataset* ds = file.getDataset();
    return {dicomString(ds, DCM_StudyTime), dicomString(ds, DCM_InstitutionName),
            dicomString(ds, DCM_BodyPartExamined)};
}

std::string writeSecondaryCapture(const std::string& path, const CaptureImage& image,
                                  const std::string& sourceFile,
                                  const CaptureDescription& description, bool overwrite) {
    namespace fs = std::filesystem;
    if (!overwrite && fs::exists(path))
        throw OutputError(path + ": the file exists already (use --force to replace it)");
    DcmFileFormat source;
    DicomProbe probe;
    const OFCondition loaded = loadDicomFile(source, sourceFile, 1024, ERM_autoDetect, &probe);
    if (loaded.bad())
        throw InputError(sourceFile + ": cannot read the source study for the Secondary Capture (" +
                         loadFailure(probe, loaded) + ")");
    DcmDataset* src = source.getDataset();

    DcmFileFormat capture;
    DcmDataset* ds = capture.getDataset();
    // Patient and study: the source's, so the capture files with the study it shows.
    for (const DcmTagKey& key :
         {DCM_SpecificCharacterSet, DCM_PatientName, DCM_PatientID, DCM_PatientBirthDate,
          DCM_PatientSex, DCM_StudyInstanceUID, DCM_StudyDate, DCM_StudyTime, DCM_StudyID,
          DCM_AccessionNumber, DCM_ReferringPhysicianName, DCM_StudyDescription})
        copyTag(src, ds, key);
    for (const DcmTagKey& key :
         {DCM_PatientName, DCM_PatientID, DCM_PatientBirthDate, DCM_PatientSex, DCM_StudyDate,
          DCM_StudyTime, DCM_StudyID, DCM_AccessionNumber, DCM_ReferringPhysicianName})
        if (!ds->tagExists(key))
            ds->putAndInsertString(key, "");  // type 2: present, may be empty
    // A study UID is type 1: where the source has none (anonymised data), the capture gets a new
    // study of its own, and the caller is told so.
    std::string notice;
    OFString study;
    if (ds->findAndGetOFString(DCM_StudyInstanceUID, study).bad() || study.empty()) {
        const std::string uid = newUid();
        ds->putAndInsertString(DCM_StudyInstanceUID, uid.c_str());
        notice =
            "the source series carries no Study Instance UID, so the Secondary Capture was given a "
            "new one (" +
            uid + "); a PACS files it as a study of its own";
    }

    char date[9], time[7];
    const std::time_t now = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y%m%d", std::localtime(&now));
    std::strftime(time, sizeof time, "%H%M%S", std::localtime(&now));
    const std::string sop = newUid();
    ds->putAndInsertString(DCM_SOPClassUID, UID_SecondaryCaptureImageStorage);
    ds->putAndInsertString(DCM_SOPInstanceUID, sop.c_str());
    ds->putAndInsertString(DCM_SeriesInstanceUID, newUid().c_str());
    ds->putAndInsertString(DCM_Modality, "OT");
    ds->putAndInsertString(DCM_SeriesNumber, std::to_string(description.seriesNumber).c_str());
    ds->putAndInsertString(DCM_SeriesDescription,
                           description.seriesDescription.substr(0, 64).c_str());
    ds->putAndInsertString(DCM_InstanceNumber, "1");
    ds->putAndInsertString(DCM_ConversionType, "WSD");
    ds->putAndInsertString(DCM_ImageType, "DERIVED\\SECONDARY");
    if (!description.derivationDescription.empty())
        ds->putAndInsertString(DCM_DerivationDescription,
                               description.derivationDescription.substr(0, 1024).c_str());
    ds->putAndInsertString(DCM_BurnedInAnnotation, description.burnedInAnnotation ? "YES" : "NO");
    ds->putAndInsertString(DCM_ContentDate, date);
    ds->putAndInsertString(DCM_ContentTime, time);
    ds->putAndInsertString(DCM_PatientOrientation, "");
    ds->putAndInsertString(DCM_Laterality, "");  // 2C; dciodvfy asks for it in General Series
    ds->putAndInsertString(DCM_Manufacturer, "ClearView");
    ds->putAndInsertUint16(DCM_SamplesPerPixel, 3);
    ds->putAndInsertString(DCM_PhotometricInterpretation, "RGB");
    ds->putAndInsertUint16(DCM_PlanarConfiguration, 0);
    ds->putAndInsertUint16(DCM_Rows, Uint16(image.height));
    ds->putAndInsertUint16(DCM_Columns, Uint16(image.width));
    ds->putAndInsertUint16(DCM_BitsAllocated, 8);
    ds->putAndInsertUint16(DCM_BitsStored, 8);
    ds->putAndInsertUint16(DCM_HighBit, 7);
    ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
    if (image.width < 1 || image.height < 1 || image.width > 65535 || image.height > 65535 ||
        image.rgb.size() != std::size_t(image.width) * image.height * 3)
        throw OutputError(path + ": a Secondary Capture holds at most 65535 x 65535 RGB pixels");
    ds->putAndInsertUint8Array(DCM_PixelData, image.rgb.data(),
                               static_cast<unsigned long>(image.rgb.size()));

    // DCMTK writes through stdio and does not report a full disk: the file is made in memory and
    // written by writeFileAtomic, whose message gives the system's reason.
    const std::string bytes = bytesWrittenBy(path, [&](const std::string& memory) {
        const OFCondition saved = capture.saveFile(memory.c_str(), EXS_LittleEndianExplicit);
        if (saved.bad())
            throw OutputError(path + ": cannot write the Secondary Capture (" + saved.text() + ")");
    });
    writeFileAtomic(path, bytes, overwrite);
    return notice;
}

}  // namespace clearview::io
