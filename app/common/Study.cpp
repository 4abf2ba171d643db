#include "app/common/Study.h"

#include "app/common/MadeSegments.h"
#include "app/common/SegmentColors.h"

#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/Error.h"
#include "core/NoData.h"
#include "io/DicomSeg.h"
#include "io/VoxelData.h"
#include "segmentation/LabelOps.h"
#include "segmentation/ValueScale.h"

#ifndef CLEARVIEW_SAMPLE_DIR
#define CLEARVIEW_SAMPLE_DIR "resources/samples"
#endif

namespace clearview::app {

namespace fs = std::filesystem;

namespace {

// Labels on the volume's grid where the volume has no data (planes of a gap) go: a segment is
// not shown where the CT it was drawn on has nothing. Returns how many voxels were cleared.
std::size_t clearNoData(LabelMap& labels, const Volume& volume) {
    std::vector<std::vector<uint16_t>*> layers{&labels.labels};
    for (std::vector<uint16_t>& more : labels.moreLayers)
        layers.push_back(&more);
    const std::size_t plane = std::size_t(labels.grid.dims[0]) * std::size_t(labels.grid.dims[1]);
    std::size_t cleared = 0;
    for (const SliceGap& gap : volume.gaps) {
        if (gap.filled)
            continue;
        for (std::vector<uint16_t>* layer : layers)
            for (std::size_t i = std::size_t(std::max(gap.firstPlane, 0)) * plane;
                 i < std::size_t(std::max(gap.lastPlane + 1, 0)) * plane && i < layer->size(); ++i)
                if ((*layer)[i] != 0) {
                    (*layer)[i] = 0;
                    ++cleared;
                }
    }
    return cleared;
}

}  // namespace

std::string samplesFolder() {
    if (const char* env = std::getenv("CLEARVIEW_SAMPLES"); env && *env)
        return env;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path installed = exe.parent_path().parent_path() / "share/clearview/samples";
        if (fs::is_directory(installed, ec))
            return installed.string();
    }
    return CLEARVIEW_SAMPLE_DIR;
}

StudyRequest resolveSample(const StudyRequest& r) {
    if (!r.dicomFolder.empty() || !r.volumeFile.empty())
        return r;
    // A DICOM Segmentation alone: the series it was made on, from the folder it lies in.
    if (r.sample.empty() && !r.labelsFile.empty() && io::isDicomSegmentation(r.labelsFile)) {
        StudyRequest out = r;
        out.dicomFolder = fs::absolute(r.labelsFile).parent_path().string();
        return out;
    }
    StudyRequest out = r;
    const std::string name = r.sample.empty() ? "head" : r.sample;
    const fs::path base = samplesFolder();
    if (name == "head") {
        out.dicomFolder = (base / "head").string();
    } else if (name == "abdomen") {
        out.volumeFile = (base / "abdomen/ct.nii.gz").string();
        if (out.labelsFile.empty())
            out.labelsFile = (base / "abdomen/labels.nii.gz").string();
        if (out.labelNames.empty())
            out.labelNames = (base / "abdomen/label-names.tsv").string();
    } else {
        throw UsageError("unknown sample \"" + name + "\" (there are: head, abdomen)");
    }
    return out;
}

std::size_t defaultVolumeBudgetBytes() {
    return io::volumeBudgetOrDefault(0);
}

seg::BodyRemoval removeTable(Study& study) {
    seg::BodyMaskOptions options;
    // -500 HU: the skin's level, fitted where the values are not HU.
    if (!study.volume.values.hounsfield)
        options.thresholdHu = study.volume.values.skinValue;
    seg::BodyRemoval removal = seg::removeOutsideBody(study.volume, options);
    study.notices.push_back(removal.notice);
    study.volume.reconstructions.push_back(removal.reconstruction);
    study.tableRemoval = removal;
    return removal;
}

std::string describeGrid(const Grid& g) {
    auto mm = [](double v) {
        char b[32];
        std::snprintf(b, sizeof b, "%.4g", v);
        return std::string(b);
    };
    auto point = [&](Vec3 p) { return "(" + mm(p.x) + ", " + mm(p.y) + ", " + mm(p.z) + ")"; };
    const Vec3 last = g.indexToLps({g.dims[0] - 1.0, g.dims[1] - 1.0, g.dims[2] - 1.0});
    return std::to_string(g.dims[0]) + " x " + std::to_string(g.dims[1]) + " x " +
           std::to_string(g.dims[2]) + " voxels of " + mm(g.spacing.x) + " x " + mm(g.spacing.y) +
           " x " + mm(g.spacing.z) + " mm from " + point(g.origin) + " to " + point(last) +
           " mm LPS";
}

StudyLabels readStudyLabels(const Volume& volume, const StudyRequest& r, const Progress& progress,
                            std::size_t budgetBytes) {
    StudyLabels out;
    LabelMap map = io::readLabelMap(r.labelsFile, progress, budgetBytes);
    if (map.segments.empty())
        throw InputError(r.labelsFile + ": the label map holds no labels (every voxel is 0)");
    if (!r.labelNames.empty())
        io::applyLabelNames(map, r.labelNames);
    else if (const std::string named = nameTotalSegmentatorClasses(map); !named.empty())
        out.notices.push_back(named);
    applyDefaultColors(map);
    applySegmentStyles(map, r.segments);
    if (map.grid.sameAs(volume.grid)) {
        out.onVolume = map;
        out.onVolume.grid = volume.grid;
    } else {
        if (seg::overlapVoxels(map, volume.grid) == 0)
            throw InputError(r.labelsFile +
                             ": the label map does not overlap the volume at all (the label map: " +
                             describeGrid(map.grid) + "; the volume: " + describeGrid(volume.grid) +
                             ")");
        out.onVolume = seg::resampleNearest(map, volume.grid);
        out.notices.push_back(r.labelsFile +
                              ": label map resampled onto the volume's grid "
                              "(nearest label by patient position)");
    }
    for (const std::string& w : map.warnings)
        out.notices.push_back(w);
    out.asStored = std::move(map);
    return out;
}

Study loadStudy(const StudyRequest& request, const Progress& progress, const VolumeTarget& target) {
    const StudyRequest r = resolveSample(request);
    const seg::VolumeLimits& limits = target.limits;
    if (!r.dicomFolder.empty() && !r.volumeFile.empty())
        throw UsageError("give either --dicom or --volume, not both");
    Study s;
    const bool withLabels = !r.labelsFile.empty();
    // Volume reading is most of the work; labels take the rest of the progress bar.
    auto part = [&](double from, double to) -> Progress {
        if (!progress)
            return {};
        return [=](double f) { return progress(from + (to - from) * f); };
    };
    const double split = withLabels ? 0.85 : 1.0;
    if (!r.dicomFolder.empty()) {
        std::string series = r.series;
        if (series.empty() && withLabels && io::isDicomSegmentation(r.labelsFile)) {
            // The series the segmentation references, when the folder holds it.
            const std::string uid = io::referencedSeriesUid(r.labelsFile);
            for (const io::SeriesEntry& e : io::listDicomSeries(r.dicomFolder))
                if (!uid.empty() && e.seriesUid == uid)
                    series = uid;
            if (series.empty())
                s.notices.push_back(r.labelsFile + ": the series it was made on (" +
                                    (uid.empty() ? "unnamed" : uid) + ") is not in " +
                                    r.dicomFolder +
                                    "; its segments are placed by patient position");
        }
        // A series beyond the limits is reduced while it is read, never held whole.
        io::ReductionPlan reduce;
        if (limits.budgetBytes > 0 || limits.maxTextureSize > 0)
            reduce = [&](const Grid& full) {
                const seg::VolumeFit fit = seg::planVolumeFit(full, limits);
                if (fit.reduced())
                    s.notices.push_back(seg::fitNotice(full, fit, limits));
                if (target.expectVolume)
                    target.expectVolume(fit.reduced() ? fit.dims : full.dims);
                return fit.factors;
            };
        s.volume = io::readDicomSeries(r.dicomFolder, series, part(0, split), &s.seriesChoice,
                                       limits.budgetBytes, reduce, r.fillGaps);
        s.inputFolders.push_back(r.dicomFolder);
    } else {
        // The texture is allocated for the size the volume will have once fitted (below).
        std::function<void(const Grid&)> onGrid;
        if (target.expectVolume)
            onGrid = [&](const Grid& full) {
                const seg::VolumeFit fit = seg::planVolumeFit(full, limits);
                target.expectVolume(fit.reduced() ? fit.dims : full.dims);
            };
        s.volume = io::readVolumeFile(r.volumeFile, part(0, split), limits.budgetBytes, onGrid);
    }
    for (const std::string& w : s.volume.warnings)
        s.notices.push_back(w);
    s.volume.values = seg::fitValueScale(s.volume);
    if (!s.volume.values.hounsfield &&
        (s.volume.study.modality.empty() || s.volume.study.modality == "CT"))
        s.notices.push_back(seg::valueScaleNotice(s.volume.values));
    if (!s.volume.orientationKnown)
        s.volume.reconstructions.emplace_back("orientation unknown");
    if (r.removeTable)
        removeTable(s);
    if (const seg::VolumeFit fit = seg::planVolumeFit(s.volume.grid, limits); fit.reduced()) {
        s.notices.push_back(seg::fitNotice(s.volume.grid, fit, limits));
        s.volume = seg::downsample(s.volume, fit.factors);
    }

    if (withLabels) {
        StudyLabels labels = readStudyLabels(s.volume, r, part(split, 1.0), limits.budgetBytes);
        s.labels = std::move(labels.onVolume);
        s.labelsAsStored = std::move(labels.asStored);
        if (const std::size_t cleared = clearNoData(*s.labels, s.volume); cleared > 0)
            s.notices.push_back(r.labelsFile + ": " + std::to_string(cleared) +
                                " labelled voxel(s) lie where the CT has no data (no slices): "
                                "they are not shown");
        s.notices.insert(s.notices.end(), labels.notices.begin(), labels.notices.end());
    }
    applyMadeSegments(s, r);
    return s;
}

}  // namespace clearview::app
