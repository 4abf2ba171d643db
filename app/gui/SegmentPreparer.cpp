#include "app/gui/SegmentPreparer.h"

#include <QMetaObject>
#include <QStringList>

#include <algorithm>

#include "core/Error.h"
#include "segmentation/SignedDistance.h"
#include "segmentation/SmoothedIndicator.h"

namespace clearview::app {

SegmentPreparer::SegmentPreparer(QObject* context, Handlers handlers)
    : context_(context),
      handlers_(std::move(handlers)),
      task_(context, {.done = [this](Prepared&& p) { runEnded(std::move(p.extents)); },
                      .failed = [this](const QString& error) { failed(error); }}) {}

void SegmentPreparer::setStudy(std::shared_ptr<const Study> study) {
    study_ = std::move(study);
    task_.abandon();
    runToken_.reset();
    extents_.reset();
    queue_.clear();
    running_.clear();
    preparing_.clear();
    ready_.clear();
    distances_.clear();
    edits_.clear();
    madeFrom_.clear();
}

long SegmentPreparer::editsOf(const render::DataKey& key) const {
    long n = 0;
    for (int v : key.segments)
        if (const auto it = edits_.find(v); it != edits_.end())
            n += it->second;
    return n;
}

void SegmentPreparer::setStudySegments(std::shared_ptr<const Study> study,
                                       const std::vector<int>& changed) {
    study_ = std::move(study);
    extents_.reset();  // the edited labels' boxes moved
    for (int v : changed)
        ++edits_[v];
    auto touched = [&](const render::DataKey& key) {
        return std::any_of(key.segments.begin(), key.segments.end(), [&](int v) {
            return std::find(changed.begin(), changed.end(), v) != changed.end();
        });
    };
    // A run under way reads the labels as they were: it is dropped, and the next prepare() queues
    // what it was making again (the jobs still queued are made from the new labels).
    if (task_.isRunning()) {
        task_.abandon();
        runToken_.reset();
        for (const Job& j : running_)
            preparing_.erase(j.key);
        running_.clear();
    }
    std::erase_if(ready_, [&](const auto& r) { return touched(r.first); });
    std::erase_if(distances_, [&](const auto& d) { return touched(d.first); });
    if (!queue_.empty())
        startRun();
}

void SegmentPreparer::prepare(const render::ViewSettings& s,
                              const std::function<bool(const render::DataKey&)>& has) {
    if (!study_)
        return;
    std::vector<Job> missing;
    for (const render::Layer& l : s.layers) {
        if (l.source != render::LayerSource::Segment)
            continue;
        // A surface the renderer has is stale when its labels were edited since it was made.
        const auto made = madeFrom_.find(l.key());
        const bool current =
            has(l.key()) && (made == madeFrom_.end() ? 0 : made->second) == editsOf(l.key());
        if (current || preparing_.count(l.key()) ||
            std::any_of(ready_.begin(), ready_.end(),
                        [&](const auto& r) { return r.first == l.key(); }))
            continue;  // there, on its way, or made and waiting to be uploaded
        preparing_.insert(l.key());
        missing.push_back({l.key(), l.segments, QString::fromStdString(l.name)});
    }
    if (missing.empty())
        return;
    if (!study_->labels) {
        for (const Job& j : missing)
            preparing_.erase(j.key);
        throw InputError("segment layers need a label map (--labels FILE)");
    }
    for (Job& j : missing)
        queue_.push_back(std::move(j));
    if (!task_.isRunning())
        startRun();
    handlers_.started(pendingNames());
}

QString SegmentPreparer::pendingNames() const {
    QStringList names;
    for (const Job& j : running_)
        names << j.name;
    for (const Job& j : queue_)
        names << j.name;
    return names.join(", ");
}

void SegmentPreparer::startRun() {
    if (queue_.empty())
        return;
    running_.assign(std::make_move_iterator(queue_.begin()), std::make_move_iterator(queue_.end()));
    queue_.clear();
    for (Job& j : running_)
        j.edits = editsOf(j.key);  // made from the labels as they are now
    runToken_ = std::make_shared<const int>(0);
    // The worker holds the study; the label boxes are made once (by the first run) and kept.
    task_.start([this, context = context_, token = runToken_, study = study_, extents = extents_,
                 jobs = running_](const TaskControl& control) {
        Prepared out;
        out.extents =
            extents ? extents
                    : std::make_shared<const seg::LabelExtents>(seg::labelExtents(*study->labels));
        // To the UI thread at once, not at the end of the run; dropped there when the study
        // changed meanwhile, and never run once the context is gone.
        auto post = [&](const std::shared_ptr<Result>& r) {
            QMetaObject::invokeMethod(
                context,
                [this, token, r] {
                    if (token == runToken_)
                        deliver(std::move(*r));
                },
                Qt::QueuedConnection);
        };
        // First every indicator (what the frame shows), then the distance fields (the readouts);
        // each segment's intermediate buffers kept for the next.
        seg::Scratch scratch;
        // Each indicator is kept for its distance field, the distance to its own surface.
        std::vector<std::pair<const Job*, Volume>> made;
        for (const Job& job : jobs) {
            if (control.stopRequested())
                return out;
            auto r = std::make_shared<Result>();
            r->key = job.key;
            try {
                r->field =
                    seg::smoothedIndicator(*study->labels, *out.extents, job.labels, scratch);
                made.emplace_back(&job, *r->field);
            } catch (const std::exception& e) {
                r->error = QString::fromStdString(e.what());
            }
            post(r);
        }
        for (const auto& [job, indicator] : made) {
            if (control.stopRequested())
                return out;
            auto r = std::make_shared<Result>();
            r->key = job->key;
            try {
                r->distance = std::make_shared<const seg::SignedDistanceField>(seg::signedDistance(
                    *study->labels, *out.extents, job->labels, indicator, scratch));
            } catch (const std::exception&) {
                // No readout for this segment; it is shown all the same.
                r->distance = nullptr;
            }
            r->distanceOnly = true;
            post(r);
        }
        return out;
    });
}

void SegmentPreparer::deliver(Result&& r) {
    // All the state first, then the handlers (which may call prepare() again).
    if (r.distanceOnly) {
        // The last step of a layer: it is no longer being prepared.
        if (r.distance)
            distances_[r.key] = r.distance;
        preparing_.erase(r.key);
        std::erase_if(running_, [&](const Job& j) { return j.key == r.key; });
        if (!busy())
            handlers_.finished({}, {});  // every readout has its distances now
        return;
    }
    std::vector<render::DataKey> failedKeys;
    if (r.field) {
        for (const Job& j : running_)
            if (j.key == r.key)
                madeFrom_[r.key] = j.edits;
        ready_.emplace_back(r.key, std::move(*r.field));
    } else {
        failedKeys.push_back(r.key);
        preparing_.erase(r.key);
        std::erase_if(running_, [&](const Job& j) { return j.key == r.key; });
    }
    handlers_.finished(failedKeys, r.error);
    if (busy())
        handlers_.started(pendingNames());
}

void SegmentPreparer::runEnded(std::shared_ptr<const seg::LabelExtents> extents) {
    // Every result of the run was posted before its end and has been handed over; a layer it
    // stopped before is made again when a frame next asks for it.
    extents_ = std::move(extents);
    for (const Job& j : running_)
        preparing_.erase(j.key);
    running_.clear();
    startRun();  // the layers queued meanwhile
}

void SegmentPreparer::failed(const QString& error) {
    // The run ended without its results (the label boxes could not be made): none of the layers
    // it was making or that wait can be shown.
    std::vector<render::DataKey> keys(preparing_.begin(), preparing_.end());
    queue_.clear();
    running_.clear();
    preparing_.clear();
    handlers_.finished(keys, error);
}

}  // namespace clearview::app
