#include "app/common/Study.h"

#include "app/common/SegmentColors.h"

#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "io/DicomSeg.h"
#include "io/VoxelData.h"
#include "io/data/Error.h"
#include "segmentation/LabelOps.h"

#ifndef CLEARVIEW_SAMPLE_DIR
#define CLEARVIEW_SAMPLE_DIR "resources/samples"
#endif

namespace cv::app {

namespace fs = std::filesystem;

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
    seg::BodyRemoval removal = seg::removeOutsideBody(study.volume);
    study.notices.push_back(removal.notice);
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

StudyLabels readStudyLabels(const Volume& volume, const StudyRequest& r,
                            const io::Progress& progress, std::size_t budgetBytes) {
    StudyLabels out;
    LabelMap map = io::readLabelMap(r.labelsFile, progress, budgetBytes);
    if (map.segments.empty())
        throw InputError(r.labelsFile + ": the label map holds no labels (every voxel is 0)");
    if (!r.labelNames.empty())
        io::applyLabelNames(map, r.labelNames);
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

Study loadStudy(const StudyRequest& request, const io::Progress& progress,
                const VolumeTarget& target) {
    const StudyRequest r = resolveSample(request);
    const seg::VolumeLimits& limits = target.limits;
    if (!r.dicomFolder.empty() && !r.volumeFile.empty())
        throw UsageError("give either --dicom or --volume, not both");
    Study s;
    const bool withLabels = !r.labelsFile.empty();
    // Volume reading is most of the work; labels take the rest of the progress bar.
    auto part = [&](double from, double to) -> io::Progress {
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
                if (!uid.empty() && e.uid == uid)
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
                                       limits.budgetBytes, reduce);
        s.inputFolders.push_back(r.dicomFolder);
    } else {
        s.volume = io::readVolumeFile(r.volumeFile, part(0, split), limits.budgetBytes);
    }
    for (const std::string& w : s.volume.warnings)
        s.notices.push_back(w);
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
        s.notices.insert(s.notices.end(), labels.notices.begin(), labels.notices.end());
    }
    return s;
}

}  // namespace cv::app
