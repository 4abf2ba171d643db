#include "io/VolumeReaders.h"

#include <itkCommand.h>
#include <itkGDCMImageIO.h>
#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkImageSeriesReader.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>
#include <dcmtk/oflog/oflog.h>

#include <gdcmTrace.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "core/BoundedFile.h"
#include "core/Error.h"
#include "core/FreshMemory.h"
#include "io/DicomFile.h"
#include "io/DicomHeaders.h"
#include "io/DicomSeg.h"
#include "io/ImageHeaders.h"
#include "io/ItkGrid.h"
#include "io/LabelValues.h"
#include "io/LibraryLogs.h"
#include "io/MetaImageHeader.h"
#include "io/NiftiHeader.h"
#include "io/NrrdReader.h"
#include "io/SliceGeometry.h"
#include "io/SlicerSegments.h"
#include "io/VoxelData.h"
#include "io/VtiHeader.h"

namespace clearview::io {

namespace fs = std::filesystem;
using ImageType = itk::Image<int16_t, 3>;
using LabelImageType = itk::Image<uint16_t, 3>;

void quietLibraries() {
    static const bool once = [] {
        quietDcmtk();
        gdcm::Trace::SetWarning(false);
        gdcm::Trace::SetError(false);
        gdcm::Trace::SetDebug(false);
        itk::Object::GlobalWarningDisplayOff();
        return true;
    }();
    (void)once;
}

namespace {

// ITK progress -> our callback, and our cancel -> ITK's abort.
class ProgressObserver : public itk::Command {
  public:
    using Self = ProgressObserver;
    using Pointer = itk::SmartPointer<Self>;
    itkNewMacro(Self) Progress callback;
    bool cancelled = false;
    void Execute(itk::Object* caller, const itk::EventObject& e) override {
        auto* po = dynamic_cast<itk::ProcessObject*>(caller);
        if (!po || !itk::ProgressEvent().CheckEvent(&e) || !callback)
            return;
        if (!callback(po->GetProgress())) {
            cancelled = true;
            po->AbortGenerateDataOn();
        }
    }
    void Execute(const itk::Object*, const itk::EventObject&) override {}
};

}  // namespace

// listDicomSeries, chooseSeries and readDicomSeries: io/DicomSeries.cpp.

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                      [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

bool hasDicomMagic(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    char magic[4] = {};
    return f.seekg(128) && f.read(magic, 4) && std::equal(magic, magic + 4, "DICM");
}

// The ITK reader for `path`, chosen by its name; anything else must be DICOM that DCMTK parses
// cleanly and whose pixel module holds together, before GDCM sees it (Debian's GDCM aborts the
// program on some damaged files, and ITK's format probing would hand it any file).
itk::ImageIOBase::Pointer imageIoFor(const std::string& path) {
    if (endsWith(path, ".nii") || endsWith(path, ".nii.gz"))
        return itk::NiftiImageIO::New().GetPointer();
    if (endsWith(path, ".nrrd") || endsWith(path, ".nhdr"))
        return itk::NrrdImageIO::New().GetPointer();
    if (endsWith(path, ".mha") || endsWith(path, ".mhd"))
        return itk::MetaImageIO::New().GetPointer();
    if (dicomTransferSyntax(path).empty()) {  // not DICOM, damaged, or DICOM without an image
        DcmFileFormat ff;
        const bool parses = loadDicomFile(ff, path, 1024).good();
        if (!parses && !hasDicomMagic(path))
            throw InputError(path +
                             ": not a volume format this program reads (NIfTI, NRRD, MetaImage, "
                             "VTK XML image, DICOM)");
        if (!parses)
            checkSliceFile(path);  // names the damage
        throw InputError(
            path +
            ": a DICOM object without image pixel data (a report, a waveform, ...): not a volume "
            "format this program reads");
    }
    checkSliceFile(path);
    return itk::GDCMImageIO::New().GetPointer();
}

// A whole image through ITK as floats (DICOM files, NRRD encodings our decoder lacks), its size
// checked against the budget from the header first: ITK holds the stored values and the floats.
itk::Image<float, 3>::Pointer readItkImage(const std::string& path, const Progress& progress,
                                           std::size_t budgetBytes) {
    using FloatImage = itk::Image<float, 3>;
    auto reader = itk::ImageFileReader<FloatImage>::New();
    reader->SetFileName(path);
    reader->SetImageIO(imageIoFor(path));
    auto observer = ProgressObserver::New();
    observer->callback = progress;
    reader->AddObserver(itk::ProgressEvent(), observer);
    try {
        reader->UpdateOutputInformation();
        const Grid g = gridOf(reader->GetOutput());
        checkReadAllowance(path, {double(g.dims[0]), double(g.dims[1]), double(g.dims[2])}, 1,
                           8 + 2, budgetBytes);  // stored (up to 8 bytes), floats, our 16-bit copy
        validateGrid(g, path);
        reader->Update();
    } catch (const itk::MemoryAllocationError&) {
        throw InputError(notEnoughMemory(path, allowedReadBytes()));
    } catch (const itk::ExceptionObject& e) {
        if (observer->cancelled)
            throw Cancelled();
        std::string why = e.GetDescription();
        if (why.find("Could not create IO object") != std::string::npos)
            why = "not a volume format this program reads (NIfTI, NRRD, MetaImage, VTK XML image)";
        throw InputError(path + ": " + why);
    }
    if (observer->cancelled)
        throw Cancelled();
    return reader->GetOutput();
}

// The grid ITK's IO gives from the header alone, as itk::ImageFileReader would set it.
Grid itkGeometry(itk::ImageIOBase* io, const std::string& path) {
    try {
        io->SetFileName(path);
        io->ReadImageInformation();
    } catch (const itk::ExceptionObject& e) {
        throw InputError(path + ": " + e.GetDescription());
    }
    const unsigned nd = io->GetNumberOfDimensions();
    Grid g;
    for (unsigned a = 0; a < 3; ++a) {
        g.dims[a] = a < nd ? int(std::min<std::size_t>(io->GetDimensions(a), 2147483647)) : 1;
        g.spacing[int(a)] = a < nd ? io->GetSpacing(a) : 1;
        g.origin[int(a)] = a < nd ? io->GetOrigin(a) : 0;
        for (unsigned r = 0; r < 3; ++r)
            g.direction.m[r][a] = a < nd && r < nd ? io->GetDirection(a)[r] : (r == a ? 1 : 0);
    }
    return g;
}

enum class Kind { Nifti, Nrrd, MetaImage, Vti, Other };

Kind kindOf(const std::string& path) {
    if (endsWith(path, ".nii") || endsWith(path, ".nii.gz"))
        return Kind::Nifti;
    if (endsWith(path, ".nrrd") || endsWith(path, ".nhdr"))
        return Kind::Nrrd;
    if (endsWith(path, ".mha") || endsWith(path, ".mhd"))
        return Kind::MetaImage;
    if (endsWith(path, ".vti"))
        return Kind::Vti;
    return Kind::Other;
}

// An image file's voxels as our decoder reads them: where they lie, on which grid, and what the
// header made us note. Nothing of the voxels has been read or allocated.
struct ImageSource {
    Grid grid;
    VoxelData data;
    std::vector<std::string> notices;
    NrrdHeader nrrd;  // for NRRD files (Slicer's segment fields)
    bool orientationKnown = true;

    // The file places its voxels in no patient frame: its axes are taken as L, P, S, and said so.
    void orientationUnknownBecause(const std::string& notice) {
        grid.direction = Mat3::identity();
        orientationKnown = false;
        notices.push_back(notice);
    }
};

void expectSameDims(const Grid& itk, const VoxelData& ours, const std::string& path) {
    for (int a = 0; a < 3; ++a)
        if (std::size_t(itk.dims[a]) != ours.dims[a])
            throw InputError(path + ": the header is read two ways (" + voxelSize(ours.dims) +
                             " and " +
                             voxelSize({std::size_t(itk.dims[0]), std::size_t(itk.dims[1]),
                                        std::size_t(itk.dims[2])}) +
                             "); it is damaged or unusual");
}

ImageSource niftiSource(const std::string& path, std::size_t bytesPerValue,
                        std::size_t budgetBytes) {
    const bool gz = endsWith(path, ".gz");
    InputFile file(path, "");
    const std::string head =
        gz ? decompressedHead(path, kNiftiHeaderBytes) : file.readHead(kNiftiHeaderBytes);
    const NiftiHeader h = parseNiftiHeader(head, path, gz);
    ImageSource s;
    s.data = h.data;
    const auto& d = s.data.dims;
    checkReadAllowance(path, {double(d[0]), double(d[1]), double(d[2])}, 1, double(bytesPerValue),
                       budgetBytes);
    if (gz)
        checkVoxelParts(s.data, path);  // a stream that cannot be whole, before allocating
    if (!gz) {
        const std::uint64_t start = s.data.parts.front().offset;
        if (start >= file.size())
            throw InputError(path + ": the NIfTI voxel data should start at byte " +
                             std::to_string(start) + " (vox_offset), beyond the end of the file (" +
                             std::to_string(file.size()) + " bytes)");
        if (file.size() - start < s.data.bytes())
            throw InputError(path + ": the voxel data is truncated: the header declares " +
                             voxelSize(d) + " of " + nameOf(s.data.type) + " (" +
                             std::to_string(s.data.bytes()) + " bytes from byte " +
                             std::to_string(start) + "), the file holds " +
                             std::to_string(file.size() - start) + " bytes");
    }
    auto io = itk::NiftiImageIO::New();
    s.grid = itkGeometry(io, path);
    expectSameDims(s.grid, s.data, path);
    // Codes 0 are NIfTI's "method 1": voxel coordinates in no frame (ITK places them with the
    // identity, at 0).
    if (h.qform.code <= 0 && h.sform.code <= 0)
        s.orientationUnknownBecause(
            orientationUnknown(path, "its NIfTI qform_code and sform_code are both 0"));
    if (const double apart = niftiPlacementDisagreementMm(h); apart > 1.0) {
        // Which of the two ITK took: the nearer to its grid.
        auto distance = [&](const NiftiPlacement& p) {
            double worst = 0;
            for (const Vec3& c : s.grid.cornersLps())
                worst = std::max(worst, length(c - (p.matrix * s.grid.lpsToIndex(c) + p.offset)));
            return worst;
        };
        const bool sform = distance(h.sform) <= distance(h.qform);
        char text[64];
        std::snprintf(text, sizeof text, "%.1f", apart);
        s.notices.push_back(
            path +
            ": its two placements in the patient (the NIfTI sform and qform) disagree, by up to " +
            text + " mm at the image's corners; the " + (sform ? "sform" : "qform") +
            " was used. Check that the anatomy lies where expected");
    }
    return s;
}

ImageSource metaImageSource(const std::string& path, std::size_t bytesPerValue,
                            std::size_t budgetBytes) {
    InputFile file(path, "");
    const std::string text =
        file.readHead(std::size_t(std::min<std::uint64_t>(file.size(), kMaxHeaderBytes)));
    MetaImageHeader h = parseMetaImageHeader(text, path);
    ImageSource s;
    s.data = h.data;
    const auto& d = s.data.dims;
    checkReadAllowance(path, {double(d[0]), double(d[1]), double(d[2])}, 1, double(bytesPerValue),
                       budgetBytes);
    if (!h.local)
        for (VoxelPart& p : s.data.parts)
            p.file = dataFileBeside(path, p.file);
    checkVoxelParts(s.data, path);
    auto io = itk::MetaImageIO::New();
    s.grid = itkGeometry(io, path);
    expectSameDims(s.grid, s.data, path);
    if (!h.oriented)
        s.orientationUnknownBecause(
            orientationUnknown(path, "the MetaImage header gives no TransformMatrix"));
    return s;
}

ImageSource nrrdSource(const std::string& path, std::size_t bytesPerValue,
                       std::size_t budgetBytes) {
    ImageSource s;
    s.nrrd = checkNrrdGeometry(path);
    s.data = nrrdVoxelData(s.nrrd, path);
    const auto& d = s.data.dims;
    checkReadAllowance(path, {double(d[0]), double(d[1]), double(d[2])}, double(s.data.layers),
                       double(bytesPerValue), budgetBytes);
    checkVoxelParts(s.data, path);
    if (s.nrrd.layers > 1) {
        s.grid = nrrdGrid(s.nrrd);
    } else {
        // ITK's geometry where its NrrdIO takes the header; ours where it refuses one that is
        // common.
        try {
            auto io = itk::NrrdImageIO::New();
            s.grid = itkGeometry(io, path);
            expectSameDims(s.grid, s.data, path);
        } catch (const InputError&) {
            s.grid = nrrdGrid(s.nrrd);
            s.notices.push_back(
                path + ": read by ClearView's own NRRD reader (ITK's NrrdIO refused the header)");
        }
    }
    if (const std::string notice = nrrdOrientationNotice(s.nrrd, path); !notice.empty())
        s.orientationUnknownBecause(notice);
    return s;
}

ImageSource vtiSource(const std::string& path, std::size_t bytesPerValue, std::size_t budgetBytes) {
    InputFile file(path, "");
    // The XML up to the appended data's start mark; inline data make the whole file XML.
    std::string xml = file.readHead(std::size_t(std::min<std::uint64_t>(file.size(), 64u << 20)));
    bool whole = xml.size() == file.size();
    if (const auto app = xml.find("<AppendedData"); app != std::string::npos) {
        const auto mark = xml.find('_', app);
        if (mark != std::string::npos)
            xml.resize(mark + 1);
    } else if (!whole) {
        checkReadAllowance(path, {1, 1, 1}, 1, 0, budgetBytes, 2.0 * double(file.size()));
        xml = file.readAll();
        whole = true;
    }
    const VtiHeader h = parseVtiHeader(xml, path);
    const auto dims = h.dims();
    const bool textual = h.format != "appended" || h.appendedEncoding == "base64";
    checkReadAllowance(path, {double(dims[0]), double(dims[1]), double(dims[2])}, 1,
                       double(bytesPerValue), budgetBytes,
                       textual ? 2.0 * double(file.size()) : 0.0);
    std::shared_ptr<const std::string> bytes;
    if (textual)
        bytes = std::make_shared<const std::string>(
            whole && xml.size() == file.size() ? std::move(xml) : file.readAll());
    ImageSource s;
    s.data = vtiVoxelData(h, path, file.size(), bytes);
    checkVoxelParts(s.data, path);  // compressed blocks that cannot be whole, before allocating
    Grid& g = s.grid;
    for (int a = 0; a < 3; ++a)
        g.dims[a] = int(dims[std::size_t(a)]);
    g.spacing = h.spacing;
    g.direction = h.direction;
    // VTK's origin is that of index 0, not of the extent's first voxel.
    g.origin = h.origin + g.direction * Mat3::diagonal(h.spacing) *
                              Vec3{double(h.wholeExtent[0]), double(h.wholeExtent[2]),
                                   double(h.wholeExtent[4])};
    if (!h.directionGiven)
        s.orientationUnknownBecause(orientationUnknown(path, "the VTK image gives no Direction"));
    return s;
}

// The source of a NIfTI, NRRD, MetaImage or VTK image file; nullopt for other files (DICOM).
std::optional<ImageSource> imageSource(const std::string& path, std::size_t bytesPerValue,
                                       std::size_t budgetBytes) {
    switch (kindOf(path)) {
        case Kind::Nifti:
            return niftiSource(path, bytesPerValue, budgetBytes);
        case Kind::MetaImage:
            return metaImageSource(path, bytesPerValue, budgetBytes);
        case Kind::Vti:
            return vtiSource(path, bytesPerValue, budgetBytes);
        case Kind::Nrrd: {
            const NrrdHeader h = checkNrrdGeometry(path);
            if (h.encoding != "raw" && h.encoding != "gzip")
                return std::nullopt;  // ITK reads it
            return nrrdSource(path, bytesPerValue, budgetBytes);
        }
        case Kind::Other:
            return std::nullopt;
    }
    return std::nullopt;
}

// A file ITK reads whole (a single DICOM file, a NRRD in an encoding our decoder lacks): the notice
// when it gives no orientation, else "". A DICOM image without Image Orientation (Patient),
// anywhere in it (an enhanced file keeps it in its functional groups), is placed by GDCM with the
// identity.
std::string itkOrientationNotice(const std::string& path) {
    if (kindOf(path) == Kind::Nrrd)
        return nrrdOrientationNotice(checkNrrdGeometry(path), path);
    DcmFileFormat ff;
    if (loadDicomFile(ff, path, 1024).good() &&
        !ff.getDataset()->tagExistsWithValue(DCM_ImageOrientationPatient, OFTrue))
        return orientationUnknown(path, "the DICOM image has no Image Orientation (Patient)");
    return {};
}

Volume readVolume(const std::string& path, const Progress& progress, std::size_t budgetBytes,
                  const std::function<void(const Grid&)>& onGrid) {
    checkInputFile(path, "");
    if (std::optional<ImageSource> source = imageSource(path, sizeof(int16_t), budgetBytes)) {
        if (source->data.layers != 1)
            throw InputError(path + ": holds " + std::to_string(source->data.layers) +
                             " volumes (layers of a segmentation); open one volume at a time");
        validateGrid(source->grid, path);
        if (onGrid)
            onGrid(source->grid);
        Volume v;
        v.grid = source->grid;
        v.voxels = freshVector<int16_t>(v.grid.voxelCount());
        Int16Converter convert(v.voxels);
        decodeVoxels(source->data, path, std::ref(convert), progress);
        v.warnings = source->notices;
        v.orientationKnown = source->orientationKnown;
        if (const std::string clipped = convert.finish(path, source->data.dims); !clipped.empty())
            v.warnings.push_back(clipped);
        v.study.sourcePath = path;
        return v;
    }
    if (kindOf(path) == Kind::Nrrd)
        checkNrrdGeometry(path);
    const std::string syntax = dicomTransferSyntax(path);
    if (!syntax.empty())
        checkSliceFile(path);  // its own message, before "cannot decode" below
    itk::Image<float, 3>::Pointer img;
    try {
        img = readItkImage(path, progress, budgetBytes);
    } catch (const InputError&) {
        if (!syntax.empty())
            throw InputError(path + ": cannot decode its pixel data (transfer syntax " + syntax +
                             ")");
        throw;
    }
    Volume v;
    v.grid = gridOf(img);
    if (const std::string notice = itkOrientationNotice(path); !notice.empty()) {
        v.grid.direction = Mat3::identity();
        v.orientationKnown = false;
        v.warnings.push_back(notice);
    }
    validateGrid(v.grid, path);
    if (onGrid)
        onGrid(v.grid);
    v.voxels = freshVector<int16_t>(v.grid.voxelCount());
    Int16Converter convert(v.voxels);
    std::vector<double> chunk;
    const float* data = img->GetBufferPointer();
    for (std::size_t at = 0; at < v.voxels.size(); at += chunk.size()) {
        chunk.assign(data + at, data + std::min(v.voxels.size(), at + (std::size_t(1) << 16)));
        convert(chunk.data(), chunk.size(), at);
    }
    const std::array<std::size_t, 3> dims{std::size_t(v.grid.dims[0]), std::size_t(v.grid.dims[1]),
                                          std::size_t(v.grid.dims[2])};
    if (const std::string clipped = convert.finish(path, dims); !clipped.empty())
        v.warnings.push_back(clipped);
    v.study.sourcePath = path;
    return v;
}

LabelMap readLabels(const std::string& path, const Progress& progress, std::size_t budgetBytes) {
    checkInputFile(path, "the label map");
    if (isDicomSegmentation(path)) {
        if (progress && !progress(0))
            throw Cancelled();
        return readDicomSegmentation(path, budgetBytes);
    }
    if (kindOf(path) == Kind::Nrrd) {
        const NrrdHeader nrrd = checkNrrdGeometry(path);
        if (nrrd.layers > 1) {
            LabelMap m = slicerLayeredMap(readNrrdLabelLayers(path, budgetBytes, progress), path);
            validateGrid(m.grid, path);
            if (const std::string notice = nrrdOrientationNotice(nrrd, path); !notice.empty()) {
                m.orientationKnown = false;
                m.warnings.insert(m.warnings.begin(), notice);
            }
            return m;
        }
    }
    LabelMap m;
    m.sourcePath = path;
    LabelCheck check;
    std::map<std::string, std::string> keyValues;
    std::array<std::size_t, 3> dims{};
    if (std::optional<ImageSource> source = imageSource(path, sizeof(uint16_t), budgetBytes)) {
        if (source->data.layers != 1)
            throw InputError(path + ": a label map of several layers that is not a NRRD");
        validateGrid(source->grid, path);
        m.grid = source->grid;
        m.warnings = source->notices;
        m.orientationKnown = source->orientationKnown;
        m.labels = freshVector<uint16_t>(m.grid.voxelCount());
        decodeVoxels(
            source->data, path,
            [&](const double* values, std::size_t n, std::size_t first) {
                if (first + n > m.labels.size())
                    throw InputError(path + ": more values than voxels (internal error)");
                for (std::size_t k = 0; k < n; ++k)
                    m.labels[first + k] = check.take(values[k], first + k);
            },
            progress);
        dims = source->data.dims;
        keyValues = source->nrrd.keyValues;
    } else {
        const itk::Image<float, 3>::Pointer img = readItkImage(path, progress, budgetBytes);
        m.grid = gridOf(img);
        if (const std::string notice = itkOrientationNotice(path); !notice.empty()) {
            m.grid.direction = Mat3::identity();
            m.orientationKnown = false;
            m.warnings.push_back(notice);
        }
        validateGrid(m.grid, path);
        m.labels = freshVector<uint16_t>(m.grid.voxelCount());
        const float* data = img->GetBufferPointer();
        for (std::size_t n = 0; n < m.labels.size(); ++n)
            m.labels[n] = check.take(data[n], n);
        dims = {std::size_t(m.grid.dims[0]), std::size_t(m.grid.dims[1]),
                std::size_t(m.grid.dims[2])};
        if (kindOf(path) == Kind::Nrrd)
            keyValues = checkNrrdGeometry(path).keyValues;
    }
    check.finish(path, dims);
    std::vector<bool> present(65536, false);
    for (uint16_t l : m.labels)
        present[l] = true;
    for (int value = 1; value < 65536; ++value)
        if (present[std::size_t(value)])
            m.segments.push_back(
                Segment{value, "label " + std::to_string(value), labelColor(value)});
    applySlicerSegments(m, keyValues, path);
    return m;
}

}  // namespace

Volume readVolumeFile(const std::string& path, const Progress& progress, std::size_t budgetBytes,
                      const std::function<void(const Grid&)>& onGrid) {
    quietLibraries();
    return readingFile(path, [&] { return readVolume(path, progress, budgetBytes, onGrid); });
}

LabelMap readLabelMap(const std::string& path, const Progress& progress, std::size_t budgetBytes) {
    quietLibraries();
    return readingFile(path, [&] { return readLabels(path, progress, budgetBytes); });
}

void applyLabelNames(LabelMap& labels, const std::string& tsvPath) {
    const std::map<int, std::string> names =
        parseLabelNames(readWholeFile(tsvPath, "the label names file", kMaxTextFileBytes), tsvPath);
    int named = 0;
    for (Segment& s : labels.segments)
        if (const auto it = names.find(s.value); it != names.end()) {
            s.name = it->second;
            ++named;
        }
    if (named == 0 && !labels.segments.empty())
        labels.warnings.push_back(tsvPath + " names none of the labels present in the map");
}

}  // namespace clearview::io
