#include "render/passes/LayerPlan.h"

#include <algorithm>

#include "core/Error.h"
#include "render/Clipping.h"

namespace clearview::render {

DataKey meshFieldKey(const Layer& mesh) {
    return DataKey::meshField(mesh.meshPath);
}

LayerPlan planLayers(const ViewSettings& s, const std::function<bool(const DataKey&)>& hasField,
                     const TransferLookup& transferOf) {
    if (int(s.layers.size()) > ViewSettings::kMaxLayers)
        throw UsageError("at most " + std::to_string(ViewSettings::kMaxLayers) +
                         " layers can be shown at once");
    LayerPlan plan;
    for (const Layer& l : s.layers) {
        LayerPlan::Entry e;
        e.focus = l.role == LayerRole::Focus;
        e.dataKey = l.key();
        switch (l.source) {
            case LayerSource::Iso:
                e.iso = float(l.isoHu);
                break;
            case LayerSource::Segment: {
                e.iso = 0.5f;
                const auto it = std::find(plan.fieldKeys.begin(), plan.fieldKeys.end(), e.dataKey);
                e.field = int(it - plan.fieldKeys.begin());
                if (it == plan.fieldKeys.end())
                    plan.fieldKeys.push_back(e.dataKey);
                break;
            }
            case LayerSource::Volume: {
                e.kind = LayerKind::Volume;
                e.transferRow = int(plan.transfers.size());
                const TransferFunction* tf = transferOf ? transferOf(l.transferFunction) : nullptr;
                if (!tf)
                    throw UsageError("volume layer's transfer function \"" + l.transferFunction +
                                     "\" has not been provided");
                plan.transfers.push_back(*tf);
                break;
            }
            case LayerSource::Mesh: {
                e.kind = LayerKind::Mesh;
                const DataKey key = meshFieldKey(l);
                if (e.focus && hasField && hasField(key)) {  // a target of distance importance
                    e.iso = 0.5f;
                    const auto it = std::find(plan.fieldKeys.begin(), plan.fieldKeys.end(), key);
                    e.field = int(it - plan.fieldKeys.begin());
                    if (it == plan.fieldKeys.end())
                        plan.fieldKeys.push_back(key);
                }
                break;
            }
        }
        const bool target =
            e.kind == LayerKind::Surface || (e.kind == LayerKind::Mesh && e.field > 0);
        if (e.focus && target && plan.focusSurface < 0)
            plan.focusSurface = int(plan.layers.size());
        plan.layers.push_back(e);
    }
    if (int(plan.fieldKeys.size()) > LayerPlan::kMaxFields)
        throw UsageError("at most " + std::to_string(LayerPlan::kMaxFields - 1) +
                         " different segment surfaces can be shown at once");
    return plan;
}

std::string glslLayerList(const std::vector<int>& values) {
    std::string out;
    for (int i = 0; i < ViewSettings::kMaxLayers; ++i) {
        if (i > 0)
            out += ",";
        out += std::to_string(i < int(values.size()) ? values[std::size_t(i)] : 0);
    }
    return out;
}

std::string shaderDefines(const LayerPlan& plan) {
    std::vector<int> kinds, focus, fields;
    std::string forward, backward;
    bool meshes = false;
    for (std::size_t i = 0; i < plan.layers.size(); ++i) {
        const LayerPlan::Entry& e = plan.layers[i];
        kinds.push_back(int(e.kind));
        focus.push_back(e.focus ? 1 : 0);
        fields.push_back(e.field);
        meshes = meshes || e.kind == LayerKind::Mesh;
        forward += " F(" + std::to_string(i) + ");";
        backward = " F(" + std::to_string(i) + ");" + backward;
    }
    return "#define CV_LAYER_COUNT " + std::to_string(plan.layers.size()) + "\n" +
           "#define CV_LAYER_KINDS " + glslLayerList(kinds) + "\n" + "#define CV_LAYER_FOCUS " +
           glslLayerList(focus) + "\n" + "#define CV_LAYER_FIELDS " + glslLayerList(fields) + "\n" +
           "#define CV_FOCUS_SURFACE " + std::to_string(std::max(plan.focusSurface, 0)) + "\n" +
           "#define CV_HAS_FOCUS_SURFACE " + (plan.focusSurface >= 0 ? "1" : "0") + "\n" +
           "#define CV_HAS_MESH_LAYERS " + (meshes ? "1" : "0") + "\n" +
           "#define CV_NO_DATA_SLABS " + std::to_string(plan.noData.size()) + "\n" +
           "#define CV_EACH_LAYER(F)" + forward + "\n" + "#define CV_EACH_LAYER_BACKWARDS(F)" +
           backward + "\n";
}

}  // namespace clearview::render
