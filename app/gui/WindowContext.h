// What the main window's controllers (ArchiveController, ExportsController, SegmentsController,
// SliceViewsController; MainWindow.h lists them) see of the window: the window itself as the
// parent of their dialogs and docks, its status bar, the study shown and the request it was opened
// with, the 3D view, the Layers panel and the slice views' dock, what no output may replace, where
// errors go, and the loading and replacing of the study shown. MainWindow
// implements it; the window outlives its controllers, so they hold it by reference.
#pragma once

#include <QString>

#include <functional>
#include <memory>
#include <vector>

#include "app/common/OutputPolicy.h"
#include "app/common/Study.h"
#include "core/LabelMap.h"
#include "render/ViewSettings.h"

class QMainWindow;
class QStatusBar;

namespace clearview::app {

class LayersPanel;
class SliceDock;
class Viewport;

class WindowContext {
  public:
    virtual ~WindowContext() = default;

    // The parent of dialogs and docks, and its menu bar.
    virtual QMainWindow* window() const = 0;
    // Messages: saved, sent, cancelled (QStatusBar::showMessage).
    virtual QStatusBar* statusBar() const = 0;
    virtual Viewport* viewport() const = 0;  // the 3D view and its settings
    virtual LayersPanel* layersPanel() const = 0;
    virtual SliceDock* sliceDock() const = 0;  // the slice views, their tools and measurements

    // The study shown; null before the first is loaded. Workers hold it for as long as they read.
    virtual std::shared_ptr<Study> study() const = 0;
    // What the study shown was opened with (its folder or file, labels, table removal, the
    // segments' names and colours).
    virtual const StudyRequest& request() const = 0;
    // What no output of the window may replace: the study's files, the layers' files and the
    // session opened last (app/common/OutputPolicy.h).
    virtual ProtectedPaths protectedInputs() const = 0;

    // A plain-text dialog over the window (app/gui/PlainText.h); the window's lastError() becomes
    // `message`.
    virtual void showError(const QString& title, const QString& message) = 0;
    // The window's lastError() becomes `message`, with no dialog (one was shown already).
    virtual void noteError(const QString& message) = 0;

    // As MainWindow::openStudy and MainWindow::browseFolder.
    virtual void openStudy(const StudyRequest& request) = 0;
    virtual void browseFolder(const QString& folder) = 0;
    // Shows `study`, opened for `request`, in place of the one shown, as a loaded study is shown
    // (MainWindow::studyLoaded), with `view` instead of the defaults.
    virtual void showStudy(std::shared_ptr<Study> study, const StudyRequest& request,
                           const render::ViewSettings& view) = 0;
    // The study shown becomes `study`, an edited copy of it; nothing else changes (the caller
    // gives it to the views).
    virtual void replaceStudy(std::shared_ptr<Study> study) = 0;
    // The segments' names and colours as the user set them: the request keeps them, so that a
    // reload (table removal, gap filling) and a saved session have them.
    virtual void setRequestSegments(const std::vector<Segment>& segments) = 0;
};

// Runs an export to its end: Cancel (`work` throws Cancelled, core/Error.h) says in the status
// bar that nothing was written, a failure gives a dialog with `failureTitle`; false then.
bool runExport(WindowContext& window, const QString& failureTitle,
               const std::function<bool()>& work);

}  // namespace clearview::app
