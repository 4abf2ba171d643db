// The window's choice of resolution and step while the camera moves
// (app/common/MovingResolution.h), against frames whose time follows their pixels the way a
// ray-cast frame's does.
#include <gtest/gtest.h>

#include <cmath>

#include "app/common/MovingResolution.h"

namespace clearview::app {
namespace {

// A frame's time at `scale` and `step`: a fixed part (the copy to the window, the overlay) and
// rays, as many as the pixels (scale^2), each as costly as its samples (1 / step).
struct FrameCost {
    double fixedMs, fullMs;  // fullMs: the rays of the whole window at step 1
    double operator()(const MovingResolution& m) const {
        return fixedMs + fullMs * m.scale() * m.scale() / m.stepFactor();
    }
};

// Frames of one move until the choice settles, the last frame's time returned.
double drag(MovingResolution& m, const FrameCost& cost, int frames = 30) {
    double ms = 0;
    for (int i = 0; i < frames; ++i) {
        ms = cost(m);
        m.measured(ms);
    }
    return cost(m);
}

TEST(MovingResolution, StartsAtHalfResolutionAndFifteenFramesPerSecond) {
    const MovingResolution m;
    EXPECT_EQ(m.scale(), MovingResolution::kFirstScale);
    EXPECT_EQ(m.stepFactor(), 1.0);
    EXPECT_NEAR(m.targetMs(), 1000.0 / 15, 1e-9);
}

TEST(MovingResolution, ASlowFrameShrinksTheNextAtOnce) {
    MovingResolution m;  // 15 fps: planned 0.8 * 66.7 = 53.3 ms
    const double planned = MovingResolution::kPlannedShare * m.targetMs();
    m.measured(4 * planned);  // four times too slow: a quarter of the pixels, half of each side
    EXPECT_NEAR(m.scale(), 0.25, 1e-12);
    EXPECT_EQ(m.stepFactor(), 1.0);
}

TEST(MovingResolution, AFastFrameGrowsTheNextHalfway) {
    MovingResolution m;
    const double planned = MovingResolution::kPlannedShare * m.targetMs();
    m.measured(planned / 4);  // room for twice the side: 0.5 -> 1.0 wanted, 0.75 taken
    EXPECT_NEAR(m.scale(), 0.75, 1e-12);
    m.measured(planned / 100);  // never beyond full resolution
    EXPECT_EQ(m.scale(), 1.0);
}

TEST(MovingResolution, HoldsTheTargetOnALargeVolume) {
    // A 512^3 CT at 1400x900 whose full frame takes 420 ms: about a third of each side holds it.
    MovingResolution m;
    const FrameCost cost{5, 420};
    const double ms = drag(m, cost);
    EXPECT_LE(ms, m.targetMs());
    EXPECT_GE(ms, 0.6 * m.targetMs()) << "no more resolution given away than the margin";
    EXPECT_GT(m.scale(), 0.25);
    EXPECT_LT(m.scale(), 0.4);
    EXPECT_EQ(m.stepFactor(), 1.0);
}

TEST(MovingResolution, ACheapVolumeMovesAtFullResolution) {
    MovingResolution m;
    EXPECT_LE(drag(m, {2, 20}), m.targetMs());
    EXPECT_EQ(m.scale(), 1.0);
    EXPECT_EQ(m.stepFactor(), 1.0);
}

TEST(MovingResolution, ALowerTargetGivesMoreResolution) {
    MovingResolution fast, slow;
    fast.setTargetFps(30);
    slow.setTargetFps(5);
    EXPECT_NEAR(slow.targetMs(), 200, 1e-9);
    const FrameCost cost{5, 420};
    EXPECT_LE(drag(fast, cost), fast.targetMs());
    EXPECT_LE(drag(slow, cost), slow.targetMs());
    EXPECT_LT(fast.scale(), slow.scale());
}

TEST(MovingResolution, OnlyAtTheLeastScaleDoesTheStepGrowAndItReturnsFirst) {
    MovingResolution m;
    // So costly that a tenth of each side still misses the target: the step grows, to its bound.
    const FrameCost heavy{5, 10000};
    drag(m, heavy);
    EXPECT_EQ(m.scale(), MovingResolution::kMinScale);
    EXPECT_GT(m.stepFactor(), 1.0);
    EXPECT_LE(m.stepFactor(), MovingResolution::kMaxStepFactor);
    // A cheaper view (zoomed out): the step goes back to 1 with the first fast frame, the
    // pixels come after.
    const FrameCost light{2, 400};
    m.measured(light(m));
    EXPECT_EQ(m.stepFactor(), 1.0);
    EXPECT_LE(drag(m, light), m.targetMs());
    EXPECT_GT(m.scale(), MovingResolution::kMinScale);
    EXPECT_EQ(m.stepFactor(), 1.0);
}

TEST(MovingResolution, UnmeasuredFramesChangeNothingAndANewStudyStartsAgain) {
    MovingResolution m;
    m.measured(1000);
    const double s = m.scale();
    m.measured(0);
    m.measured(-5);
    m.measured(std::nan(""));
    m.measured(INFINITY);
    EXPECT_EQ(m.scale(), s);
    m.reset();
    EXPECT_EQ(m.scale(), MovingResolution::kFirstScale);
    EXPECT_EQ(m.stepFactor(), 1.0);
}

TEST(MovingResolution, TheWindowsCopyComesOutOfTheRendersTime) {
    // A window's copy and swap of 25 ms whatever the scale (a 2110x1460 QOpenGLWidget's): the
    // render is planned for 0.75 x 66.7 - 25 = 25 ms, so that the frame on screen holds 15 fps.
    MovingResolution m;
    const double copyMs = 25;
    m.measuredBeyondRender(copyMs);
    EXPECT_NEAR(m.plannedMs(), MovingResolution::kMeasuredShare * m.targetMs() - copyMs, 1e-9);
    const FrameCost render{0, 1280};  // a 512^3 CT's full frame at 1400x900 on llvmpipe
    const double ms = drag(m, render);
    EXPECT_LE(ms + copyMs, m.targetMs());
    EXPECT_GE(ms + copyMs, 0.7 * m.targetMs()) << "no more resolution given away than the margin";
    // Unmeasured, the same render would be planned for 0.8 of the target: 53 + 25 ms on screen.
    MovingResolution unaware;
    EXPECT_GT(drag(unaware, render) + copyMs, unaware.targetMs());
    // A slow copy leaves the render its least share; one late swap moves the estimate halfway.
    m.measuredBeyondRender(200);
    EXPECT_NEAR(m.plannedMs(), MovingResolution::kLeastRenderShare * m.targetMs(), 1e-9);
    m.measuredBeyondRender(-1);
    m.measuredBeyondRender(std::nan(""));
    EXPECT_NEAR(m.plannedMs(), MovingResolution::kLeastRenderShare * m.targetMs(), 1e-9);
}

TEST(MovingResolution, TheFirstMoveOfAStudyIsPlannedFromItsSettledFrame) {
    MovingResolution m;
    const FrameCost render{0, 1280};
    m.settled(render(m) * 4);  // measured at scale 0.5: the full frame is four times as costly
    m.settled(1280);           // the full frame itself
    EXPECT_NEAR(m.scale(), std::sqrt(m.plannedMs() / 1280), 1e-12);
    EXPECT_LE(render(m), m.plannedMs() * 1.0001) << "the first moving frame holds the target";
    // Once a move was measured, settled frames leave the scale to the moves.
    m.measured(render(m) * 2);
    const double s = m.scale();
    m.settled(100000);
    EXPECT_EQ(m.scale(), s);
    // A new study plans its first move from its own settled frame again; a cheap one moves at
    // full resolution.
    m.reset();
    m.settled(10);
    EXPECT_EQ(m.scale(), 1.0);
    m.settled(0);
    m.settled(std::nan(""));
    EXPECT_EQ(m.scale(), 1.0);
}

}  // namespace
}  // namespace clearview::app
