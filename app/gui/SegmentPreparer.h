// Segment layers' surfaces prepared on a worker thread: the smoothed indicator the renderer
// extracts (keyed as the renderer keys it) and the signed distance to that same surface (for the
// readouts: app/common/Proximity.h). The worker makes the layers' indicators one after another,
// each handed over as soon as it is ready, so that the frame shows the first segments while the
// others are still being made, and then their distance fields; until a layer's surface is ready the
// frame leaves it out, and the layer counts as being prepared until its distance field is there
// too. What all the segments of a study share (one pass over the label map for every label's box,
// seg::labelExtents) is made once per study.
#pragma once

#include <QObject>
#include <QString>

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "app/common/Study.h"
#include "app/gui/BackgroundTask.h"
#include "app/gui/CursorReadout.h"
#include "render/ViewSettings.h"
#include "segmentation/LabelOps.h"

namespace clearview::app {

class SegmentPreparer {
  public:
    struct Handlers {
        // Preparing begins, or goes on after a segment was handed over: the layers still to come.
        std::function<void(const QString& names)> started;
        // A segment layer's surface is ready (its indicator waits in takeReady()), or could not
        // be made: then failedKeys holds its key and `error` says why; and once more, with no
        // key, when the last distance field has come. busy() tells whether more follow.
        std::function<void(const std::vector<render::DataKey>& failedKeys, const QString& error)>
            finished;
    };
    SegmentPreparer(QObject* context, Handlers handlers);

    // Another study: what was made or is being made for the previous one is dropped.
    void setStudy(std::shared_ptr<const Study> study);
    // The same study with the segments `changed` (label values) edited: every layer showing any
    // of them is made again at the next prepare() though the renderer has its surface (shown
    // until the new one is ready); the others and their distance fields stay.
    void setStudySegments(std::shared_ptr<const Study> study, const std::vector<int>& changed);
    // Queues the segment layers of s that `has` lacks and that are not queued yet, and starts on
    // them. Throws InputError when the study has no label map.
    void prepare(const render::ViewSettings& s,
                 const std::function<bool(const render::DataKey& key)>& has);
    bool busy() const { return !preparing_.empty(); }
    // The indicators made since the last call, to upload.
    std::vector<std::pair<render::DataKey, Volume>> takeReady() {
        return std::exchange(ready_, {});
    }
    const DistanceFields& distances() const { return distances_; }

  private:
    struct Job {
        render::DataKey key;
        std::vector<int> labels;
        QString name;
        long edits = 0;  // editsOf(key) when the run that makes it started
    };
    // A step of one segment, handed over from the worker as soon as it is made: its indicator
    // (or why it could not be made), later its distance field.
    struct Result {
        render::DataKey key;
        std::optional<Volume> field;
        std::shared_ptr<const seg::SignedDistanceField> distance;
        QString error;  // when the field could not be made
        bool distanceOnly = false;
    };
    // A run's end: the label boxes it made or used, for the next run.
    struct Prepared {
        std::shared_ptr<const seg::LabelExtents> extents;
    };
    void startRun();
    void deliver(Result&& r);
    void runEnded(std::shared_ptr<const seg::LabelExtents> extents);
    void failed(const QString& error);
    QString pendingNames() const;
    // How often the key's labels were edited in this study (setStudySegments).
    long editsOf(const render::DataKey& key) const;

    QObject* context_;
    Handlers handlers_;
    std::shared_ptr<const Study> study_;
    std::shared_ptr<const seg::LabelExtents> extents_;  // of study_->labels, once made
    std::deque<Job> queue_;                             // not started yet
    std::vector<Job> running_;                          // on the worker, not handed over yet
    std::set<render::DataKey> preparing_;               // queue_ and running_
    // Results from a run that setStudy() abandoned carry another token and are dropped.
    std::shared_ptr<const int> runToken_;
    std::vector<std::pair<render::DataKey, Volume>> ready_;
    DistanceFields distances_;
    std::map<int, long> edits_;                 // label value -> times edited
    std::map<render::DataKey, long> madeFrom_;  // editsOf(key) of the surface handed over
    BackgroundTask<Prepared> task_;
};

}  // namespace clearview::app
