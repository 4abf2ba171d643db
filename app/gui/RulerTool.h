// The ruler: while it is on, each click puts one of its two ends on a surface point (LPS mm); a
// third click starts a new ruler. The viewport finds the point; this keeps the ends.
#pragma once

#include <optional>
#include <vector>

#include "core/Math.h"

namespace clearview::app {

class RulerTool {
  public:
    // Turning it on or off forgets the ends.
    void setOn(bool on) {
        on_ = on;
        points_.clear();
    }
    bool on() const { return on_; }
    void clear() { points_.clear(); }
    // Puts the next end at p; the length in mm once both ends are placed.
    std::optional<double> add(const Vec3& p) {
        if (points_.size() == 2)
            points_.clear();
        points_.push_back(p);
        if (points_.size() == 2)
            return length();
        return std::nullopt;
    }
    double length() const {
        return points_.size() == 2 ? clearview::length(points_[1] - points_[0]) : 0.0;
    }
    const std::vector<Vec3>& points() const { return points_; }

  private:
    bool on_ = false;
    std::vector<Vec3> points_;
};

}  // namespace clearview::app
