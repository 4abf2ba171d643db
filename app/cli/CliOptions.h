// The clearview-render command line (docs/CLI.md) parsed into our settings struct plus what
// only the CLI needs. Throws clearview::UsageError with a message naming the option.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "app/cli/Batch.h"
#include "app/common/Archive.h"
#include "app/common/Session.h"
#include "app/common/Study.h"
#include "render/ViewSettings.h"

namespace clearview::app {

struct CliOptions {
    StudyRequest study;
    render::ViewSettings view = render::skinBonePreset();
    std::vector<bool> layerColorGiven;  // per layer: color= was given (else segments take theirs)
    // The --session (or the batch job's session) read whole: what it holds beyond the rendering
    // (the slice views' window/level, layout and measurements) goes into --save-session as it was.
    Session sessionRead;
    bool radiusGiven = false;
    bool distanceScaleGiven =
        false;  // else measured on the first frame (app/common/StudyDefaults.h)
    // Per layer of view.layers: the preset's, not the user's (the skin-bone preset by default, and
    // the context or focus a lone --focus or --context leaves): its iso-value fits the study
    // (app/common/StudyDefaults.h: fitDefaultLayersToStudy).
    std::vector<bool> layerIsDefault = std::vector<bool>(2, true);

    std::optional<std::array<int, 2>> hotspotPixel;  // origin top-left
    std::optional<Vec3> hotspotLps;
    std::vector<std::string>
        closest;  // --closest SEGMENT[,SEGMENT]: the hotspot where they come closest

    int width = 800, height = 600;
    std::string outPng;
    std::string dicomSc;  // --dicom-sc: also a DICOM Secondary Capture of the image
    std::vector<std::pair<std::string, std::string>> stlExports;  // --export-stl SEGMENT=FILE.stl
    // --save-segments FILE.seg.nrrd, --export-seg FILE.dcm: every segment (from --labels and
    // --segment-add, which goes into study.segmentRecipes) as a Slicer segmentation, as DICOM-SEG.
    std::string saveSegments, exportSeg;
    bool force = false;            // replace an existing output file
    bool annotate = false;         // --annotate: orientation letters and a scale bar burnt in
    bool annotatePatient = false;  // --annotate-patient: also the patient ID (patient data)
    bool annotateHeader = false;   // --annotate-header: also the header block (study, layers)
    std::string movie;             // --movie FILE.mp4: the orbit, --frames N frames

    bool info = false;
    std::vector<Vec3> probes;  // --probe-lps
    bool timing = false;
    int frames = 0, hotspotFrames = 0;
    std::vector<std::array<int, 2>> measures;
    bool help = false;
    std::string sessionIn;   // --session: every setting from this file, the command line overriding
    std::string sessionOut;  // --save-session
    std::size_t volumeBudgetBytes = 0;  // --volume-budget MB; 0: defaultVolumeBudgetBytes()

    ArchiveOptions archive;    // --pacs, --aet, --find, --study, --send, --store, ... (Archive.h)
    bool archiveOnly = false;  // --study and nothing else: retrieve into the store, then stop
    std::optional<BatchOptions> batch;  // --batch LIST.tsv: many studies (app/cli/Batch.h)
    // --job-session FILE (what --batch gives a job's session): every setting of the file except
    // the input, overriding the command line's, the input being the command line's.
    std::string jobSession;

    // The study store alone (docs/CLI.md, "The study store"), at --store DIR or the default.
    bool storeCheck = false;    // --store-check: its files read against its index
    bool storeRebuild = false;  // --store-rebuild: its index remade from its files
};

// Throws UsageError for bad usage, InputError for a session file that cannot be read.
CliOptions parseCommandLine(const std::vector<std::string>& args);
// --help: the options by hand, the settings from the schema (app/common/SettingsSchema.h).
const std::string& usageText();

// "iso:-500,shader=skin,color=#ffeedd", "segment:liver+spleen", "volume,tf=ct-bone", "mesh:x.ply"
// -> a layer of the given role. colorGiven (optional) tells whether color= was given.
render::Layer parseLayerSpec(const std::string& spec, render::LayerRole role,
                             bool* colorGiven = nullptr);

}  // namespace clearview::app
