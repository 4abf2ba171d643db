#include "io/DicomSegWriter.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>
#include <dcmtk/dcmfg/fgderimg.h>
#include <dcmtk/dcmfg/fgfracon.h>
#include <dcmtk/dcmfg/fgpixmsr.h>
#include <dcmtk/dcmfg/fgplanor.h>
#include <dcmtk/dcmfg/fgplanpo.h>
#include <dcmtk/dcmiod/cielabutil.h>
#include <dcmtk/dcmseg/segdoc.h>
#include <dcmtk/dcmseg/segment.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>

#include "core/AtomicFile.h"
#include "core/Error.h"
#include "io/DicomFile.h"
#include "io/LibraryLogs.h"

namespace clearview::io {

namespace {

std::string decimal(double v) {
    // DS: at most 16 characters.
    char b[32];
    std::snprintf(b, sizeof b, "%.10g", v);
    std::string s = b;
    if (s.size() > 16)
        std::snprintf(b, sizeof b, "%.8g", v), s = b;
    return s;
}

std::string newUid() {
    char uid[100];
    return dcmGenerateUniqueIdentifier(uid, SITE_INSTANCE_UID_ROOT);
}

// What `cond` says, for messages.
void check(const OFCondition& cond, const std::string& path, const std::string& what) {
    if (cond.bad())
        throw OutputError(path + ": cannot make the DICOM Segmentation (" + what + ": " +
                          cond.text() + ")");
}

// The text of a value limited to `n` characters (LO: 64), without control characters.
std::string limited(const std::string& s, std::size_t n) {
    std::string out;
    for (unsigned char c : s)
        if (c >= 0x20 && c != '\\')
            out += char(c);
    return out.substr(0, n);
}

// One source slice: its header (for the references) and where its plane lies on the grid.
struct SourceSlice {
    std::unique_ptr<DcmFileFormat> file;
    std::string path;
    int plane = -1;
};

// Each grid plane's source slice, by the slices' Image Position (Patient) along the grid's
// normal; InputError when a slice does not lie on a plane of the grid (the volume is not the
// series' own grid).
std::vector<SourceSlice> sourceSlices(const Grid& g, const std::vector<std::string>& files) {
    if (files.empty())
        throw InputError(
            "a DICOM Segmentation references the series it was made on: the input must be a DICOM "
            "series");
    const Vec3 n = normalize(g.direction.column(2)), r = normalize(g.direction.column(0)),
               c = normalize(g.direction.column(1));
    std::vector<SourceSlice> out;
    for (const std::string& path : files) {
        SourceSlice s;
        s.path = path;
        s.file = std::make_unique<DcmFileFormat>();
        DicomProbe probe;
        const OFCondition loaded = loadDicomFile(*s.file, path, 256, ERM_autoDetect, &probe);
        if (loaded.bad())
            throw InputError(path + ": cannot read the source slice for the DICOM Segmentation (" +
                             loadFailure(probe, loaded) + ")");
        DcmDataset* ds = s.file->getDataset();
        Float64 p[3], o[6];
        bool ok = true;
        for (unsigned long i = 0; i < 3; ++i)
            ok = ok && ds->findAndGetFloat64(DCM_ImagePositionPatient, p[i], i).good();
        for (unsigned long i = 0; i < 6; ++i)
            ok = ok && ds->findAndGetFloat64(DCM_ImageOrientationPatient, o[i], i).good();
        Uint16 rows = 0, columns = 0;
        ds->findAndGetUint16(DCM_Rows, rows);
        ds->findAndGetUint16(DCM_Columns, columns);
        if (!ok)
            throw InputError(path + ": the source slice has no Image Position or Orientation");
        const Vec3 pos{p[0], p[1], p[2]};
        const Vec3 fileNormal = normalize(cross(Vec3{o[0], o[1], o[2]}, Vec3{o[3], o[4], o[5]}));
        const double k = dot(pos - g.origin, n) / g.spacing.z;
        const Vec3 offset = pos - g.indexToLps({0, 0, std::round(k)});
        const bool onPlane = std::abs(k - std::round(k)) < 0.05 && k > -0.5 &&
                             k < g.dims[2] - 0.5 &&
                             std::abs(std::abs(dot(fileNormal, n)) - 1) < 1e-3;
        // In the plane the slice may start elsewhere only by whole pixels (never, for the
        // series' own grid).
        const double du = dot(offset, r) / g.spacing.x, dv = dot(offset, c) / g.spacing.y;
        if (!onPlane || std::abs(du) > 0.05 || std::abs(dv) > 0.05 || rows != g.dims[1] ||
            columns != g.dims[0])
            throw InputError(path +
                             ": this slice is not a plane of the volume shown (the volume was "
                             "resampled or reduced from the series): a DICOM Segmentation lies on "
                             "the slices it references, so it cannot be made from this volume");
        s.plane = int(std::lround(k));
        out.push_back(std::move(s));
    }
    return out;
}

DcmSegTypes::E_SegmentAlgoType algoType(SegmentAlgorithm a) {
    switch (a) {
        case SegmentAlgorithm::Automatic:
            return DcmSegTypes::SAT_AUTOMATIC;
        case SegmentAlgorithm::SemiAutomatic:
            return DcmSegTypes::SAT_SEMIAUTOMATIC;
        case SegmentAlgorithm::Manual:
            return DcmSegTypes::SAT_MANUAL;
    }
    return DcmSegTypes::SAT_MANUAL;
}

CodeSequenceMacro code(const CodedConcept& c) {
    return CodeSequenceMacro(c.value.c_str(), c.scheme.c_str(), limited(c.meaning, 64).c_str());
}

}  // namespace

std::string writeDicomSegmentation(const std::string& path, const LabelMap& map,
                                   const std::vector<SegSegment>& segments,
                                   const std::vector<std::string>& sourceFiles,
                                   const SegDescription& description, bool overwrite) {
    namespace fs = std::filesystem;
    quietDcmtk();
    if (!overwrite && fs::exists(path))
        throw OutputError(path + ": the file exists already (use --force to replace it)");
    const Grid& g = map.grid;
    if (segments.empty())
        throw InputError("a DICOM Segmentation needs at least one segment");
    if (g.dims[0] > 65535 || g.dims[1] > 65535)
        throw InputError("a DICOM Segmentation holds at most 65535 x 65535 pixels a frame");
    std::vector<SourceSlice> slices = sourceSlices(g, sourceFiles);
    std::vector<int> sliceOf(std::size_t(g.dims[2]), -1);  // grid plane -> source slice
    for (std::size_t s = 0; s < slices.size(); ++s)
        sliceOf[std::size_t(slices[s].plane)] = int(s);
    DcmDataset& first = *slices.front().file->getDataset();

    DcmSegmentation* raw = nullptr;
    check(DcmSegmentation::createBinarySegmentation(
              raw, Uint16(g.dims[1]), Uint16(g.dims[0]),
              IODGeneralEquipmentModule::EquipmentInfo("ClearView", "clearview", "0", "0.1"),
              ContentIdentificationMacro("1", "SEGMENTATION",
                                         limited(description.seriesDescription, 64).c_str(), "")),
          path, "creating it");
    std::unique_ptr<DcmSegmentation> seg(raw);
    // Patient, study and frame of reference: the source's, so the segmentation files with it.
    check(seg->importFromSourceImage(first), path, "copying patient and study");
    std::string notice;
    OFString study, frame;
    if (seg->getStudy().getStudyInstanceUID(study).bad() || study.empty()) {
        const std::string uid = newUid();
        check(seg->getStudy().setStudyInstanceUID(uid.c_str()), path, "Study Instance UID");
        notice =
            "the source series carries no Study Instance UID, so the DICOM Segmentation was given "
            "a new one (" +
            uid + "); a PACS files it as a study of its own";
    }
    if (seg->getFrameOfReference().getFrameOfReferenceUID(frame).bad() || frame.empty())
        check(seg->getFrameOfReference().setFrameOfReferenceUID(newUid().c_str()), path,
              "Frame of Reference UID");
    check(seg->getSeries().setSeriesNumber(std::to_string(description.seriesNumber).c_str()), path,
          "Series Number");
    check(seg->getSeries().setSeriesDescription(limited(description.seriesDescription, 64).c_str()),
          path, "Series Description");

    // Geometry shared by every frame: the grid's orientation and spacing.
    const Vec3 row = normalize(g.direction.column(0)), col = normalize(g.direction.column(1));
    std::unique_ptr<FGPlaneOrientationPatient> orientation(FGPlaneOrientationPatient::createMinimal(
        decimal(row.x).c_str(), decimal(row.y).c_str(), decimal(row.z).c_str(),
        decimal(col.x).c_str(), decimal(col.y).c_str(), decimal(col.z).c_str()));
    check(seg->addForAllFrames(*orientation), path, "Plane Orientation");
    FGPixelMeasures measures;
    // Pixel Spacing: between rows (along a column), then between columns.
    check(measures.setPixelSpacing((decimal(g.spacing.y) + "\\" + decimal(g.spacing.x)).c_str()),
          path, "Pixel Spacing");
    check(measures.setSliceThickness(decimal(g.spacing.z).c_str()), path, "Slice Thickness");
    check(measures.setSpacingBetweenSlices(decimal(g.spacing.z).c_str()), path,
          "Spacing Between Slices");
    check(seg->addForAllFrames(measures), path, "Pixel Measures");
    // Frames are ordered by segment, then by position.
    const std::string dimensions = newUid();
    IODMultiframeDimensionModule& dims = seg->getDimensions();
    check(dims.addDimensionIndex(DCM_ReferencedSegmentNumber, dimensions.c_str(),
                                 DCM_SegmentIdentificationSequence, "ReferencedSegmentNumber"),
          path, "dimensions");
    check(dims.addDimensionIndex(DCM_ImagePositionPatient, dimensions.c_str(),
                                 DCM_PlanePositionSequence, "ImagePositionPatient"),
          path, "dimensions");

    // The series as a whole: every source slice, in the Referenced Series Sequence.
    OFString seriesUid;
    first.findAndGetOFString(DCM_SeriesInstanceUID, seriesUid);
    if (seriesUid.empty())
        throw InputError(slices.front().path +
                         ": the source series carries no Series Instance UID (anonymised data?): a "
                         "DICOM Segmentation references the series it was made on");
    auto* referenced = new IODSeriesAndInstanceReferenceMacro::ReferencedSeriesItem;
    seg->getCommonInstanceReference().getReferencedSeriesItems().push_back(referenced);
    check(referenced->setSeriesInstanceUID(seriesUid), path, "the source's Series Instance UID");
    for (const SourceSlice& s : slices) {
        OFString sopClass, sop;
        s.file->getDataset()->findAndGetOFString(DCM_SOPClassUID, sopClass);
        s.file->getDataset()->findAndGetOFString(DCM_SOPInstanceUID, sop);
        if (sopClass.empty() || sop.empty())
            throw InputError(s.path +
                             ": the source slice carries no SOP Class or Instance UID (anonymised "
                             "data?): a DICOM Segmentation references each slice it was made on");
        auto* item = new SOPInstanceReferenceMacro;
        referenced->getReferencedInstanceItems().push_back(item);
        check(item->setReferencedSOPClassUID(sopClass), path, "a referenced slice");
        check(item->setReferencedSOPInstanceUID(sop), path, "a referenced slice");
    }

    // Which layer holds each segment's value (every value lives in one layer).
    std::vector<const std::vector<uint16_t>*> layers{&map.labels};
    for (const std::vector<uint16_t>& l : map.moreLayers)
        layers.push_back(&l);
    const std::size_t plane = std::size_t(g.dims[0]) * std::size_t(g.dims[1]);
    std::vector<Uint8> pixels(plane);
    FGPlanePosPatient position;
    FGFrameContent content;
    FGDerivationImage derivation;
    for (const SegSegment& s : segments) {
        if (s.value < 1 || s.value > 65535)
            throw InputError("segment \"" + s.label + "\" has no label value");
        DcmSegment* segment = nullptr;
        check(DcmSegment::create(segment, limited(s.label, 64).c_str(), code(s.category),
                                 code(s.type), algoType(s.algorithm),
                                 s.algorithm == SegmentAlgorithm::Manual
                                     ? ""
                                     : limited(s.algorithmName, 64).c_str()),
              path, "segment \"" + s.label + "\"");
        std::unique_ptr<DcmSegment> owned(segment);
        if (s.typeModifier)
            segment->getSegmentedPropertyTypeModifierCode().push_back(
                new CodeSequenceMacro(code(*s.typeModifier)));
        if (!s.description.empty())
            check(segment->setSegmentDescription(limited(s.description, 64).c_str()), path,
                  "Segment Description");
        double lab[3];
        IODCIELabUtil::rgb2DicomLab(lab[0], lab[1], lab[2], s.color[0] / 255.0, s.color[1] / 255.0,
                                    s.color[2] / 255.0);
        check(segment->setRecommendedDisplayCIELabValue(Uint16(std::lround(lab[0])),
                                                        Uint16(std::lround(lab[1])),
                                                        Uint16(std::lround(lab[2]))),
              path, "segment colour");
        Uint16 number = 0;
        check(seg->addSegment(owned.get(), number), path, "segment \"" + s.label + "\"");
        static_cast<void>(owned.release());  // the segmentation's now
        std::size_t framesOfSegment = 0;
        for (int k = 0; k < g.dims[2]; ++k) {
            bool any = false;
            const std::size_t base = std::size_t(k) * plane;
            for (std::size_t p = 0; p < plane; ++p) {
                bool on = false;
                for (const std::vector<uint16_t>* l : layers)
                    on = on || (*l)[base + p] == s.value;
                pixels[p] = on ? 1 : 0;
                any = any || on;
            }
            if (!any)
                continue;
            if (sliceOf[std::size_t(k)] < 0)
                throw InputError("segment \"" + s.label + "\" has voxels on plane " +
                                 std::to_string(k) +
                                 ", where the series has no slice (interpolated): a DICOM "
                                 "Segmentation can only reference the series' own slices");
            const Vec3 at = g.indexToLps({0, 0, double(k)});
            check(position.setImagePositionPatient(decimal(at.x).c_str(), decimal(at.y).c_str(),
                                                   decimal(at.z).c_str()),
                  path, "Image Position");
            check(content.setDimensionIndexValues(number, 0), path, "frame content");
            check(content.setDimensionIndexValues(Uint32(k + 1), 1), path, "frame content");
            derivation.clearData();
            DerivationImageItem* item = nullptr;
            check(derivation.addDerivationImageItem(
                      CodeSequenceMacro("113076", "DCM", "Segmentation"), "", item),
                  path, "Derivation Image");
            SourceImageItem* source = nullptr;
            check(item->addSourceImageItem(
                      slices[std::size_t(sliceOf[std::size_t(k)])].file->getDataset(),
                      CodeSequenceMacro("121322", "DCM",
                                        "Source image for image processing operation"),
                      source),
                  path, "Source Image");
            OFVector<FGBase*> perFrame;
            perFrame.push_back(&position);
            perFrame.push_back(&content);
            perFrame.push_back(&derivation);
            check(seg->addFrame(pixels.data(), number, perFrame), path, "a frame");
            ++framesOfSegment;
        }
        if (framesOfSegment == 0)
            throw InputError("segment \"" + s.label + "\" holds no voxel: nothing to export");
    }

    char date[9], time[7];
    const std::time_t now = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y%m%d", std::localtime(&now));
    std::strftime(time, sizeof time, "%H%M%S", std::localtime(&now));
    seg->getGeneralImage().setContentDate(date);
    seg->getGeneralImage().setContentTime(time);
    seg->getSeries().setSeriesDate(date);
    seg->getSeries().setSeriesTime(time);
    // Checking the functional groups frame by frame takes minutes on large series; they are made
    // above to the standard's layout.
    seg->setCheckFGOnWrite(OFFalse);
    DcmFileFormat out;
    check(seg->writeDataset(*out.getDataset()), path, "writing it");
    const std::string bytes = bytesWrittenBy(path, [&](const std::string& memory) {
        const OFCondition saved = out.saveFile(memory.c_str(), EXS_LittleEndianExplicit);
        if (saved.bad())
            throw OutputError(path + ": cannot write the DICOM Segmentation (" + saved.text() +
                              ")");
    });
    writeFileAtomic(path, bytes, overwrite);
    return notice;
}

}  // namespace clearview::io
