#include "app/gui/SegmentEditorPreview.h"

#include "app/gui/Viewport.h"
#include "segmentation/SmoothedIndicator.h"

namespace clearview::app {

std::shared_ptr<const Volume> maskIndicator(const seg::BitMask& mask) {
    const std::optional<seg::IndexBox> box = seg::maskBounds(mask);
    if (!box)
        return nullptr;
    // A label map of the box alone: the indicator is cropped to it (with its margin) anyway.
    LabelMap crop;
    crop.grid = mask.grid();
    for (int a = 0; a < 3; ++a)
        crop.grid.dims[std::size_t(a)] = box->hi[std::size_t(a)] - box->lo[std::size_t(a)] + 1;
    crop.grid.origin =
        mask.grid().indexToLps({double(box->lo[0]), double(box->lo[1]), double(box->lo[2])});
    crop.labels.assign(crop.grid.voxelCount(), 0);
    std::size_t n = 0;
    for (int k = box->lo[2]; k <= box->hi[2]; ++k)
        for (int j = box->lo[1]; j <= box->hi[1]; ++j)
            for (int i = box->lo[0]; i <= box->hi[0]; ++i, ++n)
                crop.labels[n] = mask.get(i, j, k) ? 1 : 0;
    crop.segments = {Segment{1, "preview"}};
    return std::make_shared<const Volume>(seg::smoothedIndicator(crop, {1}));
}

SurfacePreview::SurfacePreview(QObject* context, Viewport* view)
    : view_(view),
      task_(context, {.done =
                          [this](std::shared_ptr<const Volume>&& field) {
                              if (on_) {
                                  if (field)
                                      view_->setPreviewSurface(layer_, std::move(field));
                                  else
                                      view_->clearPreviewSurface();
                                  ++made_;
                              }
                              if (waiting_)
                                  start(*std::exchange(waiting_, std::nullopt));
                          },
                      .failed =
                          [this](const QString&) {
                              // No surface for this one: the slices show the preview all the same.
                              view_->clearPreviewSurface();
                              if (waiting_)
                                  start(*std::exchange(waiting_, std::nullopt));
                          }}) {
    layer_.role = render::LayerRole::Focus;
    layer_.source = render::LayerSource::Segment;
    layer_.shader = render::SurfaceShader::Diffuse;
}

void SurfacePreview::show(const seg::BitMask& mask, const std::array<uint8_t, 3>& color,
                          const QString& name) {
    on_ = true;
    layer_.color = {color[0] / 255.0f, color[1] / 255.0f, color[2] / 255.0f};
    layer_.name = "preview of " + name.toStdString();
    if (task_.isRunning())
        waiting_ = mask;
    else
        start(mask);
}

void SurfacePreview::start(seg::BitMask mask) {
    task_.start([mask = std::move(mask)] { return maskIndicator(mask); });
}

void SurfacePreview::clear() {
    on_ = false;
    waiting_.reset();
    task_.abandon();
    view_->clearPreviewSurface();
}

}  // namespace clearview::app
