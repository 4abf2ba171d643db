#include "app/common/MovingResolution.h"

#include <cmath>

namespace clearview::app {

double MovingResolution::plannedMs() const {
    if (beyondMs_ < 0)
        return kPlannedShare * targetMs_;
    return std::max(kMeasuredShare * targetMs_ - beyondMs_, kLeastRenderShare * targetMs_);
}

void MovingResolution::measuredBeyondRender(double ms) {
    if (!(ms >= 0) || !std::isfinite(ms))
        return;
    // Half the last, half the new: one late swap (the event loop busy elsewhere) moves it halfway.
    beyondMs_ = beyondMs_ < 0 ? ms : 0.5 * (beyondMs_ + ms);
}

void MovingResolution::settled(double ms) {
    if (movedThisStudy_ || !(ms > 0) || !std::isfinite(ms))
        return;
    scale_ = std::clamp(std::sqrt(plannedMs() / ms), kMinScale, 1.0);
    step_ = 1.0;
}

void MovingResolution::measured(double ms) {
    if (!(ms > 0) || !std::isfinite(ms))
        return;
    movedThisStudy_ = true;
    const double planned = plannedMs();
    if (step_ > 1.0 || (ms > planned && scale_ <= kMinScale)) {
        // At the least scale the step takes up the difference: a march's time goes with its
        // samples. Back to the step of the settled view before the scale grows again.
        step_ = std::clamp(step_ * ms / planned, 1.0, kMaxStepFactor);
        if (step_ > 1.0) {
            scale_ = kMinScale;
            return;
        }
    }
    // Pixels go with scale^2. Down at once (a slow frame is what the user sees), up halfway (one
    // fast frame may be luck).
    const double wanted = scale_ * std::sqrt(planned / ms);
    const double next = wanted < scale_ ? wanted : scale_ + 0.5 * (wanted - scale_);
    scale_ = std::clamp(next, kMinScale, 1.0);
}

void MovingResolution::reset() {
    scale_ = kFirstScale;
    step_ = 1.0;
    movedThisStudy_ = false;  // the copy's time stays: the window is the same
}

}  // namespace clearview::app
