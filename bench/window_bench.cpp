// Window benchmark (docs/TESTING.md, Benchmarks): the real main window, its 3D view 1400x900,
// driven as a user drives it: mouse events on the viewport from a timer at the mouse's 60 Hz, the
// event loop running between them, so that the window draws whenever it can. For the 512^3 CT
// (bench/BenchVolume.h, opened as a volume file) and the bundled abdomen sample:
//  - a left-drag that orbits the camera for kDragMs: each frame's time on screen (swap to swap),
//    the viewport's own render time, the resolution scale and the ray step it was drawn at, and
//    where the rest of a frame goes (the overlay, the copy to the window, the event loop);
//  - the time from the release to the full-resolution frame on screen;
//  - the first move without a button after the drag, alone (the cursor readout's first probe of
//    the new view is made then), and the hotspot following the mouse for kHotspotMs after it:
//    frame times, and that every frame stayed at full resolution.
// Prints the tables and the verdicts against the targets ("holds" / "MISSED"), writes JSON.
//   clearview-window-bench [OUT.json] [SHARED_DATA]
// Needs a display (scripts/bench-window.sh runs it under xvfb-run without one).
#include <QApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QMouseEvent>
#include <QSurfaceFormat>
#include <QTimer>
#include <QWindow>

#include <stdlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "BenchVolume.h"
#include "app/common/RenderSetup.h"
#include "app/gui/MainWindow.h"
#include "app/gui/Viewport.h"

namespace {

namespace fs = std::filesystem;
using namespace clearview;
using app::Viewport;
using bench::median;
using bench::percentile;
using json = nlohmann::ordered_json;

constexpr QSize kViewSize(1400, 900);  // the 3D view's own size, pixels
constexpr int kMouseMs = 16;           // the mouse's events, ~60 Hz
constexpr int kDragMs = 3000, kHotspotMs = 3000;
constexpr int kDragRadius = 150;         // pixels: 0.4 degrees of orbit a pixel
constexpr double kTargetFrameMs = 66;    // 15 frames a second while dragging
constexpr double kTargetRefineMs = 500;  // the full-resolution frame after the release
constexpr int kWaitMs = 180000;          // only a hang ends a wait

// One frame of the viewport, in ms on the benchmark's clock: when its paint event began, when
// the frame was drawn (frameRendered), when the window had it on screen (frameSwapped).
struct Frame {
    double paintAt = 0, renderedAt = 0, swappedAt = 0;
    double renderMs = 0;  // Viewport::lastFrameMs(): settings, rays, compositing, glFinish
    double scale = 1;     // the share of the view's pixels along each side
    double step = 1;      // the factor on the ray-march step
    bool moving = false;  // drawn as a moving camera's frame
};

// Logs every frame of the viewport (its GL window's paint, an update request or an expose, is seen
// by an event filter before the frame is drawn).
class FrameLog : public QObject {
  public:
    explicit FrameLog(Viewport* view) : view_(view) {
        clock_.start();
        view->surface()->installEventFilter(this);
        connect(view, &Viewport::frameRendered, this, [this] {
            if (painting_) {
                current_.renderedAt = now();
                current_.renderMs = view_->lastFrameMs();
                current_.scale = double(view_->lastRenderSize().width()) /
                                 (view_->width() * view_->devicePixelRatioF());
            }
        });
        connect(view, &app::Viewport::frameSwapped, this, [this] {
            if (!painting_)
                return;
            painting_ = false;
            current_.swappedAt = now();
            frames.push_back(current_);
        });
    }
    double now() const { return double(clock_.nsecsElapsed()) * 1e-6; }
    // The frames whose paint began at or after `ms`.
    std::vector<Frame> since(double ms) const {
        std::vector<Frame> out;
        for (const Frame& f : frames)
            if (f.paintAt >= ms)
                out.push_back(f);
        return out;
    }
    std::vector<Frame> frames;

  protected:
    bool eventFilter(QObject*, QEvent* e) override {
        if (e->type() == QEvent::UpdateRequest || e->type() == QEvent::Expose) {
            painting_ = true;
            current_ = Frame{};
            current_.paintAt = now();
            current_.moving = view_->isMovingCamera();
            current_.step = current_.moving ? view_->movingStepFactor() : 1.0;
        }
        return false;
    }

  private:
    Viewport* view_;
    QElapsedTimer clock_;
    Frame current_;
    bool painting_ = false;
};

// The machine's 1-minute load average (/proc/loadavg): the frame times on a shared 2-core machine
// are read beside it.
std::string loadAverage() {
    std::string first;
    std::ifstream("/proc/loadavg") >> first;
    return first;
}

// Runs the event loop until `done` holds; throws after kWaitMs naming `what`.
void waitFor(const std::function<bool()>& done, const char* what) {
    QElapsedTimer clock;
    clock.start();
    QEventLoop loop;
    QTimer poll;
    QObject::connect(&poll, &QTimer::timeout, [&] {
        if (done() || clock.elapsed() > kWaitMs)
            loop.quit();
    });
    poll.start(5);
    if (!done())
        loop.exec();
    if (!done())
        throw std::runtime_error(std::string("gave up waiting for ") + what);
}

// Runs the event loop until the viewport has drawn nothing for `quietMs`.
void waitQuiet(const FrameLog& log, double quietMs) {
    waitFor(
        [&] {
            const double last = log.frames.empty() ? 0 : log.frames.back().swappedAt;
            return log.now() - last > quietMs;
        },
        "the window to rest");
}

void sendMouse(Viewport* view, QEvent::Type type, QPoint at, Qt::MouseButton button,
               Qt::MouseButtons held) {
    QMouseEvent e(type, QPointF(at), QPointF(view->mapToGlobal(at)), button, held, Qt::NoModifier);
    QApplication::sendEvent(view, &e);
}

// Moves the mouse along path(t), t from 0 to 1 over durationMs, with `held` buttons: at each tick
// of a kMouseMs timer, to where the path is at that moment (a frame that takes longer than a tick
// sees one event, as a window system's mouse compression gives it). `tick` runs after each move.
// Returns how long the viewport took to handle each move (ms).
std::vector<double> moveAlong(Viewport* view, Qt::MouseButtons held,
                              const std::function<QPoint(double)>& path, int durationMs,
                              const std::function<void()>& tick = {}) {
    QElapsedTimer clock;
    clock.start();
    QEventLoop loop;
    QTimer timer;
    timer.setTimerType(Qt::PreciseTimer);
    std::vector<double> handled;
    QObject::connect(&timer, &QTimer::timeout, [&] {
        const double t = std::min(1.0, double(clock.elapsed()) / durationMs);
        QElapsedTimer handler;
        handler.start();
        sendMouse(view, QEvent::MouseMove, path(t), Qt::NoButton, held);
        handled.push_back(double(handler.nsecsElapsed()) * 1e-6);
        if (tick)
            tick();
        if (t >= 1)
            loop.quit();
    });
    timer.start(kMouseMs);
    loop.exec();
    return handled;
}

struct Figures {
    int frames = 0;
    std::vector<double> handlerMs;  // the viewport's handling of each mouse move
    std::vector<double> intervalMs, renderMs, scales, steps;
    // Where a frame's time goes besides its render: the rest of the paint (the overlay), the copy
    // to the window and its swap, the event loop until the next paint (mouse, panels, timers).
    std::vector<double> overlayMs, composeMs, loopMs;
};

// The figures of `frames`; the first frame's interval counts from `startAt` (the first move that
// changed the view).
Figures figuresOf(const std::vector<Frame>& frames, double startAt, std::vector<double> handlerMs) {
    Figures f;
    f.handlerMs = std::move(handlerMs);
    f.frames = int(frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const Frame& a = frames[i];
        f.intervalMs.push_back(a.swappedAt - (i ? frames[i - 1].swappedAt : startAt));
        f.renderMs.push_back(a.renderMs);
        f.scales.push_back(a.scale);
        f.steps.push_back(a.step);
        f.overlayMs.push_back(a.renderedAt - a.paintAt - a.renderMs);
        f.composeMs.push_back(a.swappedAt - a.renderedAt);
        if (i + 1 < frames.size())
            f.loopMs.push_back(frames[i + 1].paintAt - a.swappedAt);
    }
    return f;
}

json toJson(const Figures& f) {
    return {{"moves", f.handlerMs.size()},
            {"mouse_handler_p50_ms", percentile(f.handlerMs, 50)},
            {"mouse_handler_max_ms", percentile(f.handlerMs, 100)},
            {"frames", f.frames},
            {"first_interval_ms", f.intervalMs.empty() ? 0.0 : f.intervalMs.front()},
            {"interval_p50_ms", percentile(f.intervalMs, 50)},
            {"interval_p95_ms", percentile(f.intervalMs, 95)},
            {"render_p50_ms", percentile(f.renderMs, 50)},
            {"render_p95_ms", percentile(f.renderMs, 95)},
            {"scale_min", percentile(f.scales, 0)},
            {"scale_median", median(f.scales)},
            {"scale_max", percentile(f.scales, 100)},
            {"step_max", percentile(f.steps, 100)},
            {"overlay_median_ms", median(f.overlayMs)},
            {"compose_median_ms", median(f.composeMs)},
            {"event_loop_median_ms", median(f.loopMs)}};
}

// Resizes the window until its 3D view is kViewSize (the docks take a share of each change, and a
// study's panels may change their widths); what the view got is printed with its figures.
void fitView(app::MainWindow& window, const FrameLog& log) {
    for (int i = 0; i < 10 && window.viewport()->size() != kViewSize; ++i) {
        window.resize(window.size() + kViewSize - window.viewport()->size());
        waitQuiet(log, 200);
    }
}

struct Run {
    std::string volume;
    std::array<int, 3> dims{};
    QSize window, view;
    Figures drag, hotspot;
    double refineMs = 0;
    double firstHoverMs = 0;  // the first move without a button after the drag, handled
};

// Opens `request` in the window and waits for its first full frame, its segments and the frames
// that follow it (the distance scale measured on it), then drags and moves the hotspot.
Run measure(app::MainWindow& window, FrameLog& log, const std::string& name,
            const app::StudyRequest& request) {
    Viewport* view = window.viewport();
    bool loaded = false;
    QString failed;
    const auto c1 =
        QObject::connect(&window, &app::MainWindow::studyLoaded, [&] { loaded = true; });
    const auto c2 = QObject::connect(&window, &app::MainWindow::loadFailed,
                                     [&](const QString& m) { failed = m; });
    window.openStudy(request);
    waitFor([&] { return loaded || !failed.isEmpty(); }, "the study to load");
    QObject::disconnect(c1);
    QObject::disconnect(c2);
    if (!failed.isEmpty())
        throw std::runtime_error(name + ": " + failed.toStdString());
    waitFor([&] { return view->hasRenderedVolume() && !view->isPreparingSegments(); },
            "the study's full frame");
    fitView(window, log);
    waitQuiet(log, 500);
    if (!view->graphicsError().isEmpty())
        throw std::runtime_error(name + ": " + view->graphicsError().toStdString());

    Run run;
    run.volume = name;
    run.dims = window.study()->volume.grid.dims;
    run.window = window.size();
    run.view = view->size();
    const QPoint centre(view->width() / 2, view->height() / 2);
    // The mouse comes to the view's centre (the hotspot follows it there), then drags a circle
    // through that point for 0.9 of a turn (azimuth and elevation both swing; the release lies
    // away from the press, so it is no click).
    sendMouse(view, QEvent::MouseMove, centre, Qt::NoButton, Qt::NoButton);
    waitQuiet(log, 300);
    sendMouse(view, QEvent::MouseButtonPress, centre, Qt::LeftButton, Qt::LeftButton);
    const auto circle = [&](double t) {
        const double a = 0.9 * 2 * std::numbers::pi * t;
        return centre + QPoint(int(std::lround(kDragRadius * (1 - std::cos(a)))),
                               int(std::lround(kDragRadius * std::sin(a))));
    };
    double startAt = -1;
    std::vector<double> moves = moveAlong(view, Qt::LeftButton, circle, kDragMs, [&] {
        if (startAt < 0 && view->isMovingCamera())
            startAt = log.now();
    });
    if (startAt < 0)
        throw std::runtime_error(name + ": the drag did not move the camera");
    const double releasedAt = log.now();
    sendMouse(view, QEvent::MouseButtonRelease, circle(1), Qt::LeftButton, Qt::NoButton);
    std::vector<Frame> drag;
    for (const Frame& f : log.since(startAt))
        if (f.moving && f.paintAt < releasedAt)
            drag.push_back(f);
    run.drag = figuresOf(drag, startAt, std::move(moves));

    const auto full = [&](const Frame& f) { return !f.moving && f.scale == 1.0; };
    waitFor(
        [&] {
            const std::vector<Frame> after = log.since(releasedAt);
            return std::any_of(after.begin(), after.end(), full);
        },
        "the full-resolution frame");
    for (const Frame& f : log.since(releasedAt))
        if (full(f)) {
            run.refineMs = f.swappedAt - releasedAt;
            break;
        }
    waitQuiet(log, 500);

    // The hotspot follows the mouse around a circle about the centre. The first move after a
    // camera move is timed alone: the cursor readout's first probe of a new view (the proximity
    // of its surfaces) is made then.
    const auto around = [&](double t) {
        const double a = 2 * std::numbers::pi * t;
        return centre + QPoint(int(std::lround(kDragRadius * std::cos(a))),
                               int(std::lround(kDragRadius * std::sin(a))));
    };
    QElapsedTimer hover;
    hover.start();
    sendMouse(view, QEvent::MouseMove, around(0), Qt::NoButton, Qt::NoButton);
    run.firstHoverMs = double(hover.nsecsElapsed()) * 1e-6;
    waitQuiet(log, 300);
    const double hotspotAt = log.now();
    std::vector<double> hotspotMoves = moveAlong(view, Qt::NoButton, around, kHotspotMs);
    const std::vector<Frame> hotspot = log.since(hotspotAt);
    run.hotspot = figuresOf(hotspot, hotspotAt, std::move(hotspotMoves));
    waitQuiet(log, 300);
    return run;
}

void printRuns(const std::vector<Run>& runs) {
    std::printf(
        "\ncamera drag for %d ms (the first after the study opened); ms: first: from the "
        "first move to its frame on screen; frame: swap to swap; render: the viewport's own "
        "(Viewport::lastFrameMs)\n",
        kDragMs);
    std::printf("%-8s %-11s %-9s %-9s %5s %6s %6s %15s %15s %16s %5s %7s\n", "volume", "dims",
                "window", "view", "moves", "frames", "first", "frame p50/p95", "render p50/p95",
                "scale min/med/max", "step", "refine");
    for (const Run& r : runs) {
        const Figures& d = r.drag;
        std::printf(
            "%-8s %3dx%3dx%-3d %4dx%-4d %4dx%-4d %5zu %6d %6.0f %6.1f /%6.1f %6.1f /%6.1f "
            "%5.2f/%4.2f/%4.2f %5.2f %5.2f s\n",
            r.volume.c_str(), r.dims[0], r.dims[1], r.dims[2], r.window.width(), r.window.height(),
            r.view.width(), r.view.height(), d.handlerMs.size(), d.frames,
            d.intervalMs.empty() ? 0.0 : d.intervalMs.front(), percentile(d.intervalMs, 50),
            percentile(d.intervalMs, 95), percentile(d.renderMs, 50), percentile(d.renderMs, 95),
            percentile(d.scales, 0), median(d.scales), percentile(d.scales, 100),
            percentile(d.steps, 100), r.refineMs / 1000);
    }
    std::printf("a drag frame besides its render, medians (ms):\n");
    for (const Run& r : runs)
        std::printf(
            "  %-8s rest of the paint (overlay) %.1f, copy to the window and swap %.1f, event "
            "loop until the next paint %.1f (a move's handling %.1f)\n",
            r.volume.c_str(), median(r.drag.overlayMs), median(r.drag.composeMs),
            median(r.drag.loopMs), median(r.drag.handlerMs));
    std::printf(
        "\nhotspot following the mouse for %d ms, after a first move alone (ms: its "
        "handling, the cursor readout's first probe of the new view)\n",
        kHotspotMs);
    std::printf("%-8s %7s %5s %6s %15s %15s %9s %17s\n", "volume", "first", "moves", "frames",
                "frame p50/p95", "render p50/p95", "scale min", "move handling p50/max");
    for (const Run& r : runs) {
        const Figures& h = r.hotspot;
        std::printf("%-8s %7.0f %5zu %6d %6.1f /%6.1f %6.1f /%6.1f %9.2f %8.1f /%7.1f\n",
                    r.volume.c_str(), r.firstHoverMs, h.handlerMs.size(), h.frames,
                    percentile(h.intervalMs, 50), percentile(h.intervalMs, 95),
                    percentile(h.renderMs, 50), percentile(h.renderMs, 95), percentile(h.scales, 0),
                    percentile(h.handlerMs, 50), percentile(h.handlerMs, 100));
    }
}

void printVerdicts(const std::vector<Run>& runs) {
    const auto verdict = [](bool ok) { return ok ? "holds" : "MISSED"; };
    std::printf("\n");
    for (const Run& r : runs) {
        const std::string where = r.volume + " at " + std::to_string(r.view.width()) + "x" +
                                  std::to_string(r.view.height());
        if (r.volume == "512^3") {
            const double p95 = percentile(r.drag.intervalMs, 95);
            std::printf("window drag p95 frame time on %s: %.1f ms (target <= %.0f): %s\n",
                        where.c_str(), p95, kTargetFrameMs,
                        verdict(r.drag.frames > 0 && p95 <= kTargetFrameMs));
            std::printf("full-resolution frame after release on %s: %.2f s (target <= %.1f): %s\n",
                        where.c_str(), r.refineMs / 1000, kTargetRefineMs / 1000,
                        verdict(r.refineMs <= kTargetRefineMs));
        }
        const double least = percentile(r.hotspot.scales, 0);
        std::printf(
            "hotspot moves on %s at full resolution: %d frames, least scale %.2f "
            "(target 1.00): %s\n",
            where.c_str(), r.hotspot.frames, least, verdict(r.hotspot.frames > 0 && least == 1.0));
    }
}

}  // namespace

int main(int argc, char** argv) {
    const fs::path out = argc > 1 ? argv[1] : "bench-window.json";
    const std::string data = argc > 2 ? argv[2] : CLEARVIEW_SHARED_DATA;
    // The window's config (its recent studies) is a folder of this run's own, as in the GUI tests.
    char config[] = "/tmp/cv-window-bench-XXXXXX";
    if (!mkdtemp(config)) {
        std::perror("clearview-window-bench: mkdtemp");
        return 1;
    }
    setenv("XDG_CONFIG_HOME", config, 1);
    const fs::path cube = fs::absolute(out).parent_path() / "bench-window-512cube.nrrd";
    int status = 0;
    try {
        bench::writeNrrd(bench::makeCube512(data), cube.string());

        QSurfaceFormat format;  // as the window's own main() asks
        format.setVersion(4, 5);
        format.setProfile(QSurfaceFormat::CoreProfile);
        format.setDepthBufferSize(0);
        format.setSamples(0);
        QSurfaceFormat::setDefaultFormat(format);
        app::setUpRender();
        QApplication application(argc, argv);
        app::MainWindow window;
        FrameLog log(window.viewport());
        window.resize(2150, 1500);
        window.show();
        waitFor([&] { return window.windowHandle() && window.windowHandle()->isExposed(); },
                "the window to show");
        fitView(window, log);
        std::printf("the window's OpenGL: %s\n",
                    window.viewport()->graphicsName().toStdString().c_str());
        const std::string loadAtStart = loadAverage();
        std::printf("machine load (1-minute average) at the start: %s\n", loadAtStart.c_str());
        app::StudyRequest cubeRequest;
        cubeRequest.volumeFile = cube.string();
        app::StudyRequest abdomen;
        abdomen.sample = "abdomen";
        std::vector<Run> runs;
        runs.push_back(measure(window, log, "512^3", cubeRequest));
        fs::remove(cube);
        runs.push_back(measure(window, log, "abdomen", abdomen));

        std::printf("machine load at the end: %s\n", loadAverage().c_str());
        printRuns(runs);
        printVerdicts(runs);
        json report = json::array();
        for (const Run& r : runs)
            report.push_back({{"volume", r.volume},
                              {"dims", r.dims},
                              {"window", {r.window.width(), r.window.height()}},
                              {"viewport", {r.view.width(), r.view.height()}},
                              {"drag", toJson(r.drag)},
                              {"refine_ms", r.refineMs},
                              {"first_hover_ms", r.firstHoverMs},
                              {"hotspot", toJson(r.hotspot)}});
        std::ofstream(out) << json{
            {"load_average_start", loadAtStart},
            {"load_average_end", loadAverage()},
            {"drag_ms", kDragMs},
            {"hotspot_ms", kHotspotMs},
            {"mouse_interval_ms", kMouseMs},
            {"runs", report}}.dump(2);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "clearview-window-bench: %s\n", e.what());
        status = 1;
    }
    std::error_code ignored;
    fs::remove(cube, ignored);
    fs::remove_all(config, ignored);
    return status;
}
