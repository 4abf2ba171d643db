// The measurements of the slice views (app/common/Measurement.h), shared by the views that draw
// and edit them and the list that shows them, with the one selected; `changed` after each edit.
#pragma once

#include <QObject>

#include <utility>
#include <vector>

#include "app/common/Measurement.h"

namespace clearview::app {

class MeasurementStore : public QObject {
    Q_OBJECT
  public:
    using QObject::QObject;

    const std::vector<Measurement>& list() const { return list_; }
    int selected() const { return selected_; }  // -1: none

    // The new one is selected.
    void add(Measurement m) {
        list_.push_back(std::move(m));
        selected_ = int(list_.size()) - 1;
        emit changed();
    }
    void replace(int i, Measurement m) {
        if (i < 0 || i >= int(list_.size()))
            return;
        list_[std::size_t(i)] = std::move(m);
        emit changed();
    }
    void remove(int i) {
        if (i < 0 || i >= int(list_.size()))
            return;
        list_.erase(list_.begin() + i);
        selected_ = -1;
        emit changed();
    }
    void setAll(std::vector<Measurement> all) {
        list_ = std::move(all);
        selected_ = -1;
        emit changed();
    }
    void select(int i) {
        const int s = i >= 0 && i < int(list_.size()) ? i : -1;
        if (s == selected_)
            return;
        selected_ = s;
        emit changed();
    }

  signals:
    void changed();

  private:
    std::vector<Measurement> list_;
    int selected_ = -1;
};

}  // namespace clearview::app
