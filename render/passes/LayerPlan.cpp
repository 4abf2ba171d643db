#include "render/passes/LayerPlan.h"

#include <algorithm>

#include "io/data/Error.h"

namespace cv::render {

LayerPlan planLayers(const ViewSettings& s) {
    if (int(s.layers.size()) > ViewSettings::kMaxLayers)
        throw UsageError("at most " + std::to_string(ViewSettings::kMaxLayers) + " layers can be shown at once");
    LayerPlan plan;
    for (const Layer& l : s.layers) {
        LayerPlan::Entry e;
        e.focus = l.role == LayerRole::Focus;
        e.dataKey = l.dataKey();
        switch (l.source) {
            case LayerSource::Iso: e.iso = float(l.isoHu); break;
            case LayerSource::Segment: {
                e.iso = 0.5f;
                const auto it = std::find(plan.fieldKeys.begin(), plan.fieldKeys.end(), e.dataKey);
                e.field = int(it - plan.fieldKeys.begin());
                if (it == plan.fieldKeys.end()) plan.fieldKeys.push_back(e.dataKey);
                break;
            }
            case LayerSource::Volume:
                if (e.focus) throw UsageError("a volume layer is context; use a surface as focus");
                e.kind = LayerKind::Volume;
                e.transferRow = int(plan.transfers.size());
                plan.transfers.push_back(transferFunctionNamed(l.transferFunction));
                break;
            case LayerSource::Mesh: e.kind = LayerKind::Mesh; break;
        }
        if (e.focus && e.kind == LayerKind::Surface && plan.focusSurface < 0)
            plan.focusSurface = int(plan.layers.size());
        plan.layers.push_back(e);
    }
    if (int(plan.fieldKeys.size()) > LayerPlan::kMaxFields)
        throw UsageError("at most " + std::to_string(LayerPlan::kMaxFields - 1) +
                         " different segment surfaces can be shown at once");
    return plan;
}

}  // namespace cv::render
