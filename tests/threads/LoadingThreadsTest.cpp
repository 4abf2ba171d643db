// Loading and segment preparation from several threads at once, as the window does them (a load on
// a worker while the UI thread keeps the previous study; Cancel from the UI thread). Run under
// ThreadSanitizer by scripts/tsan.sh; in the normal build they check the outcomes.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "app/common/Study.h"
#include "core/Error.h"
#include "segmentation/LabelOps.h"
#include "segmentation/SmoothedIndicator.h"
#include "support/ImageCompare.h"

namespace clearview {
namespace {

app::StudyRequest head() {
    return app::StudyRequest{};
}
app::StudyRequest abdomen() {
    return app::StudyRequest{"", "", "", "", "", "abdomen"};
}

TEST(LoadingThreads, TwoStudiesAtOnceLoadAsTheyDoAlone) {
    const app::Study headAlone = app::loadStudy(head()), abdomenAlone = app::loadStudy(abdomen());
    app::Study a, b;
    std::thread ta([&] { a = app::loadStudy(head()); });
    std::thread tb([&] { b = app::loadStudy(abdomen()); });
    ta.join();
    tb.join();
    EXPECT_EQ(a.volume.voxels, headAlone.volume.voxels);
    EXPECT_EQ(b.volume.voxels, abdomenAlone.volume.voxels);
    ASSERT_TRUE(b.labels);
    EXPECT_EQ(b.labels->labels, abdomenAlone.labels->labels);
}

TEST(LoadingThreads, CancelFromAnotherThread) {
    REQUIRE_SHARED_DATA();
    // The GE series (tilt and gaps, resampled) on a worker; the "UI" thread asks it to stop as soon
    // as it has started. It must end with Cancelled, and a later load must work.
    app::StudyRequest ge;
    ge.dicomFolder = test::sharedData("ct/ge-head-tilt-gaps");
    std::atomic<bool> stop{false}, started{false}, cancelled{false};
    std::thread worker([&] {
        try {
            (void)app::loadStudy(ge, [&](double) {
                started = true;
                return !stop.load();
            });
        } catch (const Cancelled&) {
            cancelled = true;
        }
    });
    while (!started)
        std::this_thread::yield();
    stop = true;
    worker.join();
    EXPECT_TRUE(cancelled);
    EXPECT_NO_THROW((void)app::loadStudy(ge));
}

TEST(LoadingThreads, SegmentsPreparedInParallelFromOneMap) {
    const app::Study s = app::loadStudy(abdomen());
    ASSERT_TRUE(s.labels);
    ASSERT_GE(s.labels->segments.size(), 4u);
    std::vector<Volume> parallel(4);
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < 4; ++i)
        threads.emplace_back([&, i] {
            parallel[i] = seg::smoothedIndicator(*s.labels, {s.labels->segments[i].value});
        });
    for (auto& t : threads)
        t.join();
    for (std::size_t i = 0; i < 4; ++i)
        EXPECT_EQ(parallel[i].voxels,
                  seg::smoothedIndicator(*s.labels, {s.labels->segments[i].value}).voxels)
            << i;
}

}  // namespace
}  // namespace clearview
