#include "io/DicomHeaders.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcfcache.h>
#include <dcmtk/dcmdata/dcpixel.h>
#include <dcmtk/dcmdata/dcpixseq.h>
#include <dcmtk/dcmdata/dcpxitem.h>
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "core/Error.h"
#include "core/Text.h"
#include "io/DicomFile.h"
#include "io/DicomText.h"
#include "io/LibraryLogs.h"

namespace clearview::io {

namespace {

std::string megabytes(std::size_t bytes) {
    return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MB";
}

// A value as a message quotes it: at most 60 characters.
std::string tagText(DcmDataset& ds, const DcmTagKey& key) {
    const std::string t = dicomString(&ds, key);
    return t.size() > 60 ? t.substr(0, 60) + "..." : t;
}

// The size a compressed frame's own code stream declares; found = false when none is recognised.
struct StreamSize {
    bool found = false;
    uint32_t width = 0, height = 0;
};

uint32_t be16(const uint8_t* p) {
    return uint32_t(p[0]) << 8 | p[1];
}
uint32_t be32(const uint8_t* p) {
    return be16(p) << 16 | be16(p + 2);
}

// JPEG 2000 (and HTJ2K): the SIZ segment right after SOC, in a raw code stream or a JP2 file's
// contiguous code stream box.
StreamSize jpeg2000Size(const std::vector<uint8_t>& b) {
    StreamSize s;
    for (std::size_t i = 0; i + 24 <= b.size(); ++i) {
        if (b[i] != 0xFF || b[i + 1] != 0x4F || b[i + 2] != 0xFF || b[i + 3] != 0x51)
            continue;
        const uint32_t xsiz = be32(&b[i + 8]), ysiz = be32(&b[i + 12]), xo = be32(&b[i + 16]),
                       yo = be32(&b[i + 20]);
        s.found = true;
        s.width = xsiz > xo ? xsiz - xo : 0;
        s.height = ysiz > yo ? ysiz - yo : 0;
        return s;
    }
    return s;
}

// JPEG (baseline, extended, lossless) and JPEG-LS: the frame header (SOFn, SOF55) before the scan.
StreamSize jpegSize(const std::vector<uint8_t>& b) {
    StreamSize s;
    if (b.size() < 4 || b[0] != 0xFF || b[1] != 0xD8)
        return s;
    std::size_t i = 2;
    while (i + 4 <= b.size()) {
        if (b[i] != 0xFF)
            return s;
        const uint8_t m = b[i + 1];
        if (m == 0xFF) {  // fill byte
            ++i;
            continue;
        }
        if (m == 0x01 || (m >= 0xD0 && m <= 0xD8)) {
            i += 2;
            continue;
        }
        const bool sof =
            (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) || m == 0xF7;
        if (sof) {
            if (i + 9 > b.size())
                return s;
            s.found = true;
            s.height = be16(&b[i + 5]);
            s.width = be16(&b[i + 7]);
            return s;
        }
        if (m == 0xDA || m == 0xD9)
            return s;  // a scan or the end before any frame header
        i += 2 + be16(&b[i + 2]);
    }
    return s;
}

}  // namespace

bool startsCodeStream(const std::vector<uint8_t>& b) {
    static const uint8_t jp2[] = {0, 0, 0, 0x0C, 0x6A, 0x50, 0x20, 0x20};
    return (b.size() >= 2 && b[0] == 0xFF && (b[1] == 0x4F || b[1] == 0xD8)) ||
           (b.size() >= 8 && std::equal(jp2, jp2 + 8, b.begin()));
}

// Debian's GDCM asserts, or allocates what the header claims, when a code stream's size differs
// from Rows x Columns: this runs before any decoder sees the frames.
void checkEncapsulatedPixels(DcmDataset& ds, const PixelModule& m, unsigned bits, unsigned samples,
                             const std::string& file) {
    DcmElement* pixels = nullptr;
    ds.findAndGetElement(DCM_PixelData, pixels);
    auto* pd = dynamic_cast<DcmPixelData*>(pixels);
    if (!pd)
        return;
    E_TransferSyntax xfer = EXS_Unknown;
    const DcmRepresentationParameter* param = nullptr;
    pd->getOriginalRepresentationKey(xfer, param);
    DcmPixelSequence* seq = nullptr;
    if (pd->getEncapsulatedRepresentation(xfer, param, seq).bad() || !seq || seq->card() < 2)
        throw InputError(file + ": its compressed pixel data holds no image fragment");
    const std::string uid = DcmXfer(ds.getOriginalXfer()).getXferID();
    const std::string name = DcmXfer(ds.getOriginalXfer()).getXferName();
    const bool j2k =
        uid.rfind("1.2.840.10008.1.2.4.9", 0) == 0 || uid.rfind("1.2.840.10008.1.2.4.20", 0) == 0;
    const bool jpeg =
        !j2k &&
        (uid.rfind("1.2.840.10008.1.2.4.5", 0) == 0 || uid.rfind("1.2.840.10008.1.2.4.6", 0) == 0 ||
         uid.rfind("1.2.840.10008.1.2.4.7", 0) == 0 || uid.rfind("1.2.840.10008.1.2.4.8", 0) == 0);
    const bool rle = uid == "1.2.840.10008.1.2.5";
    DcmFileCache cache;
    uint64_t total = 0;
    const unsigned long fragments = seq->card();
    for (unsigned long f = 1; f < fragments; ++f) {
        DcmPixelItem* item = nullptr;
        if (seq->getItem(item, f).bad() || !item)
            continue;
        const Uint32 length = item->getLength();
        total += length;
        if (f > 4096 && !rle)
            continue;  // frames beyond these are checked by their decoder alone
        std::vector<uint8_t> head(std::min<Uint32>(length, f == 1 || !rle ? 65536 : 0));
        if (head.empty())
            continue;
        if (item->getPartialValue(head.data(), 0, Uint32(head.size()), &cache).bad())
            throw InputError(file + ": its compressed pixel data cannot be read (fragment " +
                             std::to_string(f) + ")");
        if (rle && f == 1) {
            const uint32_t segments = head.size() >= 4
                                          ? uint32_t(head[0]) | uint32_t(head[1]) << 8 |
                                                uint32_t(head[2]) << 16 | uint32_t(head[3]) << 24
                                          : 0;
            // One segment a byte of each sample; packed 1-bit frames have no such rule.
            if (bits % 8 == 0 && segments != samples * bits / 8)
                throw InputError(file + ": its RLE data declares " + std::to_string(segments) +
                                 " segments where " +
                                 (samples > 1 ? std::to_string(samples) + " samples of " : "") +
                                 std::to_string(bits) + "-bit pixels need " +
                                 std::to_string(samples * bits / 8) + ": damaged");
        }
        if (!j2k && !jpeg)
            continue;
        if (f > 1 && !startsCodeStream(head))
            continue;  // a later fragment of the same frame
        const StreamSize s = j2k ? jpeg2000Size(head) : jpegSize(head);
        if (!s.found) {
            if (j2k)
                throw InputError(file + ": its " + name +
                                 " data holds no code stream header: damaged");
            continue;
        }
        if (s.width != m.columns || (s.height != 0 && s.height != m.rows))
            throw InputError(file + ": the header says " + std::to_string(m.columns) + "x" +
                             std::to_string(m.rows) + " pixels, but its compressed image (" + name +
                             ") is " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                             ": the file is damaged or its header was edited");
    }
    // A run of RLE stores at most 128 bytes in 2.
    const int bytesPerSample = bits / 8;
    if (rle && double(m.rows) * m.columns * samples * bytesPerSample * m.frames >
                   64.0 * double(total) + 64.0 * m.frames)
        throw InputError(file + ": its RLE data (" + std::to_string(total) +
                         " bytes) cannot hold " + std::to_string(m.columns) + "x" +
                         std::to_string(m.rows) + " pixels in " + std::to_string(m.frames) +
                         " frame(s): the header claims more than the file holds");
}

std::string dicomTransferSyntax(const std::string& file) {
    quietDcmtk();
    DcmFileFormat ff;
    if (loadDicomFile(ff, file, 1024).bad())
        return {};
    DcmElement* pixels = nullptr;
    if (ff.getDataset()->findAndGetElement(DCM_PixelData, pixels).bad())
        return {};
    const char* name = DcmXfer(ff.getDataset()->getOriginalXfer()).getXferName();
    return name ? name : "unknown";
}

PixelModule checkSlice(DcmDataset& dataset, const std::string& file, std::size_t maxDecodedBytes) {
    DcmDataset* ds = &dataset;
    PixelModule m;
    Uint16 bits = 0, samples = 1;
    if (ds->findAndGetUint16(DCM_Rows, m.rows).bad() ||
        ds->findAndGetUint16(DCM_Columns, m.columns).bad() ||
        ds->findAndGetUint16(DCM_BitsAllocated, bits).bad() || m.rows == 0 || m.columns == 0)
        throw InputError(file + ": the image has no rows, columns or bits allocated");
    ds->findAndGetUint16(DCM_SamplesPerPixel, samples);
    if (bits != 8 && bits != 16)
        throw InputError(file + ": " + std::to_string(bits) +
                         "-bit pixels are not supported (8 or 16 bits)");
    if (samples != 1)
        throw InputError(file + ": colour images are not CT slices (" + std::to_string(samples) +
                         " samples per pixel)");
    Float64 spacing = 1;
    for (unsigned i = 0; i < 2; ++i)
        if (ds->findAndGetFloat64(DCM_PixelSpacing, spacing, i).good() && !(spacing > 0))
            throw InputError(file + ": pixel spacing " + formatNumber(spacing) +
                             " mm is not positive");
    DcmElement* pixels = nullptr;
    if (ds->findAndGetElement(DCM_PixelData, pixels).bad() || !pixels)
        throw InputError(file + ": the file holds no pixel data");
    OFString framesText;
    if (ds->findAndGetOFString(DCM_NumberOfFrames, framesText).good()) {
        const long frames = std::atol(framesText.c_str());
        m.frames = uint32_t(std::clamp(frames, 1L, long(UINT32_MAX >> 1)));
    }
    // Decided from the header, before any decoder allocates: as 16-bit voxels within the budget.
    if (double(m.rows) * m.columns * m.frames * sizeof(int16_t) > double(maxDecodedBytes))
        throw InputError(
            file + ": " + std::to_string(m.columns) + "x" + std::to_string(m.rows) + " pixels" +
            (m.frames > 1 ? " in " + std::to_string(m.frames) + " frames" : std::string()) +
            " would take " + megabytes(m.decodedBytes()) +
            " once decoded, more than twice the volume budget (" + megabytes(maxDecodedBytes / 2) +
            "): refused before decoding");
    const E_TransferSyntax xfer = ds->getOriginalXfer();
    Uint16 bitsStored = bits;
    ds->findAndGetUint16(DCM_BitsStored, bitsStored);
    // Debian's GDCM decodes JPEG with an 8-bit libjpeg only: 12-bit JPEG Extended would come out
    // empty.
    if (xfer == EXS_JPEGProcess2_4 && bitsStored > 8)
        throw InputError(file + ": " + std::to_string(bitsStored) +
                         "-bit JPEG Extended (transfer syntax " + DcmXfer(xfer).getXferName() +
                         ") cannot be decoded by this build");
    if (!DcmXfer(xfer).isEncapsulated()) {
        const std::size_t expected =
            std::size_t(m.rows) * m.columns * (bits / 8) * std::size_t(m.frames);
        const std::size_t stored = pixels->getLength();
        if (stored < expected)
            throw InputError(file + ": the pixel data holds " + std::to_string(stored) +
                             " bytes where " + std::to_string(m.rows) + "x" +
                             std::to_string(m.columns) + " pixels of " + std::to_string(bits) +
                             " bits need " + std::to_string(expected));
    } else {
        checkEncapsulatedPixels(*ds, m, bits, samples, file);
    }
    return m;
}

PixelModule checkSliceFile(const std::string& file, std::size_t maxDecodedBytes) {
    quietDcmtk();
    DcmFileFormat ff;
    DicomProbe probe;
    const OFCondition loaded = loadDicomFile(ff, file, 1024, ERM_autoDetect, &probe);
    if (loaded.bad())
        throw InputError(file + ": " + loadFailure(probe, loaded));
    return checkSlice(*ff.getDataset(), file, maxDecodedBytes);
}

PlacementTags placementTagsOf(DcmDataset& dataset) {
    DcmDataset* ds = &dataset;
    PlacementTags t;
    for (const auto& [key, name] :
         {std::pair{DCM_ImagePositionPatient, "Image Position (Patient)"},
          std::pair{DCM_ImageOrientationPatient, "Image Orientation (Patient)"},
          std::pair{DCM_PixelSpacing, "Pixel Spacing"}})
        if (!ds->tagExistsWithValue(key)) {
            t.absent = true;
            t.problem = std::string("it has no ") + name;
            return t;
        }
    Float64 ipp[3], iop[6], ps[2];
    auto read = [&](const DcmTagKey& key, Float64* out, unsigned count, const char* name) {
        for (unsigned i = 0; i < count; ++i)
            if (ds->findAndGetFloat64(key, out[i], i).bad() || !std::isfinite(out[i])) {
                t.problem = std::string(name) + " is not " + std::to_string(count) +
                            " numbers (\"" + tagText(*ds, key) + "\")";
                return false;
            }
        return true;
    };
    if (!read(DCM_ImagePositionPatient, ipp, 3, "Image Position (Patient)") ||
        !read(DCM_ImageOrientationPatient, iop, 6, "Image Orientation (Patient)") ||
        !read(DCM_PixelSpacing, ps, 2, "Pixel Spacing"))
        return t;
    const Vec3 row{iop[0], iop[1], iop[2]}, col{iop[3], iop[4], iop[5]};
    const double lr = length(row), lc = length(col);
    // Written with a few decimals, the directions are unit vectors to about 1e-6; 1% is generous.
    if (std::abs(lr - 1) > 0.01 || std::abs(lc - 1) > 0.01) {
        t.problem = "Image Orientation (Patient) \"" + tagText(*ds, DCM_ImageOrientationPatient) +
                    "\" is not two unit vectors (their lengths are " + formatNumber(lr) + " and " +
                    formatNumber(lc) + ")";
        return t;
    }
    const double cosine = dot(row, col) / (lr * lc);
    if (std::abs(cosine) > 0.01) {
        t.problem =
            "Image Orientation (Patient) \"" + tagText(*ds, DCM_ImageOrientationPatient) +
            "\" is not two perpendicular directions (" +
            formatNumber(std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / 3.14159265358979) +
            " degrees apart)";
        return t;
    }
    for (double v : ipp)
        if (std::abs(v) > 1e5) {
            t.problem =
                "Image Position (Patient) \"" + tagText(*ds, DCM_ImagePositionPatient) +
                "\" lies more than 100 m from the scanner's origin: not a place in a patient";
            return t;
        }
    if (!(ps[0] > 0) || !(ps[1] > 0)) {
        t.problem = "Pixel Spacing \"" + tagText(*ds, DCM_PixelSpacing) + "\" is not positive";
        return t;
    }
    SlicePlacement p;
    p.position = {ipp[0], ipp[1], ipp[2]};
    p.rowDirection = normalize(row);
    p.colDirection =
        normalize(col - p.rowDirection * dot(col, p.rowDirection));  // exactly perpendicular
    p.rowSpacing = ps[0];  // PixelSpacing: between rows, then between columns
    p.columnSpacing = ps[1];
    t.placement = p;
    return t;
}

PlacementTags readPlacementTags(const std::string& file) {
    quietDcmtk();
    DcmFileFormat ff;
    DicomProbe probe;
    const OFCondition loaded = loadDicomFile(ff, file, 1024, ERM_autoDetect, &probe);
    if (loaded.bad()) {
        PlacementTags t;
        t.problem = loadFailure(probe, loaded);
        return t;
    }
    return placementTagsOf(*ff.getDataset());
}

std::optional<SlicePlacement> placementOf(DcmDataset& dataset) {
    return placementTagsOf(dataset).placement;
}

std::optional<SlicePlacement> readPlacement(const std::string& file) {
    return readPlacementTags(file).placement;
}

}  // namespace clearview::io
