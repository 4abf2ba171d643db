#include "app/gui/ExportsController.h"

#include <QCheckBox>
#include <QCoreApplication>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QMainWindow>
#include <QMessageBox>
#include <QProgressDialog>
#include <QSpinBox>
#include <QStatusBar>

#include <algorithm>
#include <optional>

#include "app/common/Export.h"
#include "app/common/Movie.h"
#include "app/common/PngFile.h"
#include "app/common/SegmentSurface.h"
#include "app/gui/ArchiveController.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/SettingWidgets.h"
#include "app/gui/Viewport.h"
#include "app/gui/WindowContext.h"
#include "core/Error.h"
#include "render/Camera.h"

namespace clearview::app {

namespace {
const char* const kNoSegmentToExport =
    "no segment layer to export: tick a segment in the Layers panel's list first";

// What the export dialogs ask: the size, and what is burnt in.
struct ExportChoice {
    int width = 0, height = 0, frames = 0;
    bool transparent = false;
    AnnotationOptions annotations;
};

// The export dialog (Image, Secondary Capture, Movie): size (any, above the window's too),
// annotations, and for images the background, for movies the number of frames. Empty when the
// user cancels.
std::optional<ExportChoice> askExport(QWidget* parent, const QString& title, int width, int height,
                                      bool withTransparent, bool withFrames,
                                      const std::shared_ptr<Study>& study,
                                      const render::ViewSettings& view) {
    QDialog dialog(parent);
    dialog.setObjectName("exportDialog");
    dialog.setWindowTitle(title);
    auto* form = new QFormLayout(&dialog);
    auto* w = new QSpinBox(&dialog);
    auto* h = new QSpinBox(&dialog);
    rangeFromTable(w, Setting::Width);
    rangeFromTable(h, Setting::Height);
    if (withFrames) {  // H.264 in 4:2:0: even sides
        w->setSingleStep(2);
        h->setSingleStep(2);
        width &= ~1;
        height &= ~1;
    }
    w->setValue(width);
    h->setValue(height);
    form->addRow("Width", w);
    form->addRow("Height", h);
    QSpinBox* frames = nullptr;
    if (withFrames) {
        frames = new QSpinBox(&dialog);
        frames->setRange(1, kMaxMovieFrames);
        frames->setValue(kDefaultMovieFrames);
        frames->setToolTip(QString("One turn about the patient's superior axis at %1 frames a "
                                   "second, the hotspot staying where it is")
                               .arg(kMovieFps));
        form->addRow("Frames (one turn)", frames);
    }
    QCheckBox* transparent = nullptr;
    if (withTransparent) {
        transparent = new QCheckBox("Transparent background", &dialog);
        form->addRow(transparent);
    }
    auto* annotate = new QCheckBox("Burn in orientation letters and a scale bar", &dialog);
    annotate->setChecked(true);
    auto* header = new QCheckBox(
        "Header: modality, study date, series, layers, hotspot radius, window/level", &dialog);
    auto* patient =
        new QCheckBox("Patient name and ID (patient data)", &dialog);  // off unless asked
    // The focus segments' legend (colour, name, volume), where the study has a label map.
    QCheckBox* legend = nullptr;
    if (study && study->labels) {
        legend = new QCheckBox("Legend: colour, name and volume of each focus segment", &dialog);
        legend->setObjectName("exportLegend");
    }
    form->addRow(annotate);
    form->addRow(header);
    if (legend)
        form->addRow(legend);
    form->addRow(patient);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    form->addRow(buttons);
    QObject::connect(buttons, &QDialogButtonBox::accepted, &dialog, [&] {
        if (withFrames && (w->value() % 2 || h->value() % 2)) {
            QMessageBox::warning(&dialog, title, "A movie's width and height must be even.");
            return;
        }
        dialog.accept();
    });
    QObject::connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() != QDialog::Accepted)
        return std::nullopt;
    ExportChoice c;
    c.width = w->value();
    c.height = h->value();
    c.frames = frames ? frames->value() : 0;
    c.transparent = transparent && transparent->isChecked();
    c.annotations = {annotate->isChecked(), annotate->isChecked(), patient->isChecked(),
                     header->isChecked()};
    if (legend && legend->isChecked())
        c.annotations.legend =
            legendEntries(view, study->labelsAsStored ? *study->labelsAsStored : *study->labels);
    return c;
}

// A progress dialog for an export; Cancel is read between tiles and frames.
struct ExportProgress {
    QProgressDialog dialog;
    ExportProgress(QWidget* parent, const QString& label, const QString& title)
        : dialog(label, "Cancel", 0, 1000, parent) {
        dialog.setWindowTitle(title);
        dialog.setWindowModality(Qt::WindowModal);
        dialog.setMinimumDuration(0);
        dialog.setValue(0);
    }
    // `fraction` of the work up to `upTo` (of 1000) done; false once the user has cancelled.
    bool operator()(double fraction, int upTo = 950) {
        dialog.setValue(int(fraction * upTo));
        QCoreApplication::processEvents();
        return !dialog.wasCanceled();
    }
};
}  // namespace

ExportsController::ExportsController(WindowContext& window, ArchiveController& archive)
    : window_(window),
      archive_(archive),
      surfaceTask_(
          this, {.done =
                     [this](SurfaceExport&& done) {
                         window_.statusBar()->showMessage(
                             QString("Saved %1 (%2 triangles)").arg(done.path).arg(done.triangles),
                             5000);
                     },
                 .failed =
                     [this](const QString& error) {
                         window_.statusBar()->clearMessage();
                         window_.showError("Cannot export the surface", error);
                     }}) {}

ExportsController::~ExportsController() {
    surfaceTask_.waitForFinished();
}

int ExportsController::viewWidth() const {
    return window_.viewport()->framePixels().width();
}
int ExportsController::viewHeight() const {
    return window_.viewport()->framePixels().height();
}

bool ExportsController::exportImage(const QString& path, int width, int height, bool transparent,
                                    const AnnotationOptions& annotations) {
    return runExport(window_, "Cannot export the image", [&] {
        // The file dialog has already asked before replacing a file.
        const ProtectedPaths inputs = window_.protectedInputs();
        checkOutputPath(path.toStdString(), inputs, true);
        // Tile by tile with a progress bar; Cancel stops between tiles and nothing is written (the
        // file appears only once whole: writeOutput).
        ExportProgress bar(window_.window(),
                           QString("Exporting the %1x%2 image...").arg(width).arg(height),
                           "Export image");
        QProgressDialog& progress = bar.dialog;
        Viewport* viewport = window_.viewport();
        // Writing the PNG: the last 5 %. The whole image is annotated once, after its tiles.
        render::RgbaImage image = viewport->renderImage(
            width, height, transparent, [&bar](double fraction) { return bar(fraction); });
        if (const std::shared_ptr<Study> study = window_.study(); study && annotations.any()) {
            const render::ViewSettings& s = viewport->settings();
            burnAnnotations(image, render::makeCamera(s.camera, study->volume.grid, width, height),
                            s, study->volume, annotations);
        }
        if (progress.wasCanceled())
            throw Cancelled();
        progress.setLabelText("Writing " + path + "...");
        writeOutput(path.toStdString(), inputs, true,
                    [&](const std::string& tmp) { app::writePng(tmp, image); });
        progress.setValue(1000);
        window_.statusBar()->showMessage("Saved " + path, 5000);
        return true;
    });
}

void ExportsController::imageDialog() {
    // Size (any, above the window's too), background and annotations, then where.
    const auto c = askExport(window_.window(), "Export image", viewWidth() * 2, viewHeight() * 2,
                             true, false, window_.study(), window_.viewport()->settings());
    if (!c)
        return;
    const QString path = QFileDialog::getSaveFileName(window_.window(), "Export image",
                                                      "clearview.png", "PNG (*.png)");
    if (!path.isEmpty())
        exportImage(path, c->width, c->height, c->transparent, c->annotations);
}

int ExportsController::surfaceLayerToExport() const {
    const std::shared_ptr<Study> study = window_.study();
    if (!study || !study->labels)
        return -1;
    const auto& layers = window_.viewport()->settings().layers;
    const int selected = window_.layersPanel()->selectedLayer();
    if (selected >= 0 && layers[std::size_t(selected)].source == render::LayerSource::Segment)
        return selected;
    for (int i = 0; i < int(layers.size()); ++i)
        if (layers[std::size_t(i)].source == render::LayerSource::Segment)
            return i;
    return -1;
}

bool ExportsController::exportSurface(const QString& path) {
    const auto& layers = window_.viewport()->settings().layers;
    const int chosen = surfaceLayerToExport();
    try {
        if (isExportingSurface())
            throw Error("a surface is still being written; try again when it is saved");
        if (chosen < 0)
            throw Error(kNoSegmentToExport);
        checkOutputPath(path.toStdString(), window_.protectedInputs(), true);
    } catch (const std::exception& e) {
        window_.showError("Cannot export the surface", QString::fromStdString(e.what()));
        return false;
    }
    // The surface of a large organ takes a second or more: the window stays responsive. The
    // worker holds the study, so opening another meanwhile is safe; the file appears whole or not.
    window_.statusBar()->showMessage("Exporting the surface to " + path + "...");
    surfaceTask_.start([study = window_.study(), segments = layers[std::size_t(chosen)].segments,
                        path, inputs = window_.protectedInputs()] {
        SurfaceExport out{path, 0};
        writeOutput(path.toStdString(), inputs, true, [&](const std::string& tmp) {
            out.triangles = writeSegmentStl(tmp, *study, segments);  // on the label map's own grid
        });
        return out;
    });
    return true;
}

void ExportsController::surfaceDialog() {
    // Whether there is anything to export is said before a file name is asked for.
    const int chosen = surfaceLayerToExport();
    if (chosen < 0) {
        window_.showError("Cannot export the surface", kNoSegmentToExport);
        return;
    }
    std::string name = window_.viewport()->settings().layers[std::size_t(chosen)].name;
    std::replace_if(
        name.begin(), name.end(), [](char c) { return c == '/' || c == '+' || c == ' '; }, '_');
    const QString path = QFileDialog::getSaveFileName(
        window_.window(), "Export segment surface",
        QString::fromStdString(name.empty() ? "segment" : name) + ".stl", "STL (*.stl)");
    if (!path.isEmpty())
        exportSurface(path);
}

void ExportsController::secondaryCaptureDialog() {
    const std::shared_ptr<Study> study = window_.study();
    if (!study)
        return;
    if (study->volume.study.files.empty()) {  // said before any size or file name is asked
        window_.showError("Cannot export the Secondary Capture",
                          "a Secondary Capture is filed into the source study: open a DICOM "
                          "series to export one");
        return;
    }
    const auto c = askExport(window_.window(), "Export DICOM Secondary Capture", viewWidth(),
                             viewHeight(), false, false, study, window_.viewport()->settings());
    if (!c)
        return;
    // Only asked when there are archives.
    const std::optional<QString> sendTo = archive_.askArchiveToSend();
    if (!sendTo)
        return;
    const QString path = QFileDialog::getSaveFileName(
        window_.window(), "Export DICOM Secondary Capture", "clearview.dcm", "DICOM (*.dcm)");
    if (!path.isEmpty())
        exportAndSendSecondaryCapture(path, *sendTo, c->width, c->height, c->annotations);
}

bool ExportsController::exportSecondaryCapture(const QString& path, int width, int height,
                                               const AnnotationOptions& annotations) {
    const std::shared_ptr<Study> study = window_.study();
    if (!study)
        return false;
    return runExport(window_, "Cannot export the Secondary Capture", [&] {
        const ProtectedPaths inputs = window_.protectedInputs();
        checkOutputPath(path.toStdString(), inputs, true);  // the dialog has asked
        const int w = width > 0 ? width : viewWidth();
        const int h = height > 0 ? height : viewHeight();
        ExportProgress bar(window_.window(),
                           QString("Exporting the %1x%2 Secondary Capture...").arg(w).arg(h),
                           "Export DICOM Secondary Capture");
        Viewport* viewport = window_.viewport();
        render::RgbaImage image =
            viewport->renderImage(w, h, false, [&bar](double fraction) { return bar(fraction); });
        const render::ViewSettings& s = viewport->settings();
        if (annotations.any())
            burnAnnotations(image, render::makeCamera(s.camera, study->volume.grid, w, h), s,
                            study->volume, annotations);
        if (bar.dialog.wasCanceled())
            throw Cancelled();
        std::string notice;
        writeOutput(path.toStdString(), inputs, true, [&](const std::string& tmp) {
            notice = app::exportSecondaryCapture(tmp, image, *study, s, annotations, true);
        });
        bar.dialog.setValue(1000);
        window_.statusBar()->showMessage(
            "Saved " + path + (notice.empty() ? QString() : ": " + QString::fromStdString(notice)),
            notice.empty() ? 5000 : 15000);
        archive_.captureWritten(path);  // File > Send Last Capture to Archive
        return true;
    });
}

bool ExportsController::exportAndSendSecondaryCapture(const QString& path, const QString& nodeName,
                                                      int width, int height,
                                                      const AnnotationOptions& annotations) {
    if (!exportSecondaryCapture(path, width, height, annotations))
        return false;
    return nodeName.isEmpty() || archive_.send(path, nodeName);
}

void ExportsController::movieDialog() {
    const std::shared_ptr<Study> study = window_.study();
    if (!study)
        return;
    const auto c = askExport(window_.window(), "Export movie", viewWidth(), viewHeight(), false,
                             true, study, window_.viewport()->settings());
    if (!c)
        return;
    const QString path = QFileDialog::getSaveFileName(window_.window(), "Export movie",
                                                      "clearview.mp4", "MP4 movie (*.mp4)");
    if (!path.isEmpty())
        exportMovie(path, c->frames, c->width, c->height, c->annotations);
}

bool ExportsController::exportMovie(const QString& path, int frames, int width, int height,
                                    const AnnotationOptions& annotations) {
    const std::shared_ptr<Study> study = window_.study();
    if (!study)
        return false;
    return runExport(window_, "Cannot export the movie", [&] {
        checkMovieRequest(width, height, frames);
        const ProtectedPaths inputs = window_.protectedInputs();
        checkOutputPath(path.toStdString(), inputs, true);  // the dialog has asked
        ExportProgress bar(
            window_.window(),
            QString("Exporting the %1-frame %2x%3 movie...").arg(frames).arg(width).arg(height),
            "Export movie");
        Viewport* viewport = window_.viewport();
        const render::ViewSettings view = viewport->settings();
        int frame = 0;
        // Into a temporary that becomes the file only when whole: Cancel leaves nothing.
        writeOutput(path.toStdString(), inputs, true, [&](const std::string& tmp) {
            writeOrbitMovie(
                tmp, width, height, frames, view, study->volume, annotations,
                [&](const render::ViewSettings& s) {
                    render::RgbaImage image = viewport->renderImage(
                        width, height, false,
                        [&](double f) { return bar((frame + f) / frames, 990); }, &s);
                    ++frame;
                    return image;
                },
                [&](double fraction) { return bar(fraction, 990); });
        });
        bar.dialog.setValue(1000);
        window_.statusBar()->showMessage("Saved " + path, 5000);
        return true;
    });
}

}  // namespace clearview::app
