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

#include <vtkImageData.h>
#include <vtkMatrix3x3.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkDataArray.h>
#include <vtkXMLImageDataReader.h>

#include <gdcmTrace.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "io/DicomFile.h"
#include "io/DicomHeaders.h"
#include "io/LibraryLogs.h"
#include "io/DicomSeg.h"
#include "io/NrrdReader.h"
#include "io/SlicerSegments.h"
#include "io/SliceGeometry.h"
#include "io/data/Error.h"

namespace cv::io {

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


void requireExisting(const std::string& path, bool folder) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(path + ": no such file or folder");
    if (folder && !fs::is_directory(path, ec)) throw InputError(path + ": not a folder");
    if (!folder && fs::is_directory(path, ec)) throw InputError(path + ": is a folder, not a file");
}

// ITK progress -> our callback, and our cancel -> ITK's abort.
class ProgressObserver : public itk::Command {
public:
    using Self = ProgressObserver;
    using Pointer = itk::SmartPointer<Self>;
    itkNewMacro(Self)
    Progress callback;
    bool cancelled = false;
    void Execute(itk::Object* caller, const itk::EventObject& e) override {
        auto* po = dynamic_cast<itk::ProcessObject*>(caller);
        if (!po || !itk::ProgressEvent().CheckEvent(&e) || !callback) return;
        if (!callback(po->GetProgress())) {
            cancelled = true;
            po->AbortGenerateDataOn();
        }
    }
    void Execute(const itk::Object*, const itk::EventObject&) override {}
};

template <typename Image>
Grid gridOf(const typename Image::Pointer& img) {
    Grid g;
    const auto size = img->GetLargestPossibleRegion().GetSize();
    for (int a = 0; a < 3; ++a) {
        g.dims[a] = int(size[a]);
        g.spacing[a] = img->GetSpacing()[a];
        g.origin[a] = img->GetOrigin()[a];
    }
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) g.direction.m[r][c] = img->GetDirection()(r, c);
    return g;
}

void validateGrid(const Grid& g, const std::string& path) {
    for (int a = 0; a < 3; ++a) {
        if (g.dims[a] < 1) throw InputError(path + ": the image has no voxels along axis " + std::to_string(a));
        if (!(g.spacing[a] > 0) || !std::isfinite(g.spacing[a]))
            throw InputError(path + ": voxel spacing " + std::to_string(g.spacing[a]) +
                             " mm along axis " + std::to_string(a) + " is not a positive number");
        if (!std::isfinite(g.origin[a])) throw InputError(path + ": the image origin is not a finite number");
    }
    const double det = determinant(g.direction);
    if (!std::isfinite(det) || std::abs(std::abs(det) - 1) > 1e-3)
        throw InputError(path + ": the image orientation is not a rotation (determinant " +
                         std::to_string(det) + ")");
    if (double(g.dims[0]) * g.dims[1] * g.dims[2] > double(kMaxVoxels))
        throw InputError(path + ": " + std::to_string(g.dims[0]) + "x" + std::to_string(g.dims[1]) +
                         "x" + std::to_string(g.dims[2]) + " voxels is more than this program accepts (" +
                         std::to_string(kMaxVoxels) + ")");
}

std::string tagString(DcmDataset* ds, const DcmTagKey& key) {
    OFString s;
    if (ds && ds->findAndGetOFStringArray(key, s).good()) return s.c_str();
    return {};
}

}  // namespace

std::vector<SeriesEntry> listDicomSeries(const std::string& folder) {
    quietLibraries();
    std::vector<SeriesEntry> out;
    for (SeriesEntry& e : scanDicomFolder(folder).series)
        if (e.images) out.push_back(std::move(e));
    if (out.empty()) throw InputError(folder + ": no DICOM image series found in this folder");
    return out;
}

std::size_t chooseSeries(const std::vector<SeriesEntry>& series, const std::string& selector,
                         std::string& choice) {
    auto describe = [&](std::size_t i) {
        const SeriesEntry& e = series[i];
        return "series " + std::to_string(i + 1) + " of " + std::to_string(series.size()) + " (" +
               (e.modality.empty() ? "?" : e.modality) + ", " + std::to_string(e.files) + " slices" +
               (e.description.empty() ? "" : ", \"" + e.description + "\"") +
               (e.uid.empty() ? ", no series UID" : ", UID " + e.uid) + ")";
    };
    if (!selector.empty()) {
        for (std::size_t i = 0; i < series.size(); ++i)
            if (series[i].uid == selector) {
                choice = "using " + describe(i);
                return i;
            }
        char* end = nullptr;
        const long n = std::strtol(selector.c_str(), &end, 10);
        if (end && *end == '\0' && n >= 1 && std::size_t(n) <= series.size()) {
            choice = "using " + describe(std::size_t(n - 1));
            return std::size_t(n - 1);
        }
        throw InputError("no series \"" + selector + "\" here; there are " + std::to_string(series.size()) +
                         " (numbers 1.." + std::to_string(series.size()) + ")");
    }
    std::size_t best = 0;
    bool bestCt = false;
    for (std::size_t i = 0; i < series.size(); ++i) {
        const bool ct = series[i].modality == "CT";
        if ((ct && !bestCt) || (ct == bestCt && series[i].files > series[best].files)) {
            best = i;
            bestCt = ct;
        }
    }
    choice = "using " + describe(best) +
             (series.size() > 1 ? (bestCt ? ": the CT series with the most slices" : ": the series with the most slices")
                                : "");
    return best;
}

Volume readDicomSeries(const std::string& folder, const std::string& selector,
                       const Progress& progress, std::string* choiceOut) {
    quietLibraries();
    // Scanning the folder takes the first tenth of the progress bar, reading the slices the rest.
    auto part = [&](double from, double to) -> Progress {
        if (!progress) return {};
        return [=](double f) { return progress(from + (to - from) * f); };
    };
    const FolderScan scan = scanDicomFolder(folder, part(0, 0.1));
    std::vector<SeriesEntry> series;
    for (const SeriesEntry& e : scan.series)
        if (e.images) series.push_back(e);
    if (series.empty()) throw InputError(folder + ": no DICOM image series found in this folder" +
                                         (scan.skippedFiles ? " (" + scan.notice(folder).substr(folder.size() + 2) + ")" : ""));
    std::string choice;
    const SeriesEntry& entry = series[chooseSeries(series, selector, choice)];
    if (choiceOut) *choiceOut = choice;

    if (!entry.damaged.empty())
        throw InputError(entry.damaged.front() + (entry.damaged.size() > 1 ? " (and " + std::to_string(entry.damaged.size() - 1) +
                                                                                  " more damaged files in this series)"
                                                                            : ""));
    std::vector<std::string> files = entry.paths;
    if (files.empty()) throw InputError(folder + ": series " + entry.uid + " has no readable files");

    // Every slice's file must be whole and its pixel module consistent with the others.
    std::optional<PixelModule> first;
    for (const std::string& f : files) {
        const PixelModule m = checkSliceFile(f);
        if (!first) first = m;
        else if (m.rows != first->rows || m.columns != first->columns)
            throw InputError(folder + ": the series mixes matrix sizes (" + std::to_string(first->columns) + "x" +
                             std::to_string(first->rows) + " and " + std::to_string(m.columns) + "x" +
                             std::to_string(m.rows) + " in " + f + ")");
    }

    // Our own order and geometry from the tags, when every slice has them.
    std::vector<SlicePlacement> placements;
    std::vector<std::string> notices;
    if (const std::string skipped = scan.notice(folder); !skipped.empty()) notices.push_back(skipped);
    for (const std::string& f : files) {
        const auto p = readPlacement(f);
        if (!p) {
            placements.clear();
            break;
        }
        placements.push_back(*p);
    }
    if (placements.size() == files.size() && files.size() > 1) {
        const std::vector<std::size_t> order = sortSlices(placements, folder);
        std::vector<std::string> sortedFiles;
        std::vector<SlicePlacement> sortedPlacements;
        const Vec3 n = normalize(cross(placements[0].rowDirection, placements[0].colDirection));
        int duplicates = 0;
        for (std::size_t k : order) {
            if (!sortedPlacements.empty() && dot(placements[k].position - sortedPlacements.back().position, n) < 1e-3) {
                ++duplicates;  // the same position twice: keep the first
                continue;
            }
            sortedFiles.push_back(files[k]);
            sortedPlacements.push_back(placements[k]);
        }
        if (duplicates > 0)
            notices.push_back(std::to_string(duplicates) + " slice(s) at a position already taken were left out");
        files = sortedFiles;
        placements = sortedPlacements;
    } else {
        placements.clear();
    }

    Volume v;
    auto reader = itk::ImageSeriesReader<ImageType>::New();
    auto gdcmIo = itk::GDCMImageIO::New();
    reader->SetImageIO(gdcmIo);
    reader->SetFileNames(files);
    auto observer = ProgressObserver::New();
    observer->callback = part(0.1, 1.0);
    reader->AddObserver(itk::ProgressEvent(), observer);
    try {
        reader->UpdateOutputInformation();
        validateGrid(gridOf<ImageType>(reader->GetOutput()), folder);
        reader->Update();
    } catch (const itk::ExceptionObject& e) {
        if (observer->cancelled) throw Cancelled();
        throw InputError(folder + ": cannot read series " + entry.uid + ", transfer syntax " +
                         dicomTransferSyntax(files.front()) + " (" + e.GetDescription() + ")");
    }
    if (observer->cancelled) throw Cancelled();
    ImageType::Pointer img = reader->GetOutput();
    v.grid = gridOf<ImageType>(img);
    validateGrid(v.grid, folder);
    v.voxels.assign(img->GetBufferPointer(), img->GetBufferPointer() + v.grid.voxelCount());

    if (!placements.empty() && int(placements.size()) == v.grid.dims[2]) {
        const SliceSurvey survey = surveySlices(placements);
        if (survey.regular) {
            // A regular stack: the grid comes straight from the tags.
            const SlicePlacement& f = placements.front();
            v.grid.origin = f.position;
            v.grid.direction = Mat3::fromColumns(f.rowDirection, f.colDirection, cross(f.rowDirection, f.colDirection));
            v.grid.spacing = {f.columnSpacing, f.rowSpacing,
                              dot(placements.back().position - f.position, cross(f.rowDirection, f.colDirection)) /
                                  double(placements.size() - 1)};
        } else {
            Volume resampled = resampleSlices(placements, v.voxels, v.grid.dims[0], v.grid.dims[1],
                                              *std::min_element(v.voxels.begin(), v.voxels.end()));
            v.grid = resampled.grid;
            v.voxels = std::move(resampled.voxels);
        }
        for (const std::string& n : survey.notices) notices.push_back(n);
        validateGrid(v.grid, folder);
    }
    v.warnings = notices;

    DcmFileFormat ff;
    if (loadDicomFile(ff, files.front(), 1024).good()) {
        DcmDataset* ds = ff.getDataset();
        v.study.modality = tagString(ds, DCM_Modality);
        v.study.seriesUid = tagString(ds, DCM_SeriesInstanceUID);
        v.study.studyUid = tagString(ds, DCM_StudyInstanceUID);
        v.study.seriesDescription = tagString(ds, DCM_SeriesDescription);
        v.study.studyDescription = tagString(ds, DCM_StudyDescription);
        v.study.studyDate = tagString(ds, DCM_StudyDate);
        v.study.patientName = tagString(ds, DCM_PatientName);
        v.study.patientId = tagString(ds, DCM_PatientID);
    }
    v.study.slices = int(files.size());
    v.study.sourcePath = folder;
    v.study.files = files;
    return v;
}

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                      [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

Volume readVti(const std::string& path) {
    vtkNew<vtkXMLImageDataReader> reader;
    if (!reader->CanReadFile(path.c_str())) throw InputError(path + ": not a VTK XML image file");
    reader->SetFileName(path.c_str());
    reader->Update();
    vtkImageData* img = reader->GetOutput();
    vtkDataArray* scalars = img ? img->GetPointData()->GetScalars() : nullptr;
    if (!scalars) throw InputError(path + ": the VTK image holds no scalar values");
    Volume v;
    int dims[3];
    img->GetDimensions(dims);
    double sp[3], org[3];
    img->GetSpacing(sp);
    img->GetOrigin(org);
    for (int a = 0; a < 3; ++a) {
        v.grid.dims[a] = dims[a];
        v.grid.spacing[a] = sp[a];
        v.grid.origin[a] = org[a];
    }
    vtkMatrix3x3* dir = img->GetDirectionMatrix();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) v.grid.direction.m[r][c] = dir->GetElement(r, c);
    validateGrid(v.grid, path);
    const vtkIdType n = scalars->GetNumberOfTuples();
    if (std::size_t(n) != v.grid.voxelCount()) throw InputError(path + ": voxel count does not match its dimensions");
    v.voxels.resize(std::size_t(n));
    for (vtkIdType i = 0; i < n; ++i)
        v.voxels[std::size_t(i)] = int16_t(std::clamp(scalars->GetComponent(i, 0), -32768.0, 32767.0));
    return v;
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
    if (endsWith(path, ".nii") || endsWith(path, ".nii.gz")) return itk::NiftiImageIO::New().GetPointer();
    if (endsWith(path, ".nrrd") || endsWith(path, ".nhdr")) return itk::NrrdImageIO::New().GetPointer();
    if (endsWith(path, ".mha") || endsWith(path, ".mhd")) return itk::MetaImageIO::New().GetPointer();
    if (dicomTransferSyntax(path).empty()) {  // not DICOM, damaged, or DICOM without an image
        DcmFileFormat ff;
        const bool parses = loadDicomFile(ff, path, 1024).good();
        if (!parses && !hasDicomMagic(path))
            throw InputError(path + ": not a volume format this program reads (NIfTI, NRRD, MetaImage, VTK XML image, DICOM)");
        if (!parses) checkSliceFile(path);  // names the damage
        throw InputError(path + ": a DICOM object without image pixel data (a report, a waveform, ...): not a volume "
                                "format this program reads");
    }
    checkSliceFile(path);
    return itk::GDCMImageIO::New().GetPointer();
}

template <typename Image>
typename Image::Pointer readItkImage(const std::string& path, const Progress& progress) {
    auto reader = itk::ImageFileReader<Image>::New();
    reader->SetFileName(path);
    reader->SetImageIO(imageIoFor(path));
    auto observer = ProgressObserver::New();
    observer->callback = progress;
    reader->AddObserver(itk::ProgressEvent(), observer);
    try {
        reader->UpdateOutputInformation();
        validateGrid(gridOf<Image>(reader->GetOutput()), path);
        reader->Update();
    } catch (const itk::ExceptionObject& e) {
        if (observer->cancelled) throw Cancelled();
        std::string why = e.GetDescription();
        if (why.find("Could not create IO object") != std::string::npos)
            why = "not a volume format this program reads (NIfTI, NRRD, MetaImage, VTK XML image)";
        throw InputError(path + ": " + why);
    }
    if (observer->cancelled) throw Cancelled();
    return reader->GetOutput();
}

}  // namespace

Volume readVolumeFile(const std::string& path, const Progress& progress) {
    quietLibraries();
    requireExisting(path, false);
    if (endsWith(path, ".vti")) return readVti(path);
    if (endsWith(path, ".nhdr") || endsWith(path, ".nrrd")) checkNrrdGeometry(path);
    const std::string syntax = dicomTransferSyntax(path);
    if (!syntax.empty()) checkSliceFile(path);  // its own message, before "cannot decode" below
    using FloatImage = itk::Image<float, 3>;
    FloatImage::Pointer img;
    try {
        img = readItkImage<FloatImage>(path, progress);
    } catch (const InputError&) {
        if (!syntax.empty())
            throw InputError(path + ": cannot decode its pixel data (transfer syntax " + syntax + ")");
        // ITK's NrrdIO rejects some headers that are common in practice; read those ourselves.
        if (!endsWith(path, ".nhdr") && !endsWith(path, ".nrrd")) throw;
        Volume v = readNrrd(path);
        validateGrid(v.grid, path);
        v.warnings.push_back(path + ": read by ClearView's own NRRD reader (ITK's NrrdIO refused "
                             "the header)");
        return v;
    }
    Volume v;
    v.grid = gridOf<FloatImage>(img);
    const float* data = img->GetBufferPointer();
    v.voxels.resize(v.grid.voxelCount());
    std::size_t clipped = 0;
    for (std::size_t i = 0; i < v.voxels.size(); ++i) {
        const float x = data[i];
        if (!std::isfinite(x))
            throw InputError(path + ": voxel " + std::to_string(i) + " is not a number (NaN or infinite)");
        if (x < -32768.0f || x > 32767.0f) ++clipped;
        v.voxels[i] = int16_t(std::lround(std::clamp(x, -32768.0f, 32767.0f)));
    }
    if (clipped > 0)
        v.warnings.push_back(path + ": " + std::to_string(clipped) + " voxel values beyond the 16-bit range were clipped");
    v.study.sourcePath = path;
    return v;
}

LabelMap readLabelMap(const std::string& path, const Progress& progress) {
    quietLibraries();
    requireExisting(path, false);
    if (isDicomSegmentation(path)) {
        if (progress && !progress(0)) throw Cancelled();
        return readDicomSegmentation(path);
    }
    NrrdHeader nrrd;
    if (endsWith(path, ".nhdr") || endsWith(path, ".nrrd")) {
        nrrd = checkNrrdGeometry(path);
        if (nrrd.layers > 1) {
            if (progress && !progress(0)) throw Cancelled();
            LabelMap m = slicerLayeredMap(readNrrdLabelLayers(path), path);
            validateGrid(m.grid, path);
            return m;
        }
    }
    LabelImageType::Pointer img = readItkImage<LabelImageType>(path, progress);
    LabelMap m;
    m.grid = gridOf<LabelImageType>(img);
    m.labels.assign(img->GetBufferPointer(), img->GetBufferPointer() + m.grid.voxelCount());
    m.sourcePath = path;
    std::vector<bool> present(65536, false);
    for (uint16_t l : m.labels) present[l] = true;
    for (int value = 1; value < 65536; ++value)
        if (present[std::size_t(value)])
            m.segments.push_back(Segment{value, "label " + std::to_string(value), labelColor(value)});
    applySlicerSegments(m, nrrd.keyValues, path);
    return m;
}

void applyLabelNames(LabelMap& labels, const std::string& tsvPath) {
    requireExisting(tsvPath, false);
    std::ifstream in(tsvPath);
    if (!in) throw InputError(tsvPath + ": cannot open the file");
    std::string line;
    int lineNo = 0, named = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty() || line[0] == '#') continue;
        const auto tab = line.find('\t');
        char* end = nullptr;
        const long value = tab == std::string::npos ? 0 : std::strtol(line.c_str(), &end, 10);
        if (tab == std::string::npos || end != line.c_str() + tab) {
            if (lineNo == 1) continue;  // a header line
            throw InputError(tsvPath + ": line " + std::to_string(lineNo) +
                             " is not \"label<TAB>name\"");
        }
        for (Segment& s : labels.segments)
            if (s.value == value) {
                s.name = line.substr(tab + 1);
                ++named;
            }
    }
    if (named == 0 && !labels.segments.empty())
        labels.warnings.push_back(tsvPath + " names none of the labels present in the map");
}

}  // namespace cv::io
