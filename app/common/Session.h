// Sessions: every setting of a view (input paths, series, labels, layers, camera, hotspot,
// compositing and the 2D views' window/level) as versioned JSON, written and read by the window
// and the CLI (--session, --save-session). The names are those of the CLI.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "app/common/Measurement.h"
#include "app/common/Presets.h"
#include "app/common/SlicePlane.h"
#include "app/common/Study.h"
#include "render/ViewSettings.h"

namespace clearview::app {

// One slice view's zoom (1: the volume fits) and pan (mm along the plane's right and down).
struct SliceZoom {
    double zoom = 1, panRightMm = 0, panDownMm = 0;
    bool operator==(const SliceZoom&) const = default;
};

// The slice views beyond their window/level: the layout, the splitters, each view's zoom, the
// label overlay, the slab and the measurements (session key "slice_views"; written only when it
// differs from a fresh view's; docs/CLI.md, "Sessions").
struct SliceViewState {
    SliceLayout layout = SliceLayout::ThreeDAndSlices;
    SliceOrientation single = SliceOrientation::Axial;  // the view the Single layout shows
    double overlayOpacity = 0.4;                        // the label colours' share, 0 to 1
    bool overlayOutline = false;                        // only the segments' borders
    Slab slab;  // every slice view's thick slab (0 mm: the slice alone)
    std::vector<Measurement> measurements;
    // The splitters' sizes in pixels as the reader left them: the rows shown, then the views
    // shown in the top and in the bottom row, in order. Empty: the layout's own shares.
    std::vector<int> rowSizes, topSizes, bottomSizes;
    std::array<SliceZoom, 4> zoom{};  // axial, coronal, sagittal, oblique
    // The oblique view's plane as its handles tilted it; none: it faces the 3D view.
    std::optional<ObliqueAxes> obliqueFree;
    bool operator==(const SliceViewState&) const = default;
};

struct Session {
    // The format of a session file; a file of a newer version is refused. 5: input.fill_gaps
    // (stretches of a series without slices interpolated, docs/CLI.md "Honest pictures"). 4: the
    // segments' names, colours and opacities (input.segments) and each layer's opacity. 3: a
    // positive camera elevation raises the camera (older files meant the opposite; their elevation
    // is negated on reading). 2: every setting written, unknown keys refused. 1: files from the
    // first releases, which lacked the keys of later settings.
    static constexpr int kVersion = 5;
    StudyRequest study;
    render::ViewSettings view = skinBonePreset();
    int width = 800, height = 600;
    // The 2D slice views: window and level in HU (their planes pass through the hotspot).
    double sliceWindow = 400, sliceLevel = 40;
    SliceViewState sliceViews{};  // layout, overlay, measurements
    // The window's frame rate while the camera moves (app/common/MovingResolution.h).
    double targetFps = 15;
};

nlohmann::ordered_json sessionToJson(const Session& session);
// Both go by the settings schema (app/common/SettingsSchema.h): its keys, types and ranges.
// Throws InputError naming `what` and the key for malformed JSON, a missing or newer version, a
// key it does not know (a preset passes its own in extraKeys), a value of the wrong type, an
// unknown name or a value outside its range (the CLI's ranges).
Session sessionFromJson(const nlohmann::json& json, const std::string& what,
                        const std::vector<std::string>& extraKeys = {});

// Reads a regular file only (a named pipe or a device is refused at once, never waited on), of at
// most 16 MB. Throws InputError naming the file.
Session readSession(const std::string& path);
// Atomic; refuses an existing file unless overwrite.
void writeSession(const std::string& path, const Session& session, bool overwrite);

}  // namespace clearview::app
