// How the settings' layers map onto the passes: which field each samples (slot 0 is the CT),
// which render target each writes, which transfer-function row a volume layer uses. Worked out
// once per settings change (render/Renderer.cpp) from the settings and the data the application
// gave the renderer (fields, transfer functions: values, never files), and read by every pass.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/NoData.h"
#include "render/DataKey.h"
#include "render/TransferFunction.h"
#include "render/ViewSettings.h"
#include "render/gl/ShaderConstants.h"
#include "render/passes/LayerKind.h"

namespace clearview::render {

struct LayerPlan {
    static constexpr int kMaxFields = gl::kMaxFields;  // the CT and nine segment surfaces

    struct Entry {
        LayerKind kind = LayerKind::Surface;
        bool focus = false;
        int field = 0;         // slot
        float iso = 0;         // in field units
        int transferRow = -1;  // volume layers
        DataKey dataKey;
    };
    std::vector<Entry> layers;
    std::vector<DataKey> fieldKeys{DataKey::ct()};  // slot -> data key
    std::vector<TransferFunction> transfers;        // one per volume layer
    int focusSurface =
        -1;  // the first focus surface layer (a proximity target: surfaces, meshes with a field)
    // Where the CT holds no data (core/NoData.h), which every ray-cast layer leaves out as a
    // cut; the renderer gives them from its volume. Their number is compiled in.
    std::vector<NoDataSlab> noData;
};

// The key of a mesh focus layer's field (seg::meshIndicator), by which distance importance
// measures to the mesh.
DataKey meshFieldKey(const Layer& mesh);

// The transfer function the application gave under a volume layer's Layer::transferFunction
// (a preset name or a file's path), or null.
using TransferLookup = std::function<const TransferFunction*(const std::string& name)>;

// Throws UsageError for more than ViewSettings::kMaxLayers layers, more distinct segment
// surfaces than one pass samples, or a volume layer whose transfer function `transferOf` lacks.
// `hasField` tells which mesh focus layers come with a field (meshFieldKey): those get a slot
// and count as focus surfaces for distance importance.
LayerPlan planLayers(const ViewSettings& settings,
                     const std::function<bool(const DataKey&)>& hasField = {},
                     const TransferLookup& transferOf = {});

// The plan as GLSL #defines (shaders/lib/layers.glsl): the layer count, kinds, roles and field
// slots as constants, and CV_EACH_LAYER(F) / CV_EACH_LAYER_BACKWARDS(F) calling F(0); F(1); ...
// Iso-values stay uniforms: dragging one recompiles nothing. The constants GLSL shares with C++
// are not here: every shader gets them (render/gl/ShaderConstants.h).
std::string shaderDefines(const LayerPlan& plan);

// "a,b,c,0,0,...": `values` padded with zeros to ViewSettings::kMaxLayers, for a GLSL array
// initialiser.
std::string glslLayerList(const std::vector<int>& values);

}  // namespace clearview::render
