// Which pipeline stages a settings change invalidates. This is the one place that says it: one
// row per field of ViewSettings (and of its layers) with the stages a change of it re-runs.
// Camera, viewport and layer definitions -> extraction (and everything after it); shaders,
// colours, light, importance, distance scale -> shading (and compositing); hotspot, radius,
// weight, border, background -> compositing alone. The app's settings schema
// (app/common/SettingsSchema.h) names each of its rows' field here.
#pragma once

#include <span>

#include "render/ViewSettings.h"

namespace clearview::render {

enum Stage : unsigned {
    kStageNone = 0,
    kStageComposite = 1u << 0,
    kStageShade = 1u << 1,
    kStageProximity = 1u << 2,  // distance importance / proximity readout along -N
    kStageCurvature = 1u << 3,
    kStageExtraction = 1u << 4,
    kStageAll =
        kStageComposite | kStageShade | kStageProximity | kStageCurvature | kStageExtraction,
};

// Every field of ViewSettings and of Layer that a view can change (a new one goes last, or the
// table in Stages.cpp follows the new order; LayerOpacity is the last).
enum class ViewField {
    CameraView,
    CameraAzimuth,
    CameraElevation,
    CameraZoom,
    CameraPan,
    FocusPoint,  // hasFocusPoint and focusPoint
    Radius,
    HotspotShape,
    FocusDepth,
    ContextWeight,
    Importance,
    DistanceScale,
    Border,
    MaxProximity,
    InnerContext,
    InnerContextOpacity,
    InnerContextWindow,
    Ambient,
    LightAzimuth,
    LightElevation,
    LightOffset,
    Background,
    Transparent,
    Step,
    SmoothThickSlices,
    EmptySpaceSkipping,
    Crop,
    ClipPlanes,
    ClipAtHotspot,
    CutWindow,
    CutLevel,
    DebugView,
    DebugLayer,
    LayerCount,
    LayerRole,
    LayerSource,
    LayerIso,
    LayerSegments,
    LayerName,
    LayerTransferFunction,
    LayerMesh,
    LayerShader,
    LayerColor,
    LayerVisible,
    LayerOpacity,
};

struct FieldStages {
    ViewField field;
    const char* name;  // the member, as ViewSettings spells it
    unsigned stages;   // what a change of it re-runs
    // Whether the field differs between the two settings (for a layer field: in any layer, the
    // layer counts being equal).
    bool (*differs)(const ViewSettings& a, const ViewSettings& b);
};

// Every field, in the order of the enum.
std::span<const FieldStages> viewFields();
// The stages a change of `field` alone re-runs.
unsigned stagesOf(ViewField field);

// The stages that must re-run when the settings change from `before` to `after`.
unsigned invalidatedStages(const ViewSettings& before, const ViewSettings& after);

}  // namespace clearview::render
