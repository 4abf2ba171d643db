#include "render/ViewSettings.h"

#include <array>

namespace clearview::render {

DataKey Layer::key() const {
    switch (source) {
        case LayerSource::Segment:
            return DataKey::segment(segments);
        case LayerSource::Mesh:
            return DataKey::mesh(meshPath);
        default:
            return DataKey::ct();
    }
}

std::string Layer::spec() const {
    switch (source) {
        case LayerSource::Iso: {
            std::string v = std::to_string(isoHu);
            v.erase(v.find_last_not_of('0') + 1);
            if (!v.empty() && v.back() == '.')
                v.pop_back();
            return "iso:" + v;
        }
        case LayerSource::Segment:
            if (name.empty()) {
                std::string values;
                for (std::size_t i = 0; i < segments.size(); ++i)
                    values += (i ? "+" : "") + std::to_string(segments[i]);
                return "segment:" + values;
            }
            return "segment:" + name;
        case LayerSource::Volume:
            return "volume";
        case LayerSource::Mesh:
            return "mesh:" + meshPath;
    }
    return "";
}

int ViewSettings::focusLayerIndex() const {
    for (std::size_t i = 0; i < layers.size(); ++i)
        if (layers[i].role == LayerRole::Focus)
            return int(i);
    return -1;
}

ViewSettings skinBonePreset() {
    ViewSettings s;
    Layer skin;
    skin.role = LayerRole::Context;
    skin.isoHu = -500;
    skin.shader = SurfaceShader::Skin;
    skin.color = {0.9f, 0.75f, 0.65f};
    Layer bone;
    bone.role = LayerRole::Focus;
    bone.isoHu = 200;
    bone.shader = SurfaceShader::Bone;
    bone.color = {0.95f, 0.92f, 0.82f};
    s.layers = {skin, bone};
    return s;
}

namespace {
constexpr std::array<std::string_view, 2> kRoleNames{"context", "focus"};
constexpr std::array<std::string_view, 4> kSourceNames{"iso", "segment", "volume", "mesh"};
constexpr std::array<std::string_view, 4> kShaderNames{"skin", "bone", "diffuse", "gooch"};
constexpr std::array<std::string_view, 3> kImportanceNames{"curvature", "distance",
                                                           "view-distance"};
constexpr std::array<std::string_view, 6> kViewNames{"anterior", "posterior", "left",
                                                     "right",    "superior",  "inferior"};
constexpr std::array<std::string_view, 2> kHotspotShapeNames{"sphere", "lens"};
constexpr std::array<std::string_view, 5> kDebugViewNames{"off", "positions", "normals",
                                                          "curvature", "importance"};
}  // namespace

template <>
std::span<const std::string_view> enumNames<LayerRole>() {
    return kRoleNames;
}
template <>
std::span<const std::string_view> enumNames<LayerSource>() {
    return kSourceNames;
}
template <>
std::span<const std::string_view> enumNames<SurfaceShader>() {
    return kShaderNames;
}
template <>
std::span<const std::string_view> enumNames<ImportanceMode>() {
    return kImportanceNames;
}
template <>
std::span<const std::string_view> enumNames<ViewDirection>() {
    return kViewNames;
}
template <>
std::span<const std::string_view> enumNames<HotspotShape>() {
    return kHotspotShapeNames;
}
template <>
std::span<const std::string_view> enumNames<DebugView>() {
    return kDebugViewNames;
}

std::string namesInWords(std::span<const std::string_view> names) {
    std::string out;
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i)
            out += i + 1 == names.size() ? " or " : ", ";
        out += names[i];
    }
    return out;
}

// The tables hold literals, so each name's data() ends in a NUL.
const char* toString(HotspotShape h) {
    return nameOf(h).data();
}
bool parseHotspotShape(const std::string& s, HotspotShape& out) {
    return parseEnum(s, out);
}
const char* toString(SurfaceShader s) {
    return nameOf(s).data();
}
const char* toString(ImportanceMode m) {
    return nameOf(m).data();
}
const char* toString(ViewDirection v) {
    return nameOf(v).data();
}
const char* toString(LayerRole r) {
    return nameOf(r).data();
}
const char* toString(LayerSource s) {
    return nameOf(s).data();
}
const char* toString(DebugView d) {
    return nameOf(d).data();
}
bool parseShader(const std::string& s, SurfaceShader& out) {
    return parseEnum(s, out);
}
bool parseImportance(const std::string& s, ImportanceMode& out) {
    return parseEnum(s, out);
}
bool parseView(const std::string& s, ViewDirection& out) {
    return parseEnum(s, out);
}

}  // namespace clearview::render
