// Sessions (a study and its view in one file, opened and saved, with the segments made in the
// window beside it), presets (a view's layers and settings applied to the study shown), and what
// no output of the window may replace (the run's inputs and the session opened last).
#include <QStatusBar>

#include "app/common/MadeSegments.h"
#include "app/common/OutputPolicy.h"
#include "app/common/Presets.h"
#include "app/common/Session.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/MainWindow.h"
#include "app/gui/SegmentList.h"
#include "app/gui/SliceDock.h"
#include "app/gui/Viewport.h"

namespace clearview::app {

ProtectedPaths MainWindow::protectedInputs() const {
    return protectedInputs(viewport_->settings());
}

ProtectedPaths MainWindow::protectedInputs(const render::ViewSettings& view) const {
    std::vector<ProtectedPath> more;
    if (!openedSession_.empty())
        more.push_back({openedSession_, "the session file"});
    return runInputs(current_, study_.get(), view, more);
}

void MainWindow::openSession(const QString& path) {
    try {
        const Session s = readSession(path.toStdString());
        openedSession_ = path.toStdString();  // never written over by an export of this view
        pendingView_ = s.view;
        slices_->setWindowLevel(s.sliceWindow, s.sliceLevel);
        viewport_->setTargetFps(s.targetFps);
        slices_->setPendingState(s.sliceViews);  // its measurements belong to its study
        openStudy(s.study);
    } catch (const std::exception& e) {
        showError("Cannot open the session", QString::fromStdString(e.what()));
        emit loadFailed(lastError_);
    }
}

bool MainWindow::saveSession(const QString& path) {
    Session s;
    s.study = current_;
    s.view = viewport_->settings();
    s.width = int(viewport_->width() * viewport_->devicePixelRatioF());
    s.height = int(viewport_->height() * viewport_->devicePixelRatioF());
    s.sliceWindow = slices_->window();
    s.sliceLevel = slices_->level();
    s.sliceViews = slices_->state();
    s.targetFps = viewport_->targetFps();
    if (study_ && study_->labels)
        s.study.segments =
            layers_->segmentList()->segments();  // as the user named and coloured them
    try {
        // The file dialog has already asked before replacing a file. Segments made here go into
        // a .seg.nrrd beside the session (never over an input), which the session names instead
        // of the recipes that made some of them (the file holds those too); both files appear
        // together or neither.
        OutputFiles out(true, protectedInputs(s.view));
        std::string made;
        if (study_ && !study_->made.empty()) {
            made = madeSegmentsFileFor(path.toStdString());
            s.study.madeSegmentsFile = made;
            s.study.segmentRecipes.clear();
            out.stage(made, "the session's made segments");
            out.write(made, [&](const std::string& tmp) { writeMadeSegments(tmp, *study_); });
        }
        out.stage(path.toStdString(), "the session");
        out.write(path.toStdString(), [&](const std::string& tmp) { writeSession(tmp, s, true); });
        out.commit();
        statusBar()->showMessage("Saved " + path, 5000);
        return true;
    } catch (const std::exception& e) {
        showError("Cannot save the session", QString::fromStdString(e.what()));
        return false;
    }
}

bool MainWindow::applyPreset(const QString& idOrPath) {
    if (!study_)
        return false;
    try {
        const render::ViewSettings s =
            clearview::app::applyPreset(idOrPath.toStdString(), *study_, viewport_->settings());
        viewport_->setSettings(s);
        layers_->setLayers(s.layers);
        return true;
    } catch (const std::exception& e) {
        showError("Cannot apply the preset", QString::fromStdString(e.what()));
        return false;
    }
}

}  // namespace clearview::app
