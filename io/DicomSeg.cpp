#include "io/DicomSeg.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>
#include <dcmtk/dcmfg/fgpixmsr.h>
#include <dcmtk/dcmfg/fgplanor.h>
#include <dcmtk/dcmfg/fgplanpo.h>
#include <dcmtk/dcmfg/fgseg.h>
#include <dcmtk/dcmseg/segdoc.h>
#include <dcmtk/dcmseg/segment.h>
#include <dcmtk/dcmseg/segutils.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>

#include "core/Error.h"
#include "io/DicomFile.h"
#include "io/LibraryLogs.h"
#include "io/VoxelData.h"

namespace clearview::io {

namespace {

std::string fileError(const std::string& path, const std::string& what) {
    return path + ": " + what;
}

double srgbGamma(double c) {
    c = std::clamp(c, 0.0, 1.0);
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

// One frame as 0/1 bytes, rows x columns, whatever its encoding.
std::vector<uint8_t> frameMask(const DcmIODTypes::Frame& frame, Uint16 rows, Uint16 columns,
                               bool binary, unsigned maxFractional, const std::string& path) {
    const std::size_t pixels = std::size_t(rows) * columns;
    std::vector<uint8_t> mask(pixels, 0);
    if (binary && frame.length == DcmSegUtils::getBytesForBinaryFrame(pixels)) {
        for (std::size_t p = 0; p < pixels; ++p)
            mask[p] = (frame.pixData[p / 8] >> (p % 8)) & 1;
    } else if (frame.length >= pixels) {
        // Unpacked binary (one byte a pixel) or fractional: set where at least half.
        const unsigned threshold = binary ? 1 : (maxFractional + 1) / 2;
        for (std::size_t p = 0; p < pixels; ++p)
            mask[p] = frame.pixData[p] >= threshold ? 1 : 0;
    } else {
        throw InputError(fileError(path, "a frame holds " + std::to_string(frame.length) +
                                             " bytes, too few for " + std::to_string(rows) + "x" +
                                             std::to_string(columns) + " pixels"));
    }
    return mask;
}

struct FramePlace {
    Vec3 position;
    Uint16 segment = 0;
};

}  // namespace

std::array<uint8_t, 3> dicomLabToRgb(uint16_t Lq, uint16_t aq, uint16_t bq) {
    const double L = Lq / 65535.0 * 100, a = aq / 65535.0 * 255 - 128, b = bq / 65535.0 * 255 - 128;
    const double fy = (L + 16) / 116, fx = fy + a / 500, fz = fy - b / 200;
    auto inv = [](double t) {
        return t > 6.0 / 29 ? t * t * t : 3 * (6.0 / 29) * (6.0 / 29) * (t - 4.0 / 29);
    };
    const double X = 0.95047 * inv(fx), Y = inv(fy), Z = 1.08883 * inv(fz);  // D65 white
    const double r = 3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z;
    const double g = -0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z;
    const double bl = 0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z;
    return {uint8_t(std::lround(srgbGamma(r) * 255)), uint8_t(std::lround(srgbGamma(g) * 255)),
            uint8_t(std::lround(srgbGamma(bl) * 255))};
}

namespace {

constexpr const char* kLabelMapSegmentationStorage = "1.2.840.10008.5.1.4.1.1.66.7";

std::string sopClass(const std::string& path) {
    DcmFileFormat ff;
    if (loadDicomFile(ff, path, 256, ERM_metaOnly).bad())
        return {};
    OFString sop;
    ff.getMetaInfo()->findAndGetOFString(DCM_MediaStorageSOPClassUID, sop);
    return sop.c_str();
}

}  // namespace

bool isDicomSegmentation(const std::string& path) {
    quietDcmtk();
    const std::string sop = sopClass(path);
    return sop == UID_SegmentationStorage || sop == kLabelMapSegmentationStorage;
}

std::string referencedSeriesUid(const std::string& path) {
    quietDcmtk();
    DcmFileFormat ff;
    if (loadDicomFile(ff, path, 256).bad())
        return {};
    DcmItem* item = nullptr;
    OFString uid;
    if (ff.getDataset()->findAndGetSequenceItem(DCM_ReferencedSeriesSequence, item, 0).good() &&
        item && item->findAndGetOFString(DCM_SeriesInstanceUID, uid).good())
        return uid.c_str();
    return {};
}

LabelMap readDicomSegmentation(const std::string& path, std::size_t budgetBytes) {
    quietDcmtk();
    return readingFile(path, [&] {
        DcmFileFormat ff;
        DicomProbe probe;
        const OFCondition loaded =
            loadDicomFile(ff, path, DCM_MaxReadLength, ERM_autoDetect, &probe);
        if (loaded.bad())
            throw InputError(fileError(path, loadFailure(probe, loaded)));
        return readDicomSegmentation(*ff.getDataset(), path, budgetBytes);
    });
}

namespace {

LabelMap readSegmentation(DcmDataset& dataset, const std::string& path, std::size_t budgetBytes);

}  // namespace

LabelMap readDicomSegmentation(DcmDataset& dataset, const std::string& path,
                               std::size_t budgetBytes) {
    try {
        return readSegmentation(dataset, path, budgetBytes);
    } catch (const InputError&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw;  // not damage: readingFile() says how much memory was needed
    } catch (const std::exception& e) {  // DCMTK's own exceptions on damaged objects
        throw InputError(
            fileError(path, std::string("damaged DICOM Segmentation (") + e.what() + ")"));
    }
}

namespace {

struct SegmentInfo {
    std::string name;
    std::optional<std::array<uint8_t, 3>> color;
};

// The Segment Sequence as written: each item's Segment Number (what frames refer to, and the
// label value), Segment Label and recommended colour. Numbers may have gaps; a number defined
// twice is refused (which name would its frames carry?).
std::map<Uint16, SegmentInfo> segmentsOf(DcmDataset& ds, const std::string& path) {
    DcmSequenceOfItems* sequence = nullptr;
    if (ds.findAndGetSequence(DCM_SegmentSequence, sequence).bad() || !sequence ||
        sequence->card() == 0)
        throw InputError(
            fileError(path, "the segmentation defines no segments (no Segment Sequence)"));
    std::map<Uint16, SegmentInfo> out;
    for (unsigned long i = 0; i < sequence->card(); ++i) {
        DcmItem* item = sequence->getItem(i);
        Uint16 number = 0;
        if (!item || item->findAndGetUint16(DCM_SegmentNumber, number).bad() || number == 0)
            throw InputError(fileError(path, "segment " + std::to_string(i + 1) +
                                                 " of the Segment Sequence has no "
                                                 "Segment Number"));
        SegmentInfo info;
        OFString label;
        if (item->findAndGetOFString(DCM_SegmentLabel, label).good())
            info.name = label.c_str();
        Uint16 lab[3];
        if (item->findAndGetUint16(DCM_RecommendedDisplayCIELabValue, lab[0], 0).good() &&
            item->findAndGetUint16(DCM_RecommendedDisplayCIELabValue, lab[1], 1).good() &&
            item->findAndGetUint16(DCM_RecommendedDisplayCIELabValue, lab[2], 2).good())
            info.color = dicomLabToRgb(lab[0], lab[1], lab[2]);
        const auto [known, added] = out.emplace(number, info);
        if (!added)
            throw InputError(fileError(
                path, "segment number " + std::to_string(number) + " is defined twice (\"" +
                          known->second.name + "\" and \"" + info.name +
                          "\"): which name its frames carry cannot be known"));
    }
    return out;
}

LabelMap readSegmentation(DcmDataset& dataset, const std::string& path, std::size_t budgetBytes) {
    DcmDataset* ds = &dataset;
    OFString sop, type;
    ds->findAndGetOFString(DCM_SOPClassUID, sop);
    if (sop == kLabelMapSegmentationStorage)
        throw InputError(
            fileError(path,
                      "a DICOM Label Map Segmentation (2024); this build reads binary and "
                      "fractional DICOM Segmentations only"));
    if (sop != UID_SegmentationStorage)
        throw InputError(fileError(path, "not a DICOM Segmentation object"));
    ds->findAndGetOFString(DCM_SegmentationType, type);
    if (type != "BINARY" && type != "FRACTIONAL")
        throw InputError(fileError(path, "segmentation type " + std::string(type.c_str()) +
                                             " is not supported (BINARY and FRACTIONAL are)"));
    const bool binaryType = type == "BINARY";
    Uint16 maxFractional = 0;
    if (!binaryType && (ds->findAndGetUint16(DCM_MaximumFractionalValue, maxFractional).bad() ||
                        maxFractional == 0))
        throw InputError(fileError(
            path, "a fractional segmentation whose Maximum Fractional Value is " +
                      std::string(maxFractional == 0 && ds->tagExists(DCM_MaximumFractionalValue)
                                      ? "0"
                                      : "missing") +
                      ": what its pixel values mean cannot be known"));

    // The grid the header declares, against the pixel data and the memory limit, before dcmseg
    // reads a frame (it allocates what the header claims).
    Uint16 rows = 0, columns = 0;
    ds->findAndGetUint16(DCM_Rows, rows);
    ds->findAndGetUint16(DCM_Columns, columns);
    OFString framesText;
    ds->findAndGetOFString(DCM_NumberOfFrames, framesText);
    const double declaredFrames = std::atof(framesText.c_str());
    if (rows == 0 || columns == 0 || !(declaredFrames >= 1))
        throw InputError(fileError(
            path, "the segmentation holds no frames (Rows, Columns or Number of Frames is 0)"));
    const double framePixels = double(rows) * columns;
    // dcmseg's copy of the frames (packed bits, or a byte a pixel) and our masks of them, a byte a
    // pixel.
    const double frameBytes = binaryType ? 1.0 / 8 + 1 : 2.0;
    try {
        checkReadAllowance(path, {double(columns), double(rows), declaredFrames}, 1, frameBytes,
                           budgetBytes);
    } catch (const InputError& e) {
        throw InputError(
            fileError(path, std::string(framesText.c_str()) + " frames of " +
                                std::to_string(columns) + "x" + std::to_string(rows) +
                                " pixels: " + std::string(e.what()).substr(path.size() + 2)));
    }
    DcmElement* pixels = nullptr;
    if (ds->findAndGetElement(DCM_PixelData, pixels).bad() || !pixels)
        throw InputError(fileError(path, "the segmentation holds no pixel data"));
    if (!DcmXfer(ds->getOriginalXfer()).isEncapsulated()) {
        const double needed =
            binaryType ? std::ceil(framePixels * declaredFrames / 8) : framePixels * declaredFrames;
        if (double(pixels->getLength()) < needed)
            throw InputError(
                fileError(path, "the pixel data holds " + std::to_string(pixels->getLength()) +
                                    " bytes where " + framesText.c_str() + " frames of " +
                                    std::to_string(columns) + "x" + std::to_string(rows) +
                                    " pixels need " + std::to_string(std::llround(needed)) +
                                    ": the header claims more than the file holds"));
    }
    const std::map<Uint16, SegmentInfo> defined = segmentsOf(*ds, path);

    DcmSegmentation* raw = nullptr;
    const OFCondition parsed = DcmSegmentation::loadDataset(*ds, raw);
    std::unique_ptr<DcmSegmentation> seg(raw);
    if (parsed.bad() || !seg)
        throw InputError(
            fileError(path, std::string("not a valid DICOM Segmentation (") + parsed.text() + ")"));
    const bool binary = seg->getSegmentationType() == DcmSegTypes::ST_BINARY;

    const std::size_t frames = seg->getNumberOfFrames();
    if (frames == 0)
        throw InputError(fileError(path, "the segmentation holds no frames"));

    // Geometry: one orientation and pixel spacing for all frames, a position per frame.
    FGInterface& fg = seg->getFunctionalGroups();
    auto* orient =
        dynamic_cast<FGPlaneOrientationPatient*>(fg.get(0, DcmFGTypes::EFG_PLANEORIENTPATIENT));
    auto* measures = dynamic_cast<FGPixelMeasures*>(fg.get(0, DcmFGTypes::EFG_PIXELMEASURES));
    if (!orient || !measures)
        throw InputError(
            fileError(path, "the segmentation has no plane orientation or pixel measures"));
    Float64 o[6], ps[2];
    if (orient->getImageOrientationPatient(o[0], o[1], o[2], o[3], o[4], o[5]).bad() ||
        !std::all_of(o, o + 6, [](double v) { return std::isfinite(v); }))
        throw InputError(fileError(path, "Image Orientation (Patient) is missing or not a number"));
    for (unsigned i = 0; i < 2; ++i)
        if (measures->getPixelSpacing(ps[i], i).bad() || !(ps[i] > 0) || !std::isfinite(ps[i]))
            throw InputError(fileError(path, "Pixel Spacing is missing or not positive"));
    const Vec3 r = normalize(Vec3{o[0], o[1], o[2]}), c = normalize(Vec3{o[3], o[4], o[5]});
    if (!(std::abs(dot(r, c)) < 1e-3) || !(std::abs(length(cross(r, c)) - 1) < 1e-3))
        throw InputError(
            fileError(path, "Image Orientation (Patient) is not two perpendicular unit vectors"));
    const Vec3 n = cross(r, c);

    std::vector<FramePlace> places(frames);
    for (std::size_t f = 0; f < frames; ++f) {
        auto* pos =
            dynamic_cast<FGPlanePosPatient*>(fg.get(Uint32(f), DcmFGTypes::EFG_PLANEPOSPATIENT));
        auto* which =
            dynamic_cast<FGSegmentation*>(fg.get(Uint32(f), DcmFGTypes::EFG_SEGMENTATION));
        Float64 x = 0, y = 0, z = 0;
        if (!pos || pos->getImagePositionPatient(x, y, z).bad() || !std::isfinite(x) ||
            !std::isfinite(y) || !std::isfinite(z))
            throw InputError(fileError(
                path, "frame " + std::to_string(f + 1) + " has no Image Position (Patient)"));
        if (!which || which->getReferencedSegmentNumber(places[f].segment).bad())
            throw InputError(
                fileError(path, "frame " + std::to_string(f + 1) + " names no segment"));
        if (!defined.count(places[f].segment))
            throw InputError(fileError(path, "frame " + std::to_string(f + 1) +
                                                 " belongs to segment number " +
                                                 std::to_string(places[f].segment) +
                                                 ", which the Segment Sequence does not define"));
        places[f].position = {x, y, z};
    }
    // In-plane, every frame must sit on the first one's lattice (whole pixels apart at most).
    const Vec3 p0 = places.front().position;
    for (const FramePlace& p : places) {
        const double du = dot(p.position - p0, r) / ps[1], dv = dot(p.position - p0, c) / ps[0];
        if (std::abs(du) > 1e-3 || std::abs(dv) > 1e-3)
            throw InputError(
                fileError(path, "frames are shifted against each other within their plane"));
    }
    // Along the normal: slice positions on a regular grid at Spacing Between Slices (else the
    // smallest distance between frame planes, else the slice thickness, else 1 mm).
    std::vector<double> z;
    z.reserve(places.size());
    for (const FramePlace& p : places)
        z.push_back(dot(p.position, n));
    std::vector<double> planes = z;
    std::sort(planes.begin(), planes.end());
    planes.erase(std::unique(planes.begin(), planes.end(),
                             [](double a, double b) { return std::abs(a - b) < 1e-3; }),
                 planes.end());
    Float64 dz = 0;
    measures->getSpacingBetweenSlices(dz);
    if (!(dz > 0) || !std::isfinite(dz)) {
        dz = 0;
        for (std::size_t k = 1; k < planes.size(); ++k)
            dz = dz == 0 ? planes[k] - planes[k - 1] : std::min(dz, planes[k] - planes[k - 1]);
        if (!(dz > 0))
            measures->getSliceThickness(dz);
        if (!(dz > 0) || !std::isfinite(dz))
            dz = 1;
    }
    const double slicesD = std::round((planes.back() - planes.front()) / dz) + 1;
    // The label grid is decided here, before it is allocated: 16-bit labels, beside the frames,
    // within the budget.
    const double heldFrames = framePixels * double(frames) * frameBytes;
    auto allowLayers = [&](double layers) {
        char span[96];
        std::snprintf(span, sizeof span, "the frames span %.1f mm at %.4g mm between slices: ",
                      planes.back() - planes.front(), dz);
        if (!(slicesD <= 100000))
            throw InputError(fileError(path, span + std::string("more than 100000 slices")));
        try {
            checkReadAllowance(path, {double(columns), double(rows), slicesD}, layers,
                               sizeof(uint16_t), budgetBytes, heldFrames);
        } catch (const InputError& e) {
            throw InputError(fileError(path, span + std::string(e.what()).substr(path.size() + 2)));
        }
    };
    allowLayers(1);

    LabelMap m;
    m.sourcePath = path;
    m.grid.dims = {columns, rows, int(slicesD)};
    m.grid.spacing = {ps[1], ps[0], dz};
    m.grid.direction = Mat3::fromColumns(r, c, n);
    m.grid.origin = p0 + n * (planes.front() - dot(p0, n));
    m.labels.assign(m.grid.voxelCount(), 0);
    std::vector<int> frameSlice(frames);
    for (std::size_t f = 0; f < frames; ++f) {
        const double k = (z[f] - planes.front()) / dz;
        if (std::abs(k - std::round(k)) > 0.05)
            throw InputError(fileError(path, "frame " + std::to_string(f + 1) +
                                                 " lies between the slice planes (" +
                                                 std::to_string(dz) + " mm apart)"));
        frameSlice[f] = int(std::lround(k));
    }

    // Segments in number order (their numbers are their label values, gaps kept); each goes into
    // the first layer where it overlaps nothing.
    const std::size_t plane = std::size_t(rows) * columns;
    for (const auto& [s, info] : defined) {
        Segment entry;
        entry.value = int(s);
        entry.name = info.name.empty() ? "segment " + std::to_string(s) : info.name;
        if (info.color) {
            entry.color = *info.color;
            entry.colorGiven = true;
        }
        m.segments.push_back(entry);

        std::vector<std::pair<int, std::vector<uint8_t>>>
            masks;  // (slice, mask) of this segment's frames
        for (std::size_t f = 0; f < frames; ++f) {
            if (places[f].segment != s)
                continue;
            const DcmIODTypes::Frame* frame = seg->getFrame(f);
            if (!frame || !frame->pixData)
                throw InputError(
                    fileError(path, "frame " + std::to_string(f + 1) + " has no pixel data"));
            masks.emplace_back(frameSlice[f],
                               frameMask(*frame, rows, columns, binary, maxFractional, path));
        }
        auto fits = [&](const std::vector<uint16_t>& layer) {
            for (const auto& [k, mask] : masks)
                for (std::size_t p = 0; p < plane; ++p)
                    if (mask[p] && layer[std::size_t(k) * plane + p] != 0)
                        return false;
            return true;
        };
        std::vector<uint16_t>* target = &m.labels;
        for (std::size_t l = 0; !fits(*target); ++l) {
            if (l == m.moreLayers.size()) {
                allowLayers(double(l + 2));  // its segments overlap in one more layer
                m.moreLayers.emplace_back(m.grid.voxelCount(), 0);
            }
            target = &m.moreLayers[l];
        }
        for (const auto& [k, mask] : masks)
            for (std::size_t p = 0; p < plane; ++p)
                if (mask[p])
                    (*target)[std::size_t(k) * plane + p] = uint16_t(s);
    }
    if (!m.moreLayers.empty())
        m.warnings.push_back(path + ": segments overlap; they are kept as separate segments in " +
                             std::to_string(m.moreLayers.size() + 1) + " layers");
    return m;
}

}  // namespace

}  // namespace clearview::io
