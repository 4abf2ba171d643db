// The slice views' menus and exports: View > Layout and View > Slice Tools, zoom reset, and
// File > Export Slice View (the view as PNG with its measurements drawn, their CSV beside it) and
// the measurements' CSV alone.
#include <QAction>
#include <QBuffer>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenu>
#include <QStatusBar>

#include "app/common/Measurement.h"
#include "app/gui/MainWindow.h"
#include "app/gui/MeasurementStore.h"
#include "app/gui/SliceDock.h"
#include "app/gui/SliceView.h"
#include "app/gui/StatusField.h"
#include "core/AtomicFile.h"
#include "core/Error.h"

namespace clearview::app {

void MainWindow::buildSliceMenu(QMenu* view) {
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
        layout->addAction(e.name, this, [this, e] { slices_->setSliceLayout(e.layout, e.single); })
            ->setShortcut(QKeySequence(Qt::CTRL | e.key));
    QMenu* tools = view->addMenu("Slice &Tools");
    for (QAction* a : slices_->toolActions())
        tools->addAction(a);
    view->addAction("Reset Slice &Zoom and Pan", this, [this] { slices_->resetZoomPan(); })
        ->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_0));
    // The slice tool bar's: the oblique view, tilted by its handles, faces the 3D view again.
    if (QAction* follow = slices_->findChild<QAction*>("obliqueFollow3D"))
        view->addAction(follow);
}

void MainWindow::buildMeasurementDock() {
    auto* dock = new QDockWidget("Measurements", this);
    dock->setObjectName("measurementsDock");
    dock->setWidget(slices_->measurementList());
    // Under the segment list: the right-hand column is already as tall as a laptop's screen.
    addDockWidget(Qt::LeftDockWidgetArea, dock);  // buildSegmentDock puts the segments above
    connect(slices_, &SliceDock::exportMeasurementsRequested, this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, "Export measurements",
                                                       "measurements.csv", "CSV (*.csv)");
        if (!f.isEmpty())
            exportMeasurements(f);
    });
    connect(slices_, &SliceDock::cursorText, cursorLabel_, &StatusField::setFullText);
}

bool MainWindow::exportMeasurements(const QString& path) {
    try {
        if (!study_)
            throw InputError("no study is shown");
        const std::string csv = measurementsCsv(slices_->measurements()->list(), study_->volume);
        writeOutput(path.toStdString(), protectedInputs(), true,
                    [&](const std::string& tmp) { writeFileAtomic(tmp, csv, true); });
        statusBar()->showMessage("Saved " + path, 5000);
        return true;
    } catch (const std::exception& e) {
        showError("Cannot export the measurements", QString::fromStdString(e.what()));
        return false;
    }
}

bool MainWindow::exportSliceView(const QString& path, SliceView* view) {
    try {
        if (!study_)
            throw InputError("no study is shown");
        if (!view)
            view = slices_->currentView();
        if (!view->isVisible())
            throw InputError("the slice view to export is not shown in this layout");
        const QImage image = view->grab().toImage();
        const ProtectedPaths inputs = protectedInputs();
        // The measurements' figures beside the picture: name.png, name.csv.
        const QFileInfo info(path);
        const QString csvPath = info.path() + "/" + info.completeBaseName() + ".csv";
        const bool withCsv = !slices_->measurements()->list().empty();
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
            const std::string csv =
                measurementsCsv(slices_->measurements()->list(), study_->volume);
            writeOutput(csvPath.toStdString(), inputs, true,
                        [&](const std::string& tmp) { writeFileAtomic(tmp, csv, true); });
        }
        statusBar()->showMessage("Saved " + path + (withCsv ? " and " + csvPath : QString()), 5000);
        return true;
    } catch (const std::exception& e) {
        showError("Cannot export the slice view", QString::fromStdString(e.what()));
        return false;
    }
}

void MainWindow::exportSliceViewDialog() {
    const QString f =
        QFileDialog::getSaveFileName(this, "Export slice view", "slice.png", "PNG (*.png)");
    if (!f.isEmpty())
        exportSliceView(f);
}

}  // namespace clearview::app
