// Segment layers' surfaces prepared on a worker thread: the smoothed indicator the renderer
// extracts (keyed as the renderer keys it) and the signed distance to the surface (for the
// readouts). Until a layer's surface is ready the frame leaves it out.
#pragma once

#include <QObject>
#include <QString>

#include <functional>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "app/common/Study.h"
#include "app/gui/BackgroundTask.h"
#include "app/gui/CursorReadout.h"
#include "render/ViewSettings.h"

namespace cv::app {

class SegmentPreparer {
  public:
    struct Handlers {
        std::function<void(const QString& names)> started;
        // Done, with the keys whose surfaces could not be made and why (empty when none).
        std::function<void(const std::vector<render::DataKey>& failedKeys, const QString& error)>
            finished;
    };
    SegmentPreparer(QObject* context, Handlers handlers);

    // Another study: what was made or is being made for the previous one is dropped.
    void setStudy(std::shared_ptr<const Study> study);
    // Starts preparing the segment layers of s that `has` lacks (unless a preparation is running:
    // the rest starts when it is done). Throws InputError when the study has no label map.
    void prepare(const render::ViewSettings& s,
                 const std::function<bool(const render::DataKey& key)>& has);
    bool busy() const { return !preparing_.empty(); }
    // The indicators made since the last call, to upload.
    std::vector<std::pair<render::DataKey, Volume>> takeReady() {
        return std::exchange(ready_, {});
    }
    const DistanceFields& distances() const { return distances_; }

  private:
    struct Prepared {
        std::vector<std::pair<render::DataKey, Volume>> fields;
        std::vector<std::pair<render::DataKey, std::shared_ptr<const seg::SignedDistanceField>>>
            distances;
        std::vector<render::DataKey> failedKeys;
        QString error;
    };
    void done(Prepared&& p);

    Handlers handlers_;
    std::shared_ptr<const Study> study_;
    std::set<render::DataKey> preparing_;
    std::vector<std::pair<render::DataKey, Volume>> ready_;
    DistanceFields distances_;
    BackgroundTask<Prepared> task_;
};

}  // namespace cv::app
