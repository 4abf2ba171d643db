#include "render/Stages.h"

#include <array>
#include <stdexcept>

namespace clearview::render {

namespace {

constexpr unsigned kExtract = kStageAll;  // where rays hit: everything downstream depends on it
constexpr unsigned kProximity = kStageProximity | kStageShade | kStageComposite;
constexpr unsigned kShade = kStageShade | kStageComposite;  // a layer's colour and importance
constexpr unsigned kComposite = kStageComposite;            // blended per pixel

template <auto Member>
bool differ(const ViewSettings& a, const ViewSettings& b) {
    return !(a.*Member == b.*Member);
}

template <auto Member>
bool differCamera(const ViewSettings& a, const ViewSettings& b) {
    return !(a.camera.*Member == b.camera.*Member);
}

// A layer field: differs in any layer (a change of the count is a field of its own).
template <auto Member>
bool differLayers(const ViewSettings& a, const ViewSettings& b) {
    if (a.layers.size() != b.layers.size())
        return false;
    for (std::size_t i = 0; i < a.layers.size(); ++i)
        if (!(a.layers[i].*Member == b.layers[i].*Member))
            return true;
    return false;
}

bool differPan(const ViewSettings& a, const ViewSettings& b) {
    return a.camera.panRightMm != b.camera.panRightMm || a.camera.panUpMm != b.camera.panUpMm;
}

bool differFocus(const ViewSettings& a, const ViewSettings& b) {
    return a.hasFocusPoint != b.hasFocusPoint || !(a.focusPoint == b.focusPoint);
}

bool differInnerWindow(const ViewSettings& a, const ViewSettings& b) {
    return a.innerContextWindow != b.innerContextWindow ||
           a.innerContextLevel != b.innerContextLevel;
}

bool differLayerCount(const ViewSettings& a, const ViewSettings& b) {
    return a.layers.size() != b.layers.size();
}

using V = ViewSettings;
using L = Layer;
using C = CameraSettings;
using F = ViewField;

// One row per ViewField, in the enum's order (stagesOf() indexes by it).
const auto kFields = std::to_array<FieldStages>({
    {F::CameraView, "camera.view", kExtract, differCamera<&C::view>},
    {F::CameraAzimuth, "camera.azimuthDeg", kExtract, differCamera<&C::azimuthDeg>},
    {F::CameraElevation, "camera.elevationDeg", kExtract, differCamera<&C::elevationDeg>},
    {F::CameraZoom, "camera.zoom", kExtract, differCamera<&C::zoom>},
    {F::CameraPan, "camera.panRightMm, camera.panUpMm", kExtract, differPan},
    // Compositing alone, unless the view is cut at the focus point (then the cut moves with it).
    {F::FocusPoint, "focusPoint", kComposite, differFocus},
    {F::Radius, "radiusMm", kComposite, differ<&V::radiusMm>},
    {F::HotspotShape, "hotspotShape", kComposite, differ<&V::hotspotShape>},
    // Where a hotspot picked under a pixel lies (Renderer::hotspotAt): no pass reads it.
    {F::FocusDepth, "focusDepthMm", kStageNone, differ<&V::focusDepthMm>},
    {F::ContextWeight, "contextWeight", kComposite, differ<&V::contextWeight>},
    {F::Importance, "importance", kShade, differ<&V::importance>},
    {F::DistanceScale, "distanceScaleMm", kShade, differ<&V::distanceScaleMm>},
    {F::Border, "border", kComposite, differ<&V::border>},
    {F::MaxProximity, "maxProximityMm", kProximity, differ<&V::maxProximityMm>},
    {F::InnerContext, "innerContext", kComposite, differ<&V::innerContext>},
    {F::InnerContextOpacity, "innerContextOpacity", kComposite, differ<&V::innerContextOpacity>},
    {F::InnerContextWindow, "innerContextWindow, innerContextLevel", kComposite, differInnerWindow},
    {F::Ambient, "ambient", kShade, differ<&V::ambient>},
    {F::LightAzimuth, "lightAzimuthDeg", kShade, differ<&V::lightAzimuthDeg>},
    {F::LightElevation, "lightElevationDeg", kShade, differ<&V::lightElevationDeg>},
    {F::LightOffset, "lightOffsetMm", kShade, differ<&V::lightOffsetMm>},
    {F::Background, "background", kComposite, differ<&V::background>},
    {F::Transparent, "transparentBackground", kComposite, differ<&V::transparentBackground>},
    {F::Step, "stepVoxels", kExtract, differ<&V::stepVoxels>},
    {F::SmoothThickSlices, "smoothThickSlices", kExtract, differ<&V::smoothThickSlices>},
    {F::EmptySpaceSkipping, "emptySpaceSkipping", kExtract, differ<&V::emptySpaceSkipping>},
    {F::Crop, "cropLps", kExtract, differ<&V::cropLps>},
    {F::ClipPlanes, "clipPlanes", kExtract, differ<&V::clipPlanes>},
    {F::ClipAtHotspot, "clipAtHotspot", kExtract, differ<&V::clipAtHotspot>},
    {F::CutWindow, "cutWindow", kShade, differ<&V::cutWindow>},
    {F::CutLevel, "cutLevel", kShade, differ<&V::cutLevel>},
    {F::DebugView, "debugView", kComposite, differ<&V::debugView>},
    {F::DebugLayer, "debugLayer", kComposite, differ<&V::debugLayer>},
    {F::LayerCount, "layers.size()", kExtract, differLayerCount},
    {F::LayerRole, "layers[].role", kExtract, differLayers<&L::role>},
    {F::LayerSource, "layers[].source", kExtract, differLayers<&L::source>},
    {F::LayerIso, "layers[].isoHu", kExtract, differLayers<&L::isoHu>},
    {F::LayerSegments, "layers[].segments", kExtract, differLayers<&L::segments>},
    {F::LayerName, "layers[].name", kShade, differLayers<&L::name>},
    {F::LayerTransferFunction, "layers[].transferFunction", kExtract,
     differLayers<&L::transferFunction>},
    {F::LayerMesh, "layers[].meshPath", kExtract, differLayers<&L::meshPath>},
    {F::LayerShader, "layers[].shader", kShade, differLayers<&L::shader>},
    {F::LayerColor, "layers[].color", kShade, differLayers<&L::color>},
    {F::LayerVisible, "layers[].visible", kShade, differLayers<&L::visible>},
    {F::LayerOpacity, "layers[].opacity", kComposite, differLayers<&L::opacity>},
});
static_assert(kFields.size() == std::size_t(F::LayerOpacity) + 1,
              "a row for every ViewField: a new field needs its row here");

}  // namespace

std::span<const FieldStages> viewFields() {
    return kFields;
}

unsigned stagesOf(ViewField field) {
    const std::size_t i = std::size_t(field);
    if (i >= kFields.size() || kFields[i].field != field)
        throw std::logic_error("render::viewFields() out of order");
    return kFields[i].stages;
}

unsigned invalidatedStages(const ViewSettings& a, const ViewSettings& b) {
    unsigned stages = kStageNone;
    for (const FieldStages& f : kFields)
        if ((stages & f.stages) != f.stages && f.differs(a, b))
            stages |= f.stages;
    if (b.clipAtHotspot && differFocus(a, b))
        stages |= kExtract;
    return stages;
}

}  // namespace clearview::render
