#include "io/DicomVerify.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcfcache.h>
#include <dcmtk/dcmdata/dcpixel.h>
#include <dcmtk/dcmdata/dcpixseq.h>
#include <dcmtk/dcmdata/dcpxitem.h>
#include <dcmtk/dcmdata/dcrledrg.h>
#include <dcmtk/dcmdata/dctk.h>
#include <dcmtk/dcmjpeg/djdecode.h>
#include <dcmtk/dcmjpls/djdecode.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "core/Error.h"
#include "io/DicomFile.h"
#include "io/DicomHeaders.h"
#include "io/DicomText.h"
#include "io/LibraryLogs.h"

namespace clearview::io {

namespace {

InstanceHeader headerOf(DcmFileFormat& ff) {
    DcmDataset* ds = ff.getDataset();
    InstanceHeader h;
    h.studyUid = dicomString(ds, DCM_StudyInstanceUID);
    h.series.seriesUid = dicomString(ds, DCM_SeriesInstanceUID);
    h.sopUid = dicomString(ds, DCM_SOPInstanceUID);
    h.sopClassUid = dicomString(ds, DCM_SOPClassUID);
    h.patientId = dicomString(ds, DCM_PatientID);
    h.patientName = dicomString(ds, DCM_PatientName);
    h.studyDate = dicomString(ds, DCM_StudyDate);
    h.accession = dicomString(ds, DCM_AccessionNumber);
    h.studyDescription = dicomString(ds, DCM_StudyDescription);
    h.series.modality = dicomString(ds, DCM_Modality);
    h.series.description = dicomString(ds, DCM_SeriesDescription);
    h.series.number = parseSeriesNumber(dicomString(ds, DCM_SeriesNumber));
    h.directory = dicomString(ff.getMetaInfo(), DCM_MediaStorageSOPClassUID) ==
                  UID_MediaStorageDirectoryStorage;
    return h;
}

void registerDecoders() {
    static const bool once = [] {
        DJDecoderRegistration::registerCodecs();
        DJLSDecoderRegistration::registerCodecs();
        DcmRLEDecoderRegistration::registerCodecs();
        return true;
    }();
    (void)once;
}

enum class Codec { Jpeg, JpegLs, Rle, Jpeg2000, Htj2k, Other };

Codec codecOf(const std::string& uid) {
    auto in = [&](std::initializer_list<const char*> list) {
        for (const char* u : list)
            if (uid == u)
                return true;
        return false;
    };
    if (in({UID_JPEGProcess1TransferSyntax, UID_JPEGProcess2_4TransferSyntax,
            UID_JPEGProcess14TransferSyntax, UID_JPEGProcess14SV1TransferSyntax}))
        return Codec::Jpeg;
    if (in({UID_JPEGLSLosslessTransferSyntax, UID_JPEGLSLossyTransferSyntax}))
        return Codec::JpegLs;
    if (uid == UID_RLELosslessTransferSyntax)
        return Codec::Rle;
    if (in({UID_JPEG2000LosslessOnlyTransferSyntax, UID_JPEG2000TransferSyntax,
            UID_JPEG2000Part2MulticomponentImageCompressionLosslessOnlyTransferSyntax,
            UID_JPEG2000Part2MulticomponentImageCompressionTransferSyntax}))
        return Codec::Jpeg2000;
    if (uid.rfind("1.2.840.10008.1.2.4.20", 0) == 0)
        return Codec::Htj2k;
    return Codec::Other;
}

std::string megabytes(double bytes) {
    return std::to_string(static_cast<long long>((bytes + (1 << 20) - 1) / (1 << 20))) + " MB";
}

// Whether a code stream's last bytes are its end marker (EOI in JPEG and JPEG-LS, EOC in JPEG 2000,
// both FF D9), with nothing after it but padding to an even length (zeros, or JPEG's FF fill).
bool endsWithEndMarker(const std::vector<uint8_t>& tail) {
    std::size_t n = tail.size();
    while (n > 0 && (tail[n - 1] == 0 || tail[n - 1] == 0xFF))
        --n;
    return n >= 2 && tail[n - 2] == 0xFF && tail[n - 1] == 0xD9;
}

uint32_t le32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// One RLE frame (PS3.5 Annex G: a 64-byte header of segment offsets, then PackBits segments, one
// a byte of each sample) run through without keeping the output: every segment must give
// `segmentBytes` bytes (Rows x Columns) from within its own bytes. DCMTK's decoder fills a
// segment cut short without complaint. Packed 1-bit frames: the header only.
std::string checkRleFrame(const std::vector<uint8_t>& f, uint32_t frame, std::size_t segmentBytes) {
    const std::string where = " (frame " + std::to_string(frame) + ")";
    if (f.size() < 64)
        return "its RLE header is cut short" + where;
    const uint32_t n = le32(f.data());
    if (n < 1 || n > 15)
        return "its RLE header declares " + std::to_string(n) + " segments" + where + ": damaged";
    for (uint32_t i = 0; i < n; ++i) {
        const uint32_t start = le32(&f[4 + 4 * i]);
        const uint32_t end = i + 1 < n ? le32(&f[8 + 4 * i]) : uint32_t(f.size());
        if (start < 64 || start > end || end > f.size())
            return "its RLE segment " + std::to_string(i + 1) + where +
                   " lies outside the frame's data: cut short or damaged";
        if (segmentBytes == 0)
            continue;
        std::size_t out = 0;
        for (uint32_t p = start; p < end && out < segmentBytes;) {
            const int u = static_cast<unsigned char>(f[p++]), c = u < 128 ? u : u - 256;  // signed
            if (c >= 0) {
                p += uint32_t(c) + 1;  // a literal run of c + 1 bytes
                if (p > end)
                    break;
                out += std::size_t(c) + 1;
            } else if (c != -128) {
                if (p++ >= end)
                    break;
                out += std::size_t(1 - c);  // one byte repeated 1 - c times
            }
        }
        if (out < segmentBytes)
            return "its RLE segment " + std::to_string(i + 1) + where + " gives " +
                   std::to_string(out) + " of the " + std::to_string(segmentBytes) +
                   " bytes it must: cut short";
    }
    return {};
}

// Every frame of compressed pixel data has a fragment, and every frame is whole: a JPEG family
// code stream ends with its end marker (one cut part-way, its DICOM lengths made to fit, decodes
// without error through libjpeg), an RLE frame's segments give all their bytes.
std::string checkFragments(DcmPixelData& pixels, uint32_t frames, Codec codec,
                           std::size_t rleSegmentBytes) {
    E_TransferSyntax xfer = EXS_Unknown;
    const DcmRepresentationParameter* param = nullptr;
    pixels.getOriginalRepresentationKey(xfer, param);
    DcmPixelSequence* seq = nullptr;
    if (pixels.getEncapsulatedRepresentation(xfer, param, seq).bad() || !seq)
        return "its compressed pixel data cannot be read";
    const unsigned long fragments = seq->card() > 0 ? seq->card() - 1 : 0;  // less the offset table
    if (fragments < frames)
        return "its compressed pixel data holds " + std::to_string(fragments) +
               " fragment(s) for " + std::to_string(frames) + " frame(s): frames are missing";
    DcmFileCache cache;
    if (codec == Codec::Rle) {  // one fragment a frame (PS3.5 A.4.2)
        std::vector<uint8_t> frame;
        for (unsigned long f = 1; f <= fragments; ++f) {
            DcmPixelItem* item = nullptr;
            if (seq->getItem(item, f).bad() || !item)
                return "its RLE data cannot be read (frame " + std::to_string(f) + ")";
            frame.assign(item->getLength(), 0);
            if (!frame.empty() &&
                item->getPartialValue(frame.data(), 0, Uint32(frame.size()), &cache).bad())
                return "its RLE data cannot be read (frame " + std::to_string(f) + ")";
            if (std::string problem = checkRleFrame(frame, uint32_t(f), rleSegmentBytes);
                !problem.empty())
                return problem;
        }
        return {};
    }
    const bool streams = codec == Codec::Jpeg || codec == Codec::JpegLs ||
                         codec == Codec::Jpeg2000 || codec == Codec::Htj2k;
    if (!streams)
        return {};
    std::vector<uint8_t> head(8), tail;
    uint32_t frame = 0;
    std::vector<uint8_t> previousTail;
    auto ended = [&]() -> std::string {
        if (frame > 0 && !endsWithEndMarker(previousTail))
            return "the compressed image of frame " + std::to_string(frame) +
                   " does not end with its end marker: cut short";
        return {};
    };
    for (unsigned long f = 1; f <= fragments; ++f) {
        DcmPixelItem* item = nullptr;
        if (seq->getItem(item, f).bad() || !item)
            return "its compressed pixel data cannot be read (fragment " + std::to_string(f) + ")";
        const Uint32 length = item->getLength();
        if (length == 0)
            continue;
        head.assign(std::min<Uint32>(length, 8), 0);
        tail.assign(std::min<Uint32>(length, 16), 0);
        if (item->getPartialValue(head.data(), 0, Uint32(head.size()), &cache).bad() ||
            item->getPartialValue(tail.data(), length - Uint32(tail.size()), Uint32(tail.size()),
                                  &cache)
                .bad())
            return "its compressed pixel data cannot be read (fragment " + std::to_string(f) + ")";
        if (f == 1 || startsCodeStream(head)) {
            if (std::string problem = ended(); !problem.empty())
                return problem;
            ++frame;
        }
        previousTail = tail;
    }
    return ended();
}

// Decodes every frame; empty when they all decode.
std::string decodeFrames(const std::string& path, DcmDataset& ds, Codec codec, unsigned bits,
                         const std::string& syntax) {
    if (codec == Codec::Jpeg2000) {
        quietLibraries();
        gdcm::ImageReader reader;
        reader.SetFileName(path.c_str());
        if (!reader.Read())
            return "its pixel data (" + syntax + ") cannot be read by the decoder";
        const gdcm::Image& image = reader.GetImage();
        std::vector<char> buffer(image.GetBufferLength());
        if (!image.GetBuffer(buffer.data()))
            return "its pixel data (" + syntax + ") does not decode: damaged";
        return {};
    }
    // DCMTK's RLE decoder takes whole bytes only; packed 1-bit frames are left to their fragments.
    if (codec == Codec::Jpeg || codec == Codec::JpegLs || (codec == Codec::Rle && bits % 8 == 0)) {
        registerDecoders();
        OFCondition c;
        try {
            c = ds.chooseRepresentation(EXS_LittleEndianExplicit, nullptr);
        } catch (const std::exception& e) {
            c = makeOFCondition(OFM_dcmdata, 1000, OF_error, e.what());
        }
        if (c.bad() || !ds.canWriteXfer(EXS_LittleEndianExplicit))
            return "its pixel data (" + syntax + ") does not decode (" + c.text() + "): damaged";
    }
    return {};
}

// The pixel data of an image against what its header says; empty when it holds together.
std::string checkPixels(const std::string& path, DcmFileFormat& ff, const InstanceHeader& h,
                        const std::string& name) {
    DcmDataset& ds = *ff.getDataset();
    DcmElement* pixels = nullptr;
    unsigned fixedBits = 0;  // Float and Double Float Pixel Data: 32 and 64 bits, one sample
    for (const auto& [key, bits] :
         {std::pair{DCM_PixelData, 0u}, std::pair{DCM_FloatPixelData, 32u},
          std::pair{DCM_DoubleFloatPixelData, 64u}})
        if (ds.findAndGetElement(key, pixels).good() && pixels) {
            fixedBits = bits;
            break;
        }
    if (!pixels) {
        if (dcmIsImageStorageSOPClassUID(h.sopClassUid.c_str()))
            return "an image without pixel data: cut short before its pixels";
        return {};
    }
    Uint16 rows = 0, columns = 0, bitsAllocated = 0, samples = 1;
    ds.findAndGetUint16(DCM_Rows, rows);
    ds.findAndGetUint16(DCM_Columns, columns);
    ds.findAndGetUint16(DCM_BitsAllocated, bitsAllocated);
    ds.findAndGetUint16(DCM_SamplesPerPixel, samples);
    const unsigned bits = fixedBits ? fixedBits : bitsAllocated;
    if (rows == 0 || columns == 0 || bits == 0 || samples == 0)
        return "its pixel data has no Rows, Columns, Bits Allocated or Samples per Pixel";
    long frames = 1;
    OFString framesText;
    if (ds.findAndGetOFString(DCM_NumberOfFrames, framesText).good() && !framesText.empty()) {
        char* end = nullptr;
        frames = std::strtol(framesText.c_str(), &end, 10);
        if (*end != '\0' || frames < 1 || frames > long(UINT32_MAX >> 1))
            return "its Number of Frames \"" + std::string(framesText.c_str()) +
                   "\" is not a positive number";
    }
    const double needed = std::ceil(double(rows) * columns * double(frames) * samples * bits / 8);
    const std::string picture = std::to_string(columns) + "x" + std::to_string(rows) + " pixels" +
                                (frames > 1 ? " in " + std::to_string(frames) + " frames" : "") +
                                (samples > 1 ? " of " + std::to_string(samples) + " samples" : "") +
                                " of " + std::to_string(bits) + " bits";
    const E_TransferSyntax xfer = ds.getOriginalXfer();
    if (fixedBits || !DcmXfer(xfer).isEncapsulated()) {
        const double stored = pixels->getLength();
        if (stored < needed)
            return "its pixel data holds " + std::to_string(std::uint64_t(stored)) +
                   " bytes where " + picture + " need " + std::to_string(std::uint64_t(needed)) +
                   ": cut short, or its header was edited";
        return {};
    }
    const std::string syntax = DcmXfer(xfer).getXferName();
    const Codec codec = codecOf(DcmXfer(xfer).getXferID());
    PixelModule m;
    m.rows = rows;
    m.columns = columns;
    m.frames = uint32_t(frames);
    checkEncapsulatedPixels(ds, m, bits, samples, name);  // before any decoder: see the header
    auto* pd = dynamic_cast<DcmPixelData*>(pixels);
    if (!pd)
        return "its compressed pixel data cannot be read";
    const std::size_t rleSegmentBytes = bits % 8 == 0 ? std::size_t(rows) * columns : 0;
    if (std::string problem = checkFragments(*pd, uint32_t(frames), codec, rleSegmentBytes);
        !problem.empty())
        return problem;
    if (needed > double(kDefaultMaxDecodedBytes))
        return picture + " would take " + megabytes(needed) +
               " once decoded, more than this program decodes (" +
               megabytes(double(kDefaultMaxDecodedBytes)) + ")";
    return decodeFrames(path, ds, codec, bits, syntax);
}

}  // namespace

bool isDicomUid(const std::string& uid) {
    if (uid.empty() || uid.size() > 64 || uid.front() == '.' || uid.back() == '.')
        return false;
    for (std::size_t i = 0; i < uid.size(); ++i) {
        const char c = uid[i];
        if (c == '.' ? uid[i - 1] == '.' : !(c >= '0' && c <= '9'))
            return false;
    }
    return true;
}

InstanceHeader readInstanceHeader(const std::string& path, DicomProbe* probeOut) {
    quietDcmtk();
    const DicomProbe probe = probeDicomFile(path);
    if (probeOut)
        *probeOut = probe;
    if (!probe.ok())
        return {};  // damaged files never reach DCMTK (io/DicomFile.h)
    DcmFileFormat ff;
    try {
        if (ff.loadFileUntilTag(path.c_str(), EXS_Unknown, EGL_noChange, DCM_MaxReadLength,
                                ERM_autoDetect, DCM_PixelData)
                .bad())
            return {};
    } catch (const std::exception&) {
        return {};
    }
    return headerOf(ff);
}

InstanceHeader verifyDicomInstance(const std::string& path, const InstanceName& name) {
    quietDcmtk();
    DcmFileFormat ff;
    DicomProbe probe;
    const OFCondition loaded = loadDicomFile(ff, path, DCM_MaxReadLength, ERM_autoDetect, &probe);
    InstanceHeader h = headerOf(ff);
    if (loaded.bad()) {
        // What the probe saw before the damage names the file (DCMTK never parses it then).
        for (auto [uid, seen] : {std::pair{&h.studyUid, &probe.studyUid},
                                 std::pair{&h.series.seriesUid, &probe.seriesUid},
                                 std::pair{&h.sopUid, &probe.sopUid}})
            if (uid->empty())
                *uid = *seen;
        throw InputError(name(h) + ": " + loadFailure(probe, loaded));
    }
    if (const std::string problem = checkPixels(path, ff, h, name(h)); !problem.empty())
        throw InputError(name(h) + ": " + problem);
    return h;
}

}  // namespace clearview::io
