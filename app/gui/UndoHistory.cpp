#include "app/gui/UndoHistory.h"

#include <QUndoCommand>

namespace clearview::app {

class UndoHistory::Step : public QUndoCommand {
  public:
    Step(UndoHistory* history, ViewState before, ViewState after)
        : history_(history), before_(std::move(before)), after_(std::move(after)) {
        setText("view change");
    }
    void undo() override { history_->apply(before_); }
    void redo() override {
        if (std::exchange(first_, false))
            return;  // pushed once the change was made: nothing to do
        history_->apply(after_);
    }

  private:
    UndoHistory* history_;
    ViewState before_, after_;
    bool first_ = true;
};

class UndoHistory::OtherStep : public QUndoCommand {
  public:
    OtherStep(UndoHistory* history, const QString& text, std::function<void()> undo,
              std::function<void()> redo)
        : history_(history), undo_(std::move(undo)), redo_(std::move(redo)) {
        setText(text);
    }
    void undo() override { history_->run(undo_); }
    void redo() override {
        if (std::exchange(first_, false))
            return;  // pushed once done
        history_->run(redo_);
    }

  private:
    UndoHistory* history_;
    std::function<void()> undo_, redo_;
    bool first_ = true;
};

UndoHistory::UndoHistory(Capture capture, Restore restore, QObject* parent)
    : QObject(parent), capture_(std::move(capture)), restore_(std::move(restore)) {
    timer_.setSingleShot(true);
    timer_.setInterval(kSettleMs);
    connect(&timer_, &QTimer::timeout, this, &UndoHistory::settle);
    stack_.setUndoLimit(200);
}

bool UndoHistory::differs(const ViewState& a, const ViewState& b) {
    if (!a.hotspotPinned && !b.hotspotPinned) {
        ViewState c = b;
        c.view.hasFocusPoint = a.view.hasFocusPoint;
        c.view.focusPoint = a.view.focusPoint;
        return !(a == c);
    }
    return !(a == b);
}

void UndoHistory::reset() {
    timer_.stop();
    stack_.clear();
    last_ = capture_();
    emit changed();
}

void UndoHistory::noteChange() {
    if (!restoring_)
        timer_.start();
}

void UndoHistory::settle() {
    timer_.stop();
    if (restoring_)
        return;
    ViewState now = capture_();
    if (!differs(last_, now))
        return;
    stack_.push(new Step(this, last_, now));
    last_ = std::move(now);
    emit changed();
}

void UndoHistory::undo() {
    settle();  // a change still resting is the step undone
    if (stack_.canUndo())
        stack_.undo();
}

void UndoHistory::redo() {
    settle();  // a change made after an undo drops the steps undone (QUndoStack::push)
    if (stack_.canRedo())
        stack_.redo();
}

void UndoHistory::pushStep(const QString& text, std::function<void()> undo,
                           std::function<void()> redo) {
    timer_.stop();
    stack_.push(new OtherStep(this, text, std::move(undo), std::move(redo)));
    last_ = capture_();  // the segment list as the step left it: no view change
    emit changed();
}

void UndoHistory::run(const std::function<void()>& change) {
    restoring_ = true;
    change();
    restoring_ = false;
    timer_.stop();
    last_ = capture_();
    emit changed();
}

void UndoHistory::apply(const ViewState& s) {
    restoring_ = true;
    restore_(s);
    restoring_ = false;
    timer_.stop();  // what restoring changed is no new step
    last_ = s;
    emit changed();
}

}  // namespace clearview::app
