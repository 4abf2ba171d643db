#include "app/gui/WindowContext.h"

#include <QStatusBar>

#include <exception>

#include "core/Error.h"

namespace clearview::app {

bool runExport(WindowContext& window, const QString& failureTitle,
               const std::function<bool()>& work) {
    try {
        return work();
    } catch (const Cancelled&) {
        window.statusBar()->showMessage("Export cancelled: nothing was written", 5000);
        return false;
    } catch (const std::exception& e) {
        window.showError(failureTitle, QString::fromStdString(e.what()));
        return false;
    }
}

}  // namespace clearview::app
