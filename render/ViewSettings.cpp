#include "render/ViewSettings.h"

namespace cv::render {

DataKey Layer::key() const {
    switch (source) {
        case LayerSource::Segment: return DataKey::segment(segments);
        case LayerSource::Mesh: return DataKey::mesh(meshPath);
        default: return DataKey::ct();
    }
}

std::string Layer::dataKey() const { return key().text(); }

std::string Layer::spec() const {
    switch (source) {
        case LayerSource::Iso: {
            std::string v = std::to_string(isoHu);
            v.erase(v.find_last_not_of('0') + 1);
            if (!v.empty() && v.back() == '.') v.pop_back();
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
        case LayerSource::Volume: return "volume";
        case LayerSource::Mesh: return "mesh:" + meshPath;
    }
    return "";
}

int ViewSettings::focusLayerIndex() const {
    for (std::size_t i = 0; i < layers.size(); ++i)
        if (layers[i].role == LayerRole::Focus) return int(i);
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
    bone.isoHu = 300;
    bone.shader = SurfaceShader::Bone;
    bone.color = {0.95f, 0.92f, 0.82f};
    s.layers = {skin, bone};
    return s;
}

namespace {
template <typename E, std::size_t N>
bool parseName(const std::string& s, const std::array<const char*, N>& names, E& out) {
    for (std::size_t i = 0; i < N; ++i)
        if (s == names[i]) {
            out = E(i);
            return true;
        }
    return false;
}
constexpr std::array<const char*, 4> kShaderNames{"skin", "bone", "diffuse", "gooch"};
constexpr std::array<const char*, 3> kImportanceNames{"curvature", "distance", "view-distance"};
constexpr std::array<const char*, 6> kViewNames{"anterior", "posterior", "left",
                                                "right",    "superior",  "inferior"};
constexpr std::array<const char*, 2> kHotspotShapeNames{"sphere", "lens"};
}  // namespace

const char* toString(HotspotShape h) { return kHotspotShapeNames[std::size_t(h)]; }
bool parseHotspotShape(const std::string& s, HotspotShape& out) { return parseName(s, kHotspotShapeNames, out); }
const char* toString(SurfaceShader s) { return kShaderNames[std::size_t(s)]; }
const char* toString(ImportanceMode m) { return kImportanceNames[std::size_t(m)]; }
const char* toString(ViewDirection v) { return kViewNames[std::size_t(v)]; }
const char* toString(LayerRole r) { return r == LayerRole::Focus ? "focus" : "context"; }
const char* toString(LayerSource s) {
    constexpr std::array<const char*, 4> names{"iso", "segment", "volume", "mesh"};
    return names[std::size_t(s)];
}
bool parseShader(const std::string& s, SurfaceShader& out) { return parseName(s, kShaderNames, out); }
bool parseImportance(const std::string& s, ImportanceMode& out) {
    return parseName(s, kImportanceNames, out);
}
bool parseView(const std::string& s, ViewDirection& out) { return parseName(s, kViewNames, out); }

}  // namespace cv::render
