#include "app/common/MovingResolution.h"

#include <cmath>

namespace clearview::app {

void MovingResolution::measured(double ms) {
    if (!(ms > 0) || !std::isfinite(ms))
        return;
    const double planned = kPlannedShare * targetMs_;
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
}

}  // namespace clearview::app
