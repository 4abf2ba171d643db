// The 3D view's preview of what a Segment Editor tool would make (app/gui/SegmentEditor.h): the
// mask's surface made as a segment's is (seg::smoothedIndicator over the mask's box) on a worker
// thread and drawn beyond the view's layers (Viewport::setPreviewSurface). One is made at a time;
// masks given meanwhile wait, and only the newest of them is made next, so that the preview keeps
// up with a slider without a queue of stale surfaces.
#pragma once

#include <QObject>
#include <QString>

#include <array>
#include <memory>
#include <optional>

#include "app/gui/BackgroundTask.h"
#include "core/Volume.h"
#include "render/ViewSettings.h"
#include "segmentation/BitMask.h"

namespace clearview::app {

class Viewport;

// The smoothed indicator of a mask's voxels, on the crop of its box (LPS; 0..32767 for 0..1), as
// the renderer takes a segment's. Null for an empty mask.
std::shared_ptr<const Volume> maskIndicator(const seg::BitMask& mask);

class SurfacePreview {
  public:
    SurfacePreview(QObject* context, Viewport* view);
    // Shows this mask's surface in the segment's colour once made (an empty mask: none).
    void show(const seg::BitMask& mask, const std::array<uint8_t, 3>& color, const QString& name);
    void clear();
    bool busy() const { return task_.isRunning() || waiting_.has_value(); }
    // Previews handed to the view since the start (tests wait on it).
    int made() const { return made_; }

  private:
    void start(seg::BitMask mask);

    Viewport* view_;
    render::Layer layer_;
    bool on_ = false;
    int made_ = 0;
    std::optional<seg::BitMask> waiting_;
    BackgroundTask<std::shared_ptr<const Volume>> task_;
};

}  // namespace clearview::app
