#include "io/DicomSeries.h"

#include <itkGDCMImageIO.h>
#include <itkImage.h>
#include <itkImageFileReader.h>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>

#include "core/BlockAverage.h"
#include "core/Error.h"
#include "core/FreshMemory.h"
#include "core/Parallel.h"
#include "core/Volume.h"
#include "io/DicomFile.h"
#include "io/DicomText.h"
#include "io/ItkGrid.h"
#include "io/LibraryLogs.h"
#include "io/SeriesSummary.h"
#include "io/SliceGeometry.h"
#include "io/VoxelData.h"

namespace clearview::io {

namespace {

using FloatImage = itk::Image<float, 3>;

// A decimal or integer string's value (DS, IS); nullopt when it is empty or not a number.
std::optional<double> tagNumber(DcmDataset* ds, const DcmTagKey& key) {
    const std::string s = dicomString(ds, key);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end == s.c_str() || !std::isfinite(v))
        return std::nullopt;
    return v;
}

// One file's pixels as real numbers (GDCM applies the rescale slope and intercept).
FloatImage::Pointer decode(const std::string& file) {
    auto reader = itk::ImageFileReader<FloatImage>::New();
    reader->SetFileName(file);
    reader->SetImageIO(itk::GDCMImageIO::New());
    try {
        reader->Update();
    } catch (const itk::ExceptionObject& e) {
        throw InputError(file + ": cannot decode its pixel data (transfer syntax " +
                         dicomTransferSyntax(file) + ": " + e.GetDescription() + ")");
    }
    return reader->GetOutput();
}

// Real values into int16, counting (not wrapping) what lies beyond.
struct Clipping {
    std::size_t voxels = 0;
    double lowest = 0, highest = 0;
    void add(const Clipping& o) {
        if (o.voxels == 0)
            return;
        lowest = voxels == 0 ? o.lowest : std::min(lowest, o.lowest);
        highest = voxels == 0 ? o.highest : std::max(highest, o.highest);
        voxels += o.voxels;
    }
    void store(const float* from, std::size_t n, int16_t* to, const std::string& file) {
        for (std::size_t i = 0; i < n; ++i) {
            const float x = from[i];
            if (!std::isfinite(x))
                throw InputError(file + ": a pixel value is not a number (NaN or infinite)");
            if (x < float(kVoxelMin) || x > float(kVoxelMax)) {
                lowest = voxels == 0 ? x : std::min(lowest, double(x));
                highest = voxels == 0 ? x : std::max(highest, double(x));
                ++voxels;
            }
            // std::lround's rounding (halves away from zero) without its library call: the
            // fraction of a clamped value is exact in float.
            const float c = std::clamp(x, float(kVoxelMin), float(kVoxelMax));
            const int whole = int(c);
            const float fraction = c - float(whole);
            to[i] = int16_t(whole + (fraction >= 0.5f) - (fraction <= -0.5f));
        }
    }
};

// The threads that read a series' files: those of the one thread setting (core/Parallel.h,
// workerThreads: every core unless set), the caller's thread among them.
unsigned fileThreads() {
    return unsigned(workerThreads());
}

// job(k) for every k in [0, n), the files handed out one at a time to fileThreads() threads, the
// caller's among them, each with its own decoder objects. Only the caller's thread reports
// `progress` (the fraction of files done; it may touch the caller's state), between its files;
// a false from it stops the others after their file and throws Cancelled. Where files fail, the
// first of them in order is reported, as one thread reading them in order would: once file k has
// failed, only the files before k are still read.
//
// The first file is read on the caller's thread before any other starts: ITK sets up its object
// factories on first use, and not safely from two threads at once (Debian's ITK asserts in
// ObjectFactoryBase::RegisterInternal when two decoders are its first).
void forEachFile(std::size_t n, const Progress& progress,
                 const std::function<void(std::size_t)>& job) {
    std::atomic<std::size_t> next{0}, done{0}, limit{n};
    std::atomic<bool> cancelled{false};
    std::mutex failuresMutex;
    std::map<std::size_t, std::exception_ptr> failures;
    // Takes the next file and reads it; false when none is left.
    auto step = [&](bool caller) {
        const std::size_t k = next.fetch_add(1);
        if (k >= n)
            return false;
        if (k >= limit)
            return true;
        try {
            job(k);
        } catch (...) {
            const std::lock_guard<std::mutex> lock(failuresMutex);
            failures.emplace(k, std::current_exception());
            std::size_t l = limit.load();
            while (k < l && !limit.compare_exchange_weak(l, k)) {
            }
        }
        ++done;
        if (caller && progress && !progress(double(done) / double(n)))
            cancelled = true;
        return true;
    };
    auto work = [&](bool caller) {
        while (!cancelled && step(caller)) {
        }
    };
    step(true);
    std::vector<std::thread> others;
    for (unsigned t = 1; t < fileThreads() && t < n; ++t) {
        try {
            others.emplace_back(work, false);
        } catch (const std::system_error&) {
            break;  // no thread to be had: the files go to the threads there are
        }
    }
    work(true);
    for (std::thread& t : others)
        t.join();
    if (!failures.empty())
        std::rethrow_exception(failures.begin()->second);
    if (cancelled)
        throw Cancelled();
}

// Slice Thickness and X-Ray Tube Current as every file of the series gives them (they can differ
// from slice to slice: the Study Information lists each value).
void acquisitionValues(const std::vector<std::string>& files, StudyInfo& study) {
    std::vector<std::optional<double>> thickness(files.size()), current(files.size());
    forEachFile(files.size(), {}, [&](std::size_t k) {
        DcmFileFormat ff;
        if (!loadDicomFile(ff, files[k], 1024).good())
            return;
        thickness[k] = tagNumber(ff.getDataset(), DCM_SliceThickness);
        current[k] = tagNumber(ff.getDataset(), DCM_XRayTubeCurrent);
    });
    auto distinct = [](const std::vector<std::optional<double>>& values) {
        std::vector<double> out;
        for (const auto& v : values)
            if (v && std::find(out.begin(), out.end(), *v) == out.end())
                out.push_back(*v);
        std::sort(out.begin(), out.end());
        return out;
    };
    study.sliceThicknessesMm = distinct(thickness);
    study.tubeCurrentsMa = distinct(current);
}

}  // namespace

std::vector<SeriesEntry> listDicomSeries(const std::string& folder) {
    quietLibraries();
    std::vector<SeriesEntry> out;
    for (SeriesEntry& e : scanDicomFolder(folder).series)
        if (e.images)
            out.push_back(std::move(e));
    if (out.empty())
        throw InputError(folder + ": no DICOM image series found in this folder");
    return out;
}

std::size_t chooseSeries(const std::vector<SeriesEntry>& series, const std::string& selector,
                         std::string& choice) {
    auto describe = [&](std::size_t i) {
        const SeriesEntry& e = series[i];
        return "series " + std::to_string(i + 1) + " of " + std::to_string(series.size()) + " (" +
               (e.modality.empty() ? "?" : e.modality) + ", " + std::to_string(e.files) +
               " slices" + (e.description.empty() ? "" : ", \"" + e.description + "\"") +
               (e.seriesUid.empty() ? ", no series UID" : ", UID " + e.seriesUid) + ")";
    };
    if (!selector.empty()) {
        std::vector<std::size_t> byUid;
        for (std::size_t i = 0; i < series.size(); ++i)
            if (series[i].seriesUid == selector)
                byUid.push_back(i);
        if (byUid.size() == 1) {
            choice = "using " + describe(byUid[0]);
            return byUid[0];
        }
        if (byUid.size() > 1) {
            std::string numbers;
            for (std::size_t i : byUid)
                numbers += (numbers.empty() ? "" : ", ") + std::to_string(i + 1);
            throw InputError("the series UID " + selector + " is shared here by " +
                             std::to_string(byUid.size()) +
                             " series of different studies or frames of reference (numbers " +
                             numbers + "): choose one by its number");
        }
        char* end = nullptr;
        const long n = std::strtol(selector.c_str(), &end, 10);
        if (end && *end == '\0' && n >= 1 && std::size_t(n) <= series.size()) {
            choice = "using " + describe(std::size_t(n - 1));
            return std::size_t(n - 1);
        }
        throw InputError("no series \"" + selector + "\" here; there are " +
                         std::to_string(series.size()) + " (numbers 1.." +
                         std::to_string(series.size()) + ")");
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
             (series.size() > 1 ? (bestCt ? ": the CT series with the most slices"
                                          : ": the series with the most slices")
                                : "");
    return best;
}

namespace {

Volume readSeries(const std::string& folder, const std::string& selector, const Progress& progress,
                  std::string* choiceOut, std::size_t budgetBytes, const ReductionPlan& reduce,
                  bool fillGaps);

}  // namespace

Volume readDicomSeries(const std::string& folder, const std::string& selector,
                       const Progress& progress, std::string* choiceOut, std::size_t budgetBytes,
                       const ReductionPlan& reduce, bool fillGaps) {
    // A failed allocation anywhere in the read says how much was needed, never a bare bad_alloc.
    return readingFile(folder, [&] {
        return readSeries(folder, selector, progress, choiceOut, budgetBytes, reduce, fillGaps);
    });
}

namespace {

Volume readSeries(const std::string& folder, const std::string& selector, const Progress& progress,
                  std::string* choiceOut, std::size_t budgetBytes, const ReductionPlan& reduce,
                  bool fillGaps) {
    quietLibraries();
    const std::size_t budget = volumeBudgetOrDefault(budgetBytes);
    // Scanning the folder takes the first tenth of the progress bar, reading the slices the rest.
    auto part = [&](double from, double to) -> Progress {
        if (!progress)
            return {};
        return [=](double f) { return progress(from + (to - from) * f); };
    };
    const FolderScan scan = scanDicomFolder(folder, part(0, 0.1));
    std::vector<SeriesEntry> series;
    for (const SeriesEntry& e : scan.series)
        if (e.images)
            series.push_back(e);
    if (series.empty())
        throw InputError(
            folder + ": no DICOM image series found in this folder" +
            (scan.skippedFiles ? " (" + scan.notice(folder).substr(folder.size() + 2) + ")" : ""));
    std::string choice;
    const SeriesEntry& entry = series[chooseSeries(series, selector, choice)];
    if (choiceOut)
        *choiceOut = choice;

    if (!entry.damaged.empty())
        throw InputError(entry.damaged.front() +
                         (entry.damaged.size() > 1
                              ? " (and " + std::to_string(entry.damaged.size() - 1) +
                                    " more damaged files in this series)"
                              : ""));
    std::vector<std::string> files = entry.paths;
    if (files.empty())
        throw InputError(folder + ": series " + entry.seriesUid + " has no readable files");
    std::vector<std::string> notices;
    if (const std::string skipped = scan.notice(folder); !skipped.empty())
        notices.push_back(skipped);
    for (const std::string& n : entry.notices)
        notices.push_back(folder + ": " + n);

    // Every slice's file must be whole, its pixel module consistent with the others', and the
    // whole series within the budget: decided from the headers, before any decoder allocates.
    std::vector<PixelModule> modules(files.size());
    forEachFile(files.size(), {},
                [&](std::size_t k) { modules[k] = checkSliceFile(files[k], 2 * budget); });
    PixelModule first;
    for (std::size_t k = 0; k < files.size(); ++k) {
        const PixelModule& m = modules[k];
        if (k == 0)
            first = m;
        else if (m.rows != first.rows || m.columns != first.columns)
            throw InputError(folder + ": the series mixes matrix sizes (" +
                             std::to_string(first.columns) + "x" + std::to_string(first.rows) +
                             " and " + std::to_string(m.columns) + "x" + std::to_string(m.rows) +
                             " in " + files[k] + ")");
        if (files.size() > 1 && m.frames > 1)
            throw InputError(files[k] + ": holds " + std::to_string(m.frames) + " frames among " +
                             std::to_string(files.size()) +
                             " files of one series: open the multi-frame file by itself");
    }
    // Geometry from the tags, one validator for every series (io/SliceGeometry.h).
    std::vector<SlicePlacement> placements;
    bool resample = false;
    SliceSurvey survey;
    double resampledVoxels = 0;
    if (files.size() > 1) {
        std::vector<PlacementTags> tags(files.size());
        forEachFile(files.size(), {},
                    [&](std::size_t k) { tags[k] = readPlacementTags(files[k]); });
        for (std::size_t k = 0; k < files.size(); ++k) {
            const PlacementTags& t = tags[k];
            if (!t.placement)
                throw InputError(files[k] + ": " + t.problem +
                                 (t.absent ? ": the slice cannot be placed in the patient" : ""));
            placements.push_back(*t.placement);
        }
        const SeriesLayout layout = layoutSeries(placements, files, folder);
        std::vector<std::string> sortedFiles;
        std::vector<SlicePlacement> sortedPlacements;
        for (std::size_t k : layout.order) {
            sortedFiles.push_back(files[k]);
            sortedPlacements.push_back(placements[k]);
        }
        files = std::move(sortedFiles);
        placements = std::move(sortedPlacements);
        for (const std::string& n : layout.notices)
            notices.push_back(folder + ": " + n);
        try {
            survey = surveySlices(placements, fillGaps);
            resample = !survey.regular;
            // The resampled grid is decided (and refused) before the slices are decoded.
            if (resample)
                resampledVoxels =
                    double(resampledGrid(placements, first.columns, first.rows).voxelCount());
        } catch (const InputError& e) {
            throw InputError(folder + ": " + e.what());
        }
    } else {
        const PlacementTags t = readPlacementTags(files.front());
        if (!t.placement && !t.absent)
            throw InputError(files.front() + ": " + t.problem);
    }
    // A regular stack's grid comes straight from the tags, known before any pixel is decoded; so is
    // the reduction it needs, if any.
    Grid stackGrid;
    std::array<int, 3> factors{1, 1, 1};
    if (files.size() > 1 && !resample) {
        const SlicePlacement& f = placements.front();
        const Vec3 n = normalize(cross(f.rowDirection, f.colDirection));
        stackGrid.dims = {first.columns, first.rows, int(files.size())};
        stackGrid.origin = f.position;
        stackGrid.direction = Mat3::fromColumns(f.rowDirection, f.colDirection, n);
        stackGrid.spacing = {
            f.columnSpacing, f.rowSpacing,
            dot(placements.back().position - f.position, n) / double(placements.size() - 1)};
        if (reduce)
            factors = reduce(stackGrid);
    }
    const bool reducing = factors != std::array<int, 3>{1, 1, 1};
    const std::size_t plane = std::size_t(first.rows) * first.columns;
    if (reducing) {
        // Held at once: the reduced volume, one slab of decoded slices, and one file as floats.
        const Grid reduced = blockAveragedGrid(stackGrid, factors);
        checkReadAllowance(
            folder, {double(reduced.dims[0]), double(reduced.dims[1]), double(reduced.dims[2])}, 1,
            sizeof(int16_t), budget,
            double(plane) * factors[2] * sizeof(int16_t) +
                double(first.decodedBytes()) * 2 * fileThreads());
    } else {
        // Held at once: the int16 stack, a resampled grid, and a file decoded as floats per
        // thread.
        checkReadAllowance(
            folder,
            {double(first.columns), double(first.rows), double(files.size()) * first.frames}, 1,
            sizeof(int16_t), budget,
            resampledVoxels * sizeof(int16_t) +
                double(first.decodedBytes()) * 2 * (files.size() > 1 ? fileThreads() : 1));
    }

    // Decoding, slice by slice, into the volume: real values, clipped (and counted) to int16.
    Volume v;
    Clipping clipping;
    const Progress reading = part(0.1, 1.0);
    if (files.size() == 1) {
        if (reading && !reading(0))
            throw Cancelled();
        const FloatImage::Pointer img = decode(files.front());
        v.grid = gridOf(img);
        validateGrid(v.grid, files.front());
        if (v.grid.dims[0] != first.columns || v.grid.dims[1] != first.rows)
            throw InputError(files.front() + ": decoded as " + std::to_string(v.grid.dims[0]) +
                             "x" + std::to_string(v.grid.dims[1]) +
                             " pixels where its header says " + std::to_string(first.columns) +
                             "x" + std::to_string(first.rows));
        v.voxels = freshVector<int16_t>(v.grid.voxelCount());
        clipping.store(img->GetBufferPointer(), v.voxels.size(), v.voxels.data(), files.front());
    } else {
        // Without a reduction the slab is the whole stack; with one, factors[2] slices, averaged
        // into one plane of the reduced volume each time it is full.
        const Grid target = reducing ? blockAveragedGrid(stackGrid, factors) : Grid{};
        std::vector<int16_t> slab =
            freshVector<int16_t>(plane * (reducing ? std::size_t(factors[2]) : files.size()));
        if (reducing)
            v.voxels = freshVector<int16_t>(target.voxelCount());
        // The slab's files decoded on every core (forEachFile), each into its own plane; a
        // clipping count per file, added up in order.
        const std::size_t slabFiles = reducing ? std::size_t(factors[2]) : files.size();
        std::vector<Clipping> clipped(files.size());
        for (std::size_t k0 = 0; k0 < files.size(); k0 += slabFiles) {
            const std::size_t count = std::min(slabFiles, files.size() - k0);
            forEachFile(
                count,
                [&](double f) {
                    return !reading ||
                           reading((double(k0) + f * double(count)) / double(files.size()));
                },
                [&](std::size_t n) {
                    const std::size_t k = k0 + n;
                    const FloatImage::Pointer img = decode(files[k]);
                    const auto size = img->GetLargestPossibleRegion().GetSize();
                    if (size[0] != first.columns || size[1] != first.rows || size[2] != 1)
                        throw InputError(
                            files[k] + ": decoded as " + std::to_string(size[0]) + "x" +
                            std::to_string(size[1]) + "x" + std::to_string(size[2]) +
                            " pixels where its header says " + std::to_string(first.columns) + "x" +
                            std::to_string(first.rows));
                    clipped[k].store(img->GetBufferPointer(), plane, slab.data() + n * plane,
                                     files[k]);
                });
            if (reducing)
                averageSlab(slab.data(), int(count), first.columns, first.rows, factors,
                            &v.voxels[target.linearIndex(0, 0, int(k0 / slabFiles))]);
        }
        for (const Clipping& c : clipped)
            clipping.add(c);
        if (reducing) {
            v.grid = target;
            v.reconstructions.push_back(reductionLine(target, factors));
        } else if (!resample) {
            v.grid = stackGrid;
            v.voxels = std::move(slab);
        } else {
            const int16_t outside = *std::min_element(slab.begin(), slab.end());
            Volume resampled = resampleSlices(placements, slab, first.columns, first.rows, outside,
                                              std::size_t(1) << 31, survey.gaps);
            v.grid = resampled.grid;
            v.voxels = std::move(resampled.voxels);
            v.gaps = std::move(resampled.gaps);
        }
        for (const std::string& n : survey.notices)
            notices.push_back(n);
        v.reconstructions.insert(v.reconstructions.begin(), survey.reconstructions.begin(),
                                 survey.reconstructions.end());
        validateGrid(v.grid, folder);
    }
    if (reading && !reading(1.0))
        throw Cancelled();
    if (clipping.voxels > 0) {
        char range[96];
        std::snprintf(range, sizeof range, "%.0f to %.0f", clipping.lowest, clipping.highest);
        notices.push_back(folder + ": " + std::to_string(clipping.voxels) +
                          " voxel(s) hold values beyond the 16-bit range ClearView stores (-32768 "
                          "to 32767; in the "
                          "files, after the rescale slope and intercept: " +
                          range + "): they were clipped");
    }
    v.warnings = notices;

    DcmFileFormat ff;
    if (loadDicomFile(ff, files.front(), 1024).good()) {
        DcmDataset* ds = ff.getDataset();
        v.study.modality = dicomString(ds, DCM_Modality);
        v.study.seriesUid = dicomString(ds, DCM_SeriesInstanceUID);
        v.study.studyUid = dicomString(ds, DCM_StudyInstanceUID);
        v.study.seriesDescription = dicomString(ds, DCM_SeriesDescription);
        v.study.studyDescription = dicomString(ds, DCM_StudyDescription);
        v.study.studyDate = dicomString(ds, DCM_StudyDate);
        v.study.patientName = dicomString(ds, DCM_PatientName);
        v.study.patientId = dicomString(ds, DCM_PatientID);
        v.study.seriesNumber = parseSeriesNumber(dicomString(ds, DCM_SeriesNumber));
        v.study.kernel = dicomString(ds, DCM_ConvolutionKernel);
        v.study.kvp = dicomString(ds, DCM_KVP);
        v.study.patientPosition = dicomString(ds, DCM_PatientPosition);
    }
    acquisitionValues(files, v.study);
    v.study.slices = int(files.size());
    v.study.sourcePath = folder;
    v.study.files = files;
    return v;
}

}  // namespace

}  // namespace clearview::io
