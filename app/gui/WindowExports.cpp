// What the window writes besides sessions: the view as PNG (any size, tile by tile with a progress
// bar and Cancel, annotations burnt in if asked) and as a DICOM Secondary Capture, a segment's
// surface as STL (on a worker thread); and what none of them may replace (the run's inputs).
#include <QCheckBox>
#include <QCoreApplication>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QProgressDialog>
#include <QSpinBox>
#include <QStatusBar>

#include <algorithm>

#include "app/common/Export.h"
#include "app/common/PngFile.h"
#include "app/common/SegmentSurface.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/MainWindow.h"
#include "app/gui/SettingWidgets.h"
#include "app/gui/Viewport.h"
#include "io/data/Error.h"
#include "render/Camera.h"

namespace cv::app {

namespace {
const char* const kNoSegmentToExport =
    "no segment layer to export: tick a segment in the Layers panel's list first";
}  // namespace

ProtectedPaths MainWindow::protectedInputs() const {
    return protectedInputs(viewport_->settings());
}

ProtectedPaths MainWindow::protectedInputs(const render::ViewSettings& view) const {
    std::vector<ProtectedPath> more;
    if (!openedSession_.empty())
        more.push_back({openedSession_, "the session file"});
    return runInputs(current_, study_.get(), view, more);
}

bool MainWindow::exportImage(const QString& path, int width, int height, bool transparent,
                             const AnnotationOptions& annotations) {
    try {
        // The file dialog has already asked before replacing a file.
        const ProtectedPaths inputs = protectedInputs();
        checkOutputPath(path.toStdString(), inputs, true);
        // Tile by tile with a progress bar; Cancel stops between tiles and nothing is written (the
        // file appears only once whole: writeOutput).
        QProgressDialog progress(QString("Exporting the %1x%2 image...").arg(width).arg(height),
                                 "Cancel", 0, 1000, this);
        progress.setWindowTitle("Export image");
        progress.setWindowModality(Qt::WindowModal);
        progress.setMinimumDuration(0);
        progress.setValue(0);
        render::RgbaImage image =
            viewport_->renderImage(width, height, transparent, [&progress](double fraction) {
                progress.setValue(int(fraction * 950));  // writing the PNG: the last 5 %
                QCoreApplication::processEvents();
                return !progress.wasCanceled();
            });
        if (study_ && (annotations.orientation || annotations.scaleBar || annotations.patientId)) {
            const render::ViewSettings& s = viewport_->settings();
            burnAnnotations(image, render::makeCamera(s.camera, study_->volume.grid, width, height),
                            s, study_->volume, annotations);
        }
        if (progress.wasCanceled())
            throw Cancelled();
        progress.setLabelText("Writing " + path + "...");
        writeOutput(path.toStdString(), inputs, true,
                    [&](const std::string& tmp) { app::writePng(tmp, image); });
        progress.setValue(1000);
        statusBar()->showMessage("Saved " + path, 5000);
        return true;
    } catch (const Cancelled&) {
        statusBar()->showMessage("Export cancelled: nothing was written", 5000);
        return false;
    } catch (const std::exception& e) {
        showError("Cannot export the image", QString::fromStdString(e.what()));
        return false;
    }
}

void MainWindow::saveImage() {
    // Size (any, above the window's too) and background, then where.
    QDialog dialog(this);
    dialog.setWindowTitle("Export image");
    auto* form = new QFormLayout(&dialog);
    auto* w = new QSpinBox(&dialog);
    auto* h = new QSpinBox(&dialog);
    rangeFromTable(w, Setting::Width);
    rangeFromTable(h, Setting::Height);
    w->setValue(int(viewport_->width() * viewport_->devicePixelRatioF()) * 2);
    h->setValue(int(viewport_->height() * viewport_->devicePixelRatioF()) * 2);
    auto* transparent = new QCheckBox("Transparent background", &dialog);
    auto* annotate = new QCheckBox("Burn in orientation letters and a scale bar", &dialog);
    annotate->setChecked(true);
    auto* patient =
        new QCheckBox("Burn in the patient ID", &dialog);  // patient data: off unless asked
    form->addRow("Width", w);
    form->addRow("Height", h);
    form->addRow(transparent);
    form->addRow(annotate);
    form->addRow(patient);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() != QDialog::Accepted)
        return;
    const QString path =
        QFileDialog::getSaveFileName(this, "Export image", "clearview.png", "PNG (*.png)");
    if (!path.isEmpty())
        exportImage(path, w->value(), h->value(), transparent->isChecked(),
                    {annotate->isChecked(), annotate->isChecked(), patient->isChecked()});
}

int MainWindow::surfaceLayerToExport() const {
    if (!study_ || !study_->labels)
        return -1;
    const auto& layers = viewport_->settings().layers;
    const int selected = layers_->selectedLayer();
    if (selected >= 0 && layers[std::size_t(selected)].source == render::LayerSource::Segment)
        return selected;
    for (int i = 0; i < int(layers.size()); ++i)
        if (layers[std::size_t(i)].source == render::LayerSource::Segment)
            return i;
    return -1;
}

bool MainWindow::exportSurface(const QString& path) {
    const auto& layers = viewport_->settings().layers;
    const int chosen = surfaceLayerToExport();
    try {
        if (isExportingSurface())
            throw Error("a surface is still being written; try again when it is saved");
        if (chosen < 0)
            throw Error(kNoSegmentToExport);
        checkOutputPath(path.toStdString(), protectedInputs(), true);
    } catch (const std::exception& e) {
        showError("Cannot export the surface", QString::fromStdString(e.what()));
        return false;
    }
    // The surface of a large organ takes a second or more: the window stays responsive. The
    // worker holds the study, so opening another meanwhile is safe; the file appears whole or not.
    statusBar()->showMessage("Exporting the surface to " + path + "...");
    surfaceTask_.start([study = study_, segments = layers[std::size_t(chosen)].segments, path,
                        inputs = protectedInputs()] {
        SurfaceExport out{path, 0};
        writeOutput(path.toStdString(), inputs, true, [&](const std::string& tmp) {
            out.triangles = writeSegmentStl(tmp, *study, segments);  // on the label map's own grid
        });
        return out;
    });
    return true;
}

void MainWindow::exportSurfaceDialog() {
    // Whether there is anything to export is said before a file name is asked for.
    const int chosen = surfaceLayerToExport();
    if (chosen < 0) {
        showError("Cannot export the surface", kNoSegmentToExport);
        return;
    }
    std::string name = viewport_->settings().layers[std::size_t(chosen)].name;
    std::replace_if(
        name.begin(), name.end(), [](char c) { return c == '/' || c == '+' || c == ' '; }, '_');
    const QString path = QFileDialog::getSaveFileName(
        this, "Export segment surface",
        QString::fromStdString(name.empty() ? "segment" : name) + ".stl", "STL (*.stl)");
    if (!path.isEmpty())
        exportSurface(path);
}

void MainWindow::exportSecondaryCaptureDialog() {
    if (!study_)
        return;
    const std::optional<QString> sendTo = askArchiveToSend();  // only asked when there are archives
    if (!sendTo)
        return;
    const QString path = QFileDialog::getSaveFileName(this, "Export DICOM Secondary Capture",
                                                      "clearview.dcm", "DICOM (*.dcm)");
    if (!path.isEmpty())
        exportAndSendSecondaryCapture(path, *sendTo);
}

bool MainWindow::exportSecondaryCapture(const QString& path) {
    if (!study_)
        return false;
    try {
        const ProtectedPaths inputs = protectedInputs();
        checkOutputPath(path.toStdString(), inputs, true);  // the dialog has asked
        const int w = int(viewport_->width() * viewport_->devicePixelRatioF());
        const int h = int(viewport_->height() * viewport_->devicePixelRatioF());
        const render::RgbaImage image = viewport_->renderImage(w, h, false);
        writeOutput(path.toStdString(), inputs, true, [&](const std::string& tmp) {
            app::exportSecondaryCapture(tmp, image, *study_, viewport_->settings().background,
                                        true);
        });
        statusBar()->showMessage("Saved " + path, 5000);
        lastCapture_ = path;  // File > Send Last Capture to Archive
        return true;
    } catch (const std::exception& e) {
        showError("Cannot export the Secondary Capture", QString::fromStdString(e.what()));
        return false;
    }
}

}  // namespace cv::app
