// How the settings' layers map onto the passes: which field each samples (slot 0 is the CT),
// which render target each writes, which transfer-function row a volume layer uses. Worked out
// once per settings change (render/Renderer.cpp) and read by every pass.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "render/TransferFunction.h"
#include "render/ViewSettings.h"

namespace cv::render {

enum class LayerKind { Surface = 0, Volume = 1, Mesh = 2 };  // shaders/lib/layers.glsl

struct LayerPlan {
    static constexpr int kMaxFields = 10;  // shaders/lib/fields.glsl: the CT and nine segment surfaces

    struct Entry {
        LayerKind kind = LayerKind::Surface;
        bool focus = false;
        int field = 0;        // slot
        float iso = 0;        // in field units
        int transferRow = -1;  // volume layers
        std::string dataKey;
    };
    std::vector<Entry> layers;
    std::vector<std::string> fieldKeys{""};  // slot -> data key
    std::vector<TransferFunction> transfers;  // one per volume layer
    int focusSurface = -1;  // the first focus surface layer (a proximity target: surfaces, meshes with a field)
};

// The key of a mesh focus layer's field (seg::meshIndicator), by which distance importance
// measures to the mesh: "meshfield:<path>".
std::string meshFieldKey(const Layer& mesh);

// Throws UsageError for more than ViewSettings::kMaxLayers layers or more distinct segment
// surfaces than one pass samples. `hasField` tells which mesh focus layers come with a field
// (meshFieldKey): those get a slot and count as focus surfaces for distance importance.
LayerPlan planLayers(const ViewSettings& settings, const std::function<bool(const std::string&)>& hasField = {});

// Constants GLSL shares with C++, as #defines (CV_MAX_CLIP_PLANES: shaders/lib/clip.glsl).
std::string sharedDefines();

// The plan as GLSL #defines (shaders/lib/layers.glsl): the layer count, kinds, roles and field
// slots as constants, and CV_EACH_LAYER(F) / CV_EACH_LAYER_BACKWARDS(F) calling F(0); F(1); ...
// Iso-values stay uniforms: dragging one recompiles nothing. Includes sharedDefines().
std::string shaderDefines(const LayerPlan& plan);

// "a,b,c,0,0,...": `values` padded with zeros to ViewSettings::kMaxLayers, for a GLSL array
// initialiser.
std::string glslLayerList(const std::vector<int>& values);

}  // namespace cv::render
