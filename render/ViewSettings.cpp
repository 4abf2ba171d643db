#include "render/ViewSettings.h"

namespace cv::render {

int ViewSettings::focusLayerIndex() const {
    for (std::size_t i = 0; i < layers.size(); ++i)
        if (layers[i].role == LayerRole::Focus) return int(i);
    return -1;
}

ViewSettings skinBonePreset() {
    ViewSettings s;
    s.layers = {
        Layer{LayerRole::Context, -500, SurfaceShader::Skin, {0.9f, 0.75f, 0.65f}},
        Layer{LayerRole::Focus, 300, SurfaceShader::Bone, {0.95f, 0.92f, 0.82f}},
    };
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
}  // namespace

const char* toString(SurfaceShader s) { return kShaderNames[std::size_t(s)]; }
const char* toString(ImportanceMode m) { return kImportanceNames[std::size_t(m)]; }
const char* toString(ViewDirection v) { return kViewNames[std::size_t(v)]; }
const char* toString(LayerRole r) { return r == LayerRole::Focus ? "focus" : "context"; }
bool parseShader(const std::string& s, SurfaceShader& out) { return parseName(s, kShaderNames, out); }
bool parseImportance(const std::string& s, ImportanceMode& out) {
    return parseName(s, kImportanceNames, out);
}
bool parseView(const std::string& s, ViewDirection& out) { return parseName(s, kViewNames, out); }

}  // namespace cv::render
