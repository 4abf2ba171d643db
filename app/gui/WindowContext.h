// What the main window's controllers (ArchiveController and the others MainWindow.h lists) see of
// the window: the window itself as the parent of their dialogs and docks, its status bar, where
// errors go, and the loading of a study. MainWindow implements it; the window outlives its
// controllers, so they hold it by reference.
#pragma once

#include <QString>

#include "app/common/Study.h"

class QMainWindow;
class QStatusBar;

namespace clearview::app {

class WindowContext {
  public:
    virtual ~WindowContext() = default;

    // The parent of dialogs and docks, and its menu bar.
    virtual QMainWindow* window() const = 0;
    // Messages: saved, sent, cancelled (QStatusBar::showMessage).
    virtual QStatusBar* statusBar() const = 0;

    // A plain-text dialog over the window (app/gui/PlainText.h); the window's lastError() becomes
    // `message`.
    virtual void showError(const QString& title, const QString& message) = 0;
    // The window's lastError() becomes `message`, with no dialog (one was shown already).
    virtual void noteError(const QString& message) = 0;

    // As MainWindow::openStudy and MainWindow::browseFolder.
    virtual void openStudy(const StudyRequest& request) = 0;
    virtual void browseFolder(const QString& folder) = 0;
};

}  // namespace clearview::app
