#include "app/gui/SegmentPreparer.h"

#include <QStringList>

#include <algorithm>

#include "io/data/Error.h"
#include "segmentation/SmoothedIndicator.h"

namespace cv::app {

SegmentPreparer::SegmentPreparer(QObject* context, Handlers handlers)
    : handlers_(std::move(handlers)),
      task_(context, {.done = [this](Prepared&& p) { done(std::move(p)); },
                      .failed =
                          [this](const QString& error) {
                              preparing_.clear();
                              handlers_.finished({}, error);
                          }}) {}

void SegmentPreparer::setStudy(std::shared_ptr<const Study> study) {
    study_ = std::move(study);
    task_.abandon();
    preparing_.clear();
    ready_.clear();
    distances_.clear();
}

void SegmentPreparer::prepare(const render::ViewSettings& s,
                              const std::function<bool(const render::DataKey&)>& has) {
    if (task_.isRunning() || !study_)
        return;  // what is still missing starts when it is done
    std::vector<std::pair<render::DataKey, std::vector<int>>> missing;
    QStringList names;
    for (const render::Layer& l : s.layers) {
        if (l.source != render::LayerSource::Segment || has(l.key()))
            continue;
        if (std::any_of(missing.begin(), missing.end(),
                        [&](const auto& m) { return m.first == l.key(); }))
            continue;
        missing.emplace_back(l.key(), l.segments);
        names << QString::fromStdString(l.name);
    }
    if (missing.empty())
        return;
    if (!study_->labels)
        throw InputError("segment layers need a label map (--labels FILE)");
    for (const auto& m : missing)
        preparing_.insert(m.first);
    handlers_.started(names.join(", "));
    task_.start([study = study_, missing] {  // the worker holds the study
        Prepared out;
        for (const auto& [key, labels] : missing) {
            try {
                out.fields.emplace_back(key, seg::smoothedIndicator(*study->labels, labels));
                out.distances.emplace_back(key, std::make_shared<const seg::SignedDistanceField>(
                                                    seg::signedDistance(*study->labels, labels)));
            } catch (const std::exception& e) {
                out.failedKeys.push_back(key);
                out.error = QString::fromStdString(e.what());
            }
        }
        return out;
    });
}

void SegmentPreparer::done(Prepared&& p) {
    preparing_.clear();
    for (auto& f : p.fields)
        ready_.push_back(std::move(f));
    for (auto& [key, field] : p.distances)
        distances_[key] = field;
    handlers_.finished(p.failedKeys, p.error);
}

}  // namespace cv::app
