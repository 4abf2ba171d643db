// What the window's frames are rendered at while the camera moves, to hold a frame rate (the
// session's "target_fps", app/common/SettingsSchema.h): chosen from the measured time of the
// frames before (app/gui/Viewport.cpp measures them).
#pragma once

#include <algorithm>

namespace clearview::app {

// The share of the window's pixels along each side, and a factor on the ray-march step. A frame's
// cost grows with its pixels: from each measured frame the next one's scale is chosen for the
// target's time (with a margin), from kMinScale to 1; only at kMinScale and still too slow does
// the step grow, to at most kMaxStepFactor. A hotspot move, which composites only, and the settled
// frame after a move are always at full resolution and step.
class MovingResolution {
  public:
    static constexpr double kFirstScale = 0.5;  // before any frame of the study was measured
    static constexpr double kMinScale = 0.1, kMaxStepFactor = 2.0;
    // The share of the target's time a frame's render is planned for: room for what a frame costs
    // besides (the copy to the window and its swap, the overlay, the event loop) until that is
    // measured (measuredBeyondRender). Once it is, the render gets kMeasuredShare of the target
    // less that time, never under kLeastRenderShare of it: the frames of a turning volume take
    // up to a sixth longer than the one they were planned from (its rays grow and shrink with the
    // view: the window benchmark's render p95 is 1.17 of its p50), and the slow ones must hold
    // the rate too.
    static constexpr double kPlannedShare = 0.8;
    static constexpr double kMeasuredShare = 0.75, kLeastRenderShare = 0.2;

    void setTargetFps(double fps) { targetMs_ = 1000.0 / std::max(fps, 0.1); }
    double targetMs() const { return targetMs_; }
    double scale() const { return scale_; }
    double stepFactor() const { return step_; }
    // The time a frame's render is planned for (ms).
    double plannedMs() const;
    // A frame of the moving camera took `ms` to render at scale() and stepFactor(): choose the
    // next.
    void measured(double ms);
    // A moving frame took `ms` from its render's end until it was on screen: the window's copy
    // and swap, which the scale does not change (the whole window is composed).
    void measuredBeyondRender(double ms);
    // A settled frame (full resolution and step) that cast every ray took `ms`: until a moving
    // frame of this study is measured, the first move's scale is planned from it, so that its
    // first frames are not a guess (pixels go with scale^2).
    void settled(double ms);
    // A new study: its cost is not known yet. (A move starts from the scale the last one ended
    // with: the same view of the same volume costs the same.)
    void reset();

  private:
    double targetMs_ = 1000.0 / 15;
    double scale_ = kFirstScale, step_ = 1.0;
    double beyondMs_ = -1;  // measuredBeyondRender, smoothed; < 0 before the first
    bool movedThisStudy_ = false;
};

}  // namespace clearview::app
