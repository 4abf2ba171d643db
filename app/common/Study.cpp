#include "app/common/Study.h"

#include <unistd.h>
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

Study loadStudy(const StudyRequest& request, const io::Progress& progress,
                const seg::VolumeLimits& limits) {
    const StudyRequest r = resolveSample(request);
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
        LabelMap map = io::readLabelMap(r.labelsFile, part(split, 1.0), limits.budgetBytes);
        if (map.segments.empty())
            throw InputError(r.labelsFile + ": the label map holds no labels (every voxel is 0)");
        if (!r.labelNames.empty())
            io::applyLabelNames(map, r.labelNames);
        if (map.grid.sameAs(s.volume.grid)) {
            map.grid = s.volume.grid;
            s.labels = map;
        } else {
            if (seg::overlapVoxels(map, s.volume.grid) == 0)
                throw InputError(r.labelsFile +
                                 ": the label map does not overlap the volume at all");
            s.labels = seg::resampleNearest(map, s.volume.grid);
            s.notices.push_back(r.labelsFile +
                                ": label map resampled onto the volume's grid "
                                "(nearest label by patient position)");
        }
        for (const std::string& w : map.warnings)
            s.notices.push_back(w);
        s.labelsAsStored = std::move(map);
    }
    return s;
}

}  // namespace cv::app
