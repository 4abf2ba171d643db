// The clearview-render command line (docs/CLI.md) parsed into our settings struct plus what
// only the CLI needs. Throws clearview::UsageError with a message naming the option.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "app/cli/Batch.h"
#include "app/common/Archive.h"
#include "app/common/Presets.h"
#include "app/common/Session.h"
#include "app/common/SlicePlane.h"
#include "app/common/Study.h"
#include "render/ViewSettings.h"

namespace clearview::app {

struct CliOptions {
    StudyRequest study;
    render::ViewSettings view = skinBonePreset();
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
    // --preset ID|FILE.json other than skin-bone: applied once the study is read (its segments
    // decide the focus, app/common/Presets.h); the settings the command line gives stand over it.
    std::string preset;
    std::vector<std::string> settingsGiven;  // the schema keys the command line set

    std::optional<std::array<int, 2>> hotspotPixel;  // origin top-left
    std::optional<Vec3> hotspotLps;
    std::vector<std::string>
        closest;  // --closest SEGMENT[,SEGMENT]: the hotspot where they come closest

    int width = 800, height = 600;
    bool sizeGiven = false;  // --size on the command line (else a --slice image is voxel-sized)

    // --slice ORIENTATION[:INDEX|:X,Y,Z]: one slice view instead of the 3D image (docs/CLI.md,
    // "Slices for reports"), with --slab MM --slab-mode MODE and --window W,L.
    struct SliceRequest {
        SliceOrientation orientation = SliceOrientation::Axial;
        std::optional<int> index;  // the slice number from 0
        std::optional<Vec3> lps;   // the plane passes through this point
        std::string text;          // as given, for messages
    };
    std::optional<SliceRequest> slice;
    Slab slab;                                  // the session's, or --slab and --slab-mode
    double sliceWindow = 400, sliceLevel = 40;  // the session's, or --window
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
    bool movieFollow = false;      // --movie-hotspot follow: each frame's hotspot under the centre
    bool annotateLegend = false;   // --annotate-legend: the focus segments' colours and volumes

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
