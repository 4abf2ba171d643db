// What the user asked to open (a DICOM folder, a volume file, a bundled sample, labels) and the
// loaded result. Shared by the window and the CLI so both open data the same way.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/LabelMap.h"
#include "core/Volume.h"
#include "io/VolumeReaders.h"
#include "segmentation/BodyMask.h"
#include "segmentation/VolumeFit.h"

namespace clearview::app {

struct StudyRequest {
    std::string dicomFolder;  // --dicom
    std::string series;       // --series UID|N
    std::string volumeFile;   // --volume
    std::string labelsFile;   // --labels
    std::string labelNames;   // --label-names
    std::string sample;       // --sample head|abdomen; used when nothing else is given
    bool removeTable =
        false;  // --remove-table: what is not connected to the body goes (removeTable())
    // --fill-gaps: stretches of a DICOM series without slices are interpolated (and said so)
    // instead of shown as no data (Volume::gaps).
    bool fillGaps = false;
    // The user's names, colours and opacities of the label map's segments (a session's
    // "input.segments"), put over the file's and the default colours (app/common/SegmentColors.h).
    std::vector<Segment> segments = {};
    // --segment-add NAME:RULE[:RULE...]: segments made on the volume's grid by rules, in order
    // (app/common/MadeSegments.h), after the label map's and madeSegmentsFile's.
    std::vector<std::string> segmentRecipes = {};
    // Made segments kept as voxels (a .seg.nrrd beside a session: those edited by hand, which no
    // rule replays), added as made segments.
    std::string madeSegmentsFile = {};

    bool operator==(const StudyRequest&) const = default;
};

// A segment made on the volume's grid (by rules or by hand), held in Study::labels.
struct MadeSegment {
    int value = 0;       // its label value
    std::string recipe;  // NAME:RULE:... that made it; empty when made or edited by hand
};

struct Study {
    Volume volume;
    std::optional<LabelMap> labels;          // resampled onto the volume's grid
    std::optional<LabelMap> labelsAsStored;  // on its own grid (statistics are taken here)
    std::string seriesChoice;                // which DICOM series was taken, and why
    std::vector<std::string> notices;        // warnings the user should read (geometry, resampling)
    // The DICOM folder read, which nothing may be written into; the files read are protected
    // one by one (app/common/OutputPolicy.h: runInputs), a volume file's folder is not.
    std::vector<std::string> inputFolders;
    std::optional<seg::BodyRemoval> tableRemoval;  // what removeTable() took, when it ran
    // The segments made on the volume's grid, in the order they were made (MadeSegments.h): in
    // `labels`, and in `labelsAsStored` where that lies on the same grid.
    std::vector<MadeSegment> made;
};

// The folder of the bundled samples: $CLEARVIEW_SAMPLES, else next to the executable
// (../share/clearview/samples), else the source tree's resources/samples.
std::string samplesFolder();
// Fills in the bundled sample's paths when the request names no input (default "head").
// Throws UsageError for an unknown sample name.
StudyRequest resolveSample(const StudyRequest& request);

// The default budget for the volume texture: 2 GiB (a 1024x1024x1024 CT), or
// $CLEARVIEW_VOLUME_BUDGET_MB.
std::size_t defaultVolumeBudgetBytes();

// Removes from the study's volume, in memory, what is not connected to the patient's body (the CT
// table, a head holder, cables, blankets; seg::findBody states the rule): those voxels become air,
// so every view of the study (the rendering and the slices) shows the body alone. The input files
// are never touched. Records the result in tableRemoval and its notice ("removed 3.2 % of the
// voxels at or above -500 HU ...") in notices, and returns it. Running it twice removes nothing
// more.
seg::BodyRemoval removeTable(Study& study);

// A label map read for a volume: on the volume's grid, and as stored.
struct StudyLabels {
    LabelMap onVolume;  // resampled onto the volume's grid where the grids differ
    LabelMap asStored;
    std::vector<std::string> notices;  // the resampling, the reader's warnings
};
// Reads request.labelsFile (names from request.labelNames, then the default colours, then
// request.segments) for `volume`, as --labels does: taken as it is on the same grid, resampled by
// patient position onto the volume's grid otherwise. Throws InputError naming the file when it
// holds no labels, or when it does not overlap the volume at all (saying how the two grids differ),
// or Cancelled.
StudyLabels readStudyLabels(const Volume& volume, const StudyRequest& request,
                            const Progress& progress = {}, std::size_t budgetBytes = 0);
// "122 x 101 x 112 voxels of 3 x 3 x 3 mm from (x, y, z) to (x, y, z) mm LPS": a grid in words.
std::string describeGrid(const Grid& grid);

// What showing the study asks of its loading: the limits its volume must fit, and who wants to
// know the volume's size early.
using VolumeDims = std::array<int, 3>;
struct VolumeTarget {
    seg::VolumeLimits limits;  // all zero: nothing is reduced (--info: the volume as stored)
    // Told, from the loading thread, the volume's dims as soon as its headers give them, before
    // its voxels are decoded (a regular DICOM stack; nothing for the other inputs), so that its
    // texture can be allocated meanwhile.
    std::function<void(const VolumeDims&)> expectVolume;
};

// Loads everything or throws (InputError, Cancelled): never a half-loaded study. A volume beyond
// the target's limits (the GPU's, when it is to be rendered) is reduced with a notice, before its
// texture is allocated; label maps are then resampled onto the reduced grid, while labelsAsStored
// keeps them at full resolution. With request.removeTable, removeTable() runs on the volume as
// read (before any reduction). Then the made segments (request.madeSegmentsFile, then
// request.segmentRecipes) are made on the volume's grid (app/common/MadeSegments.h).
Study loadStudy(const StudyRequest& request, const Progress& progress = {},
                const VolumeTarget& target = {});

}  // namespace clearview::app
