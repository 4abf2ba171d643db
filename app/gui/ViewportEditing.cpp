// The 3D view's hooks for the Segment Editor (app/gui/SegmentEditor.h): its input, the ray under
// the cursor (scissors along the view), segments re-made after an edit, and the surface of a
// tool's preview drawn beyond the settings' layers.
#include <QPainter>

#include <set>

#include "app/gui/Viewport.h"
#include "render/Camera.h"

namespace clearview::app {

namespace {
// The preview's field is keyed by a label no label map holds.
constexpr int kPreviewLabel = -1;
constexpr std::size_t kMaxSegmentSurfaces = 9;
}  // namespace

void Viewport::setEditInput(ViewportInput* input) {
    editInput_ = input;
    requestFrame();
}

std::optional<ViewRay> Viewport::viewRay(QPointF widgetPos) const {
    if (!renderer_ || !renderer_->hasVolume())
        return std::nullopt;
    // The camera of the frame on screen, in physical pixels (drawOverlay's).
    const double dpr = devicePixelRatioF();
    const int w = framePixels().width(), h = framePixels().height();
    const render::CameraFrame c = render::makeCamera(settings_.camera, renderer_->grid(), w, h);
    return ViewRay{c.eye, c.rayDirection(widgetPos.x() * dpr, widgetPos.y() * dpr, w, h),
                   c.forward};
}

void Viewport::setStudySegments(std::shared_ptr<const Study> study,
                                const std::vector<int>& changed) {
    study_ = std::move(study);
    segments_.setStudySegments(study_, changed);
    proximity_.changed();
    clearCursorReadout();
    if (renderer_ && !volumeDirty_) {
        try {
            prepareMissingSegments();
        } catch (const std::exception&) {
            // reported by the next frame's applySettings()
        }
    }
    requestFrame();
}

void Viewport::setPreviewSurface(const render::Layer& layer, std::shared_ptr<const Volume> field) {
    previewLayer_ = layer;
    previewLayer_->source = render::LayerSource::Segment;
    previewLayer_->segments = {kPreviewLabel};
    previewLayer_->visible = true;
    previewField_ = std::move(field);
    requestFrame();
}

void Viewport::clearPreviewSurface() {
    if (!previewLayer_)
        return;
    previewLayer_.reset();
    previewField_.reset();
    requestFrame();
}

void Viewport::addPreviewSurface(render::ViewSettings& shown) {
    if (!previewLayer_)
        return;
    if (previewField_)  // GL context current: applySettings()
        renderer_->setField(previewLayer_->key(), *std::exchange(previewField_, nullptr));
    // Only where one pass has room for it (render/Renderer.h: layers and nine segment surfaces),
    // so that the preview never makes the renderer refuse the user's own layers.
    std::set<render::DataKey> surfaces;
    for (const render::Layer& l : shown.layers)
        if (l.source == render::LayerSource::Segment)
            surfaces.insert(l.key());
    if (renderer_->hasField(previewLayer_->key()) &&
        int(shown.layers.size()) < render::ViewSettings::kMaxLayers &&
        surfaces.size() < kMaxSegmentSurfaces)
        shown.layers.push_back(*previewLayer_);
}

}  // namespace clearview::app
