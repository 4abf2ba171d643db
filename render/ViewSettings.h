// The one typed settings struct of a ClearView view: layers, camera, hotspot and compositing.
// The CLI, the window's panels, presets, session files and the tests all write this same struct.
// Units: HU for iso-values, LPS mm for positions and distances, degrees for angles.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/Math.h"
#include "render/DataKey.h"

namespace clearview::render {

enum class LayerRole { Context, Focus };
// Where a layer's surface comes from: an iso-surface of the CT, the smooth 0.5 surface of a
// segment's smoothed indicator, a volume rendered through a transfer function (up to the next
// surface), or a triangle mesh in LPS mm.
enum class LayerSource { Iso, Segment, Volume, Mesh };
enum class SurfaceShader { Skin, Bone, Diffuse, Gooch };
enum class ImportanceMode { Curvature, Distance, ViewDistance };
enum class ViewDirection { Anterior, Posterior, Left, Right, Superior, Inferior };
// How the context fades about the focus point C: by the distance to C (the paper's sphere), or
// by the distance to the view ray through C (a see-through tube at any depth).
enum class HotspotShape { Sphere, Lens };

struct Layer {
    LayerRole role = LayerRole::Context;
    LayerSource source = LayerSource::Iso;
    double isoHu = -500;        // Iso: the CT value of the surface
    std::vector<int> segments;  // Segment: the label values that form this surface
    std::string name;           // Segment: as the user named it (segment:NAME)
    std::string transferFunction =
        "ct-soft-tissue";  // Volume: a preset of resources/transfer-functions
    std::string meshPath;  // Mesh: STL, OBJ or PLY file in LPS mm
    SurfaceShader shader = SurfaceShader::Skin;
    std::array<float, 3> color{0.9f, 0.75f, 0.65f};  // albedo for the diffuse and Gooch shaders
    bool visible = true;  // hidden layers stay in the list (and the session) but are not drawn
    // 0..1: a surface's colour is blended over what lies behind it by this much (a focus segment
    // at 0.5 shows the vessels inside it); a context layer's hotspot alpha is scaled by it.
    float opacity = 1.0f;
    bool operator==(const Layer&) const = default;

    // The key of the data this layer samples or draws: the CT itself (iso and volume layers), its
    // segments' field, its mesh. The application provides fields and meshes under these keys.
    DataKey key() const;
};

struct CameraSettings {
    ViewDirection view = ViewDirection::Anterior;  // patient upright, seen from that side
    double azimuthDeg = 0;                         // about the patient's superior axis
    double elevationDeg = 0;                       // about the screen horizontal; > 0: from above
    double zoom = 1;
    double panRightMm = 0, panUpMm = 0;  // the orbit centre moved in the screen plane
    bool operator==(const CameraSettings&) const = default;
};

// A box in LPS mm, faces parallel to the patient's axes: what a crop keeps.
struct CropBox {
    Vec3 min, max;
    bool operator==(const CropBox&) const = default;
};

// A half-space kept by a clip plane: the points P with (P - point) . normal >= 0 (LPS mm).
struct ClipPlane {
    Vec3 point;
    Vec3 normal;  // unit
    bool operator==(const ClipPlane&) const = default;
};

// Debug views of intermediate textures (the paper's Fig. 7).
enum class DebugView { Off, Positions, Normals, Curvature, Importance };

struct ViewSettings {
    static constexpr int kMaxLayers = 16;  // shaders/lib/layers.glsl

    std::vector<Layer> layers;  // front to back
    CameraSettings camera;

    bool hasFocusPoint = false;  // without one the context is opaque everywhere
    Vec3 focusPoint;             // C, LPS mm
    double radiusMm = 40;        // s
    HotspotShape hotspotShape = HotspotShape::Sphere;
    // Where a hotspot picked under a pixel lies (Renderer::hotspotAt): the focus hit, moved along
    // its ray to at most this far (mm) behind the first context hit, so that the context under
    // the cursor clears even where the first focus surface lies deep (between ribs). Empty: the
    // paper's rule, the focus hit itself.
    std::optional<double> focusDepthMm = 10.0;
    double contextWeight = 1;  // w
    ImportanceMode importance = ImportanceMode::Curvature;
    double distanceScaleMm = 10;  // delta
    double border = 0.4;          // b
    double maxProximityMm = 100;  // how far the distance importance marches along -N
    // The inner context: inside the hotspot, where no focus lies under the pixel, the CT's grey
    // values on the hotspot's back face at this window and level (HU: lung dark grey, fat and soft
    // tissue light, bone white; converted where the values are not HU) and opacity, so that a
    // cleared context with nothing behind it is no dark hole (docs/RENDERING.md, 7.9).
    bool innerContext = false;
    double innerContextOpacity = 0.4;
    double innerContextWindow = 1600, innerContextLevel = -300;

    double ambient = 0.25;  // ka of the diffuse shader
    // The light: a point at the eye's distance from the orbit centre, turned from the eye by
    // these angles about the screen's up and right axes (0, 0: at the camera, the paper's
    // headlight, where N.L = N.V everywhere and the shaders show little shape), then moved by
    // lightOffsetMm (LPS). Default: above and to the left, as a lamp over the viewer's shoulder.
    double lightAzimuthDeg = -30, lightElevationDeg = 35;
    Vec3 lightOffsetMm;
    std::array<float, 3> background{0.08f, 0.08f, 0.1f};
    bool transparentBackground = false;

    double stepVoxels = 0.5;  // ray-march step, in voxels along the ray's dominant axis
    // Normals of CT iso-surfaces from the CT's smooth reconstruction (the B-spline of a prefiltered
    // copy) where its slices are thick or its voxels coarse (Grid::hasThickSlices): no terraces of
    // the slices in the shading and the curvature. Fine CT keeps the central differences of the CT
    // itself.
    bool smoothThickSlices = true;
    bool emptySpaceSkipping = true;  // jump over bricks that cannot hold the next surface

    // Cropping: every layer is cut to the crop box and the clip planes (and, as always, to the
    // CT's extent). A surface met where the cut enters it is a cut face: drawn as the CT's grey
    // values at cutWindow/cutLevel (HU), never shaded as skin, never part of a proximity figure.
    static constexpr int kMaxClipPlanes = 6;  // shaders/lib/clip.glsl, plus the hotspot's
    std::optional<CropBox> cropLps;
    std::vector<ClipPlane> clipPlanes;
    bool clipAtHotspot =
        false;  // also cut away what lies in front of the focus point, along the view
    double cutWindow = 400, cutLevel = 40;

    DebugView debugView = DebugView::Off;
    int debugLayer = 0;

    int focusLayerIndex() const;  // the first focus layer, or -1
    bool operator==(const ViewSettings&) const = default;
};

// One name table per enum, used by every parser and writer: the CLI, session and preset files,
// the window's menus and messages. The names are in the order of the enum.
template <typename E>
std::span<const std::string_view> enumNames();
template <>
std::span<const std::string_view> enumNames<LayerRole>();
template <>
std::span<const std::string_view> enumNames<LayerSource>();
template <>
std::span<const std::string_view> enumNames<SurfaceShader>();
template <>
std::span<const std::string_view> enumNames<ImportanceMode>();
template <>
std::span<const std::string_view> enumNames<ViewDirection>();
template <>
std::span<const std::string_view> enumNames<HotspotShape>();
template <>
std::span<const std::string_view> enumNames<DebugView>();

template <typename E>
std::string_view nameOf(E e) {
    return enumNames<E>()[std::size_t(e)];
}
// Whether `s` is one of the names of E; out is set only when it is.
template <typename E>
bool parseEnum(std::string_view s, E& out) {
    const auto names = enumNames<E>();
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == s) {
            out = E(i);
            return true;
        }
    return false;
}
// "skin, bone, diffuse or gooch": the names as a message lists them.
std::string namesInWords(std::span<const std::string_view> names);
template <typename E>
std::string namesInWords() {
    return namesInWords(enumNames<E>());
}

// The names of the tables above, as C strings.
const char* toString(SurfaceShader s);
const char* toString(ImportanceMode m);
const char* toString(ViewDirection v);
const char* toString(HotspotShape h);
const char* toString(LayerRole r);
const char* toString(LayerSource s);
bool parseShader(const std::string& s, SurfaceShader& out);
bool parseImportance(const std::string& s, ImportanceMode& out);
bool parseView(const std::string& s, ViewDirection& out);
bool parseHotspotShape(const std::string& s, HotspotShape& out);
const char* toString(DebugView d);

}  // namespace clearview::render
