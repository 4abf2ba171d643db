#include "app/gui/SliceViewsController.h"

#include <QAction>
#include <QBuffer>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QMainWindow>
#include <QMenu>
#include <QStatusBar>

#include "app/common/Measurement.h"
#include "app/gui/MeasurementStore.h"
#include "app/gui/SliceDock.h"
#include "app/gui/SliceView.h"
#include "app/gui/WindowContext.h"
#include "core/AtomicFile.h"
#include "core/Error.h"

namespace clearview::app {

SliceViewsController::SliceViewsController(WindowContext& window) : window_(window) {}

void SliceViewsController::addViewActions(QMenu* view) {
    SliceDock* slices = window_.sliceDock();
    QMenu* layout = view->addMenu("La&yout");
    struct Entry {
        const char* name;
        SliceLayout layout;
        SliceOrientation single;
        int key;  // Ctrl+key
    };
    // The keys of the first six stay as they were before the 3D-alone and 1x3 layouts came.
    const Entry entries[] = {
        {"&3D + Three Slices", SliceLayout::ThreeDAndSlices, SliceOrientation::Axial, Qt::Key_1},
        {"&2x2 Slices (axial, coronal, sagittal, oblique)", SliceLayout::TwoByTwo,
         SliceOrientation::Axial, Qt::Key_2},
        {"Three Slices in a &Row (1x3)", SliceLayout::OneByThree, SliceOrientation::Axial,
         Qt::Key_8},
        {"3D &View Alone", SliceLayout::ThreeDAlone, SliceOrientation::Axial, Qt::Key_7},
        {"One Large &Axial Slice", SliceLayout::Single, SliceOrientation::Axial, Qt::Key_3},
        {"One Large &Coronal Slice", SliceLayout::Single, SliceOrientation::Coronal, Qt::Key_4},
        {"One Large &Sagittal Slice", SliceLayout::Single, SliceOrientation::Sagittal, Qt::Key_5},
        {"One Large &Oblique Slice (across the 3D view)", SliceLayout::Single,
         SliceOrientation::Oblique, Qt::Key_6}};
    for (const Entry& e : entries)
        layout->addAction(e.name, this, [slices, e] { slices->setSliceLayout(e.layout, e.single); })
            ->setShortcut(QKeySequence(Qt::CTRL | e.key));
    QMenu* tools = view->addMenu("Slice &Tools");
    for (QAction* a : slices->toolActions())
        tools->addAction(a);
    view->addAction("Reset Slice &Zoom and Pan", this, [slices] { slices->resetZoomPan(); })
        ->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_0));
    // The slice tool bar's: the oblique view, tilted by its handles, faces the 3D view again.
    if (QAction* follow = slices->findChild<QAction*>("obliqueFollow3D"))
        view->addAction(follow);
}

void SliceViewsController::buildMeasurementDock() {
    QMainWindow* window = window_.window();
    SliceDock* slices = window_.sliceDock();
    auto* dock = new QDockWidget("Measurements", window);
    dock->setObjectName("measurementsDock");
    dock->setWidget(slices->measurementList());
    // Under the segment list: the right-hand column is already as tall as a laptop's screen.
    window->addDockWidget(Qt::LeftDockWidgetArea, dock);  // the segments go above
    measurementDock_ = dock;
    connect(slices, &SliceDock::exportMeasurementsRequested, this, [this] {
        const QString f = QFileDialog::getSaveFileName(window_.window(), "Export measurements",
                                                       "measurements.csv", "CSV (*.csv)");
        if (!f.isEmpty())
            exportMeasurements(f);
    });
}

bool SliceViewsController::exportMeasurements(const QString& path) {
    try {
        const std::shared_ptr<Study> study = window_.study();
        if (!study)
            throw InputError("no study is shown");
        const std::string csv =
            measurementsCsv(window_.sliceDock()->measurements()->list(), study->volume);
        writeOutput(path.toStdString(), window_.protectedInputs(), true,
                    [&](const std::string& tmp) { writeFileAtomic(tmp, csv, true); });
        window_.statusBar()->showMessage("Saved " + path, 5000);
        return true;
    } catch (const std::exception& e) {
        window_.showError("Cannot export the measurements", QString::fromStdString(e.what()));
        return false;
    }
}

bool SliceViewsController::exportSliceView(const QString& path, SliceView* view) {
    try {
        const std::shared_ptr<Study> study = window_.study();
        if (!study)
            throw InputError("no study is shown");
        SliceDock* slices = window_.sliceDock();
        if (!view)
            view = slices->currentView();
        if (!view->isVisible())
            throw InputError("the slice view to export is not shown in this layout");
        const QImage image = view->grab().toImage();
        const ProtectedPaths inputs = window_.protectedInputs();
        // The measurements' figures beside the picture: name.png, name.csv.
        const QFileInfo info(path);
        const QString csvPath = info.path() + "/" + info.completeBaseName() + ".csv";
        const bool withCsv = !slices->measurements()->list().empty();
        if (withCsv)
            checkOutputPath(csvPath.toStdString(), inputs, true);
        // Encoded in memory, written by writeFileAtomic: a failure gives the system's reason.
        QByteArray png;
        QBuffer buffer(&png);
        buffer.open(QIODevice::WriteOnly);
        if (!image.save(&buffer, "PNG"))
            throw Error(path.toStdString() + ": the slice view could not be encoded as PNG");
        writeOutput(path.toStdString(), inputs, true, [&](const std::string& tmp) {
            writeFileAtomic(tmp, std::string_view(png.constData(), std::size_t(png.size())), true);
        });
        if (withCsv) {
            const std::string csv = measurementsCsv(slices->measurements()->list(), study->volume);
            writeOutput(csvPath.toStdString(), inputs, true,
                        [&](const std::string& tmp) { writeFileAtomic(tmp, csv, true); });
        }
        window_.statusBar()->showMessage(
            "Saved " + path + (withCsv ? " and " + csvPath : QString()), 5000);
        return true;
    } catch (const std::exception& e) {
        window_.showError("Cannot export the slice view", QString::fromStdString(e.what()));
        return false;
    }
}

void SliceViewsController::exportSliceViewDialog() {
    const QString f = QFileDialog::getSaveFileName(window_.window(), "Export slice view",
                                                   "slice.png", "PNG (*.png)");
    if (!f.isEmpty())
        exportSliceView(f, nullptr);
}

}  // namespace clearview::app
