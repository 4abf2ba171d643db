// One piece of work on a worker thread whose outcome comes back on the UI thread: a value, an
// error message (any exception's what()), or "cancelled" (io's Cancelled). Each start() makes
// a new generation and abandons the earlier runs, so a result that arrives after the study it
// belongs to was replaced is dropped, never shown; abandon() does the same without starting.
#pragma once

#include <QFutureWatcher>
#include <QObject>
#include <QString>
#include <QtConcurrent/QtConcurrent>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/Error.h"

namespace clearview::app {

// What a worker sees of its run: whether it has been asked to stop (Cancel, or a newer run).
class TaskControl {
  public:
    bool stopRequested() const { return stop_->load(); }
    // For io::Progress: true while the run may go on.
    std::shared_ptr<const std::atomic<bool>> stopFlag() const { return stop_; }

  private:
    template <typename T>
    friend class BackgroundTask;
    std::shared_ptr<std::atomic<bool>> stop_ = std::make_shared<std::atomic<bool>>(false);
};

template <typename T>
class BackgroundTask {
  public:
    struct Handlers {
        std::function<void(T&&)> done = {};
        std::function<void(const QString& error)> failed = {};
        std::function<void()> cancelled = {};  // optional
    };

    // The handlers run on `context`'s thread, and never after this task is destroyed.
    BackgroundTask(QObject* context, Handlers handlers)
        : context_(context), handlers_(std::move(handlers)) {}
    ~BackgroundTask() {
        abandon();
        waitForFinished();
    }
    BackgroundTask(const BackgroundTask&) = delete;
    BackgroundTask& operator=(const BackgroundTask&) = delete;

    // Runs work() or work(const TaskControl&) on the thread pool; returns its generation.
    template <typename F>
    std::uint64_t start(F work) {
        abandon();
        Run& run = runs_.emplace_back();
        run.generation = generation_;
        run.watcher = std::make_unique<QFutureWatcher<Outcome>>();
        QFutureWatcher<Outcome>* watcher = run.watcher.get();
        QObject::connect(watcher, &QFutureWatcher<Outcome>::finished, context_,
                         [this, watcher] { finished(watcher); });
        watcher->setFuture(
            QtConcurrent::run([work = std::move(work), control = run.control]() mutable {
                Outcome out;
                try {
                    if constexpr (std::is_invocable_v<F&, const TaskControl&>)
                        out.value.emplace(work(control));
                    else
                        out.value.emplace(work());
                } catch (const Cancelled&) {
                    out.cancelled = true;
                } catch (const std::exception& e) {
                    out.error = QString::fromStdString(e.what());
                }
                return out;
            }));
        return generation_;
    }
    // Asks the current run to stop; its outcome still comes back (as cancelled, if it stopped).
    void cancel() {
        if (Run* r = current())
            r->control.stop_->store(true);
    }
    // Asks every run to stop and drops whatever they return.
    void abandon() {
        for (Run& r : runs_)
            r.control.stop_->store(true);
        ++generation_;
    }
    // Whether the current generation's run has not yet delivered its outcome.
    bool isRunning() const {
        return std::any_of(runs_.begin(), runs_.end(),
                           [this](const Run& r) { return r.generation == generation_; });
    }
    std::uint64_t generation() const { return generation_; }
    // Blocks until every run's work is done (their outcomes are delivered by the event loop).
    void waitForFinished() {
        for (Run& r : runs_)
            r.watcher->waitForFinished();
    }

  private:
    struct Outcome {
        std::optional<T> value;
        QString error;
        bool cancelled = false;
    };
    struct Run {
        std::uint64_t generation = 0;
        TaskControl control;
        std::unique_ptr<QFutureWatcher<Outcome>> watcher;
    };

    Run* current() {
        for (Run& r : runs_)
            if (r.generation == generation_)
                return &r;
        return nullptr;
    }
    void finished(QFutureWatcher<Outcome>* watcher) {
        const auto it = std::find_if(runs_.begin(), runs_.end(),
                                     [&](const Run& r) { return r.watcher.get() == watcher; });
        if (it == runs_.end())
            return;
        const bool stale = it->generation != generation_;
        Outcome out = watcher->result();
        it->watcher.release()->deleteLater();  // it is the sender of this very signal
        runs_.erase(it);
        if (stale)
            return;  // a newer run, or abandon(), made it worthless
        if (out.cancelled) {
            if (handlers_.cancelled)
                handlers_.cancelled();
        } else if (out.value) {
            handlers_.done(std::move(*out.value));
        } else {
            handlers_.failed(out.error);
        }
    }

    QObject* context_;
    Handlers handlers_;
    std::uint64_t generation_ = 0;
    std::vector<Run> runs_;
};

}  // namespace clearview::app
