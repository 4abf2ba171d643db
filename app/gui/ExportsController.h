// The main window's exports of the 3D view: the view as PNG and as a DICOM Secondary Capture (any
// size, tile by tile with a progress bar and Cancel, annotations and a header burnt in if asked),
// an orbit movie (MP4), a segment layer's surface as STL (on a worker thread), and the dialogs of
// File > Export Image, Export DICOM Secondary Capture, Export Movie and Export Segment Surface that
// ask for them. It owns the surface export's background task, which is finished and reported
// whatever is shown meanwhile. None of them writes over what the window protects
// (WindowContext::protectedInputs); a Secondary Capture goes to an archive through
// ArchiveController, which it tells of each one written.
#pragma once

#include <QObject>
#include <QString>

#include <cstddef>

#include "app/common/Annotations.h"
#include "app/gui/BackgroundTask.h"

namespace clearview::app {

class ArchiveController;
class WindowContext;

class ExportsController : public QObject {
    Q_OBJECT
  public:
    ExportsController(WindowContext& window, ArchiveController& archive);
    ~ExportsController() override;  // a surface being written is finished, not cut off

    // The dialogs of the File menu: size and annotations, then where (and for the Secondary
    // Capture which archive to send it to).
    void imageDialog();
    void secondaryCaptureDialog();
    void movieDialog();
    void surfaceDialog();

    // As MainWindow's functions of the same names (MainWindow.h says what each does).
    bool exportImage(const QString& path, int width, int height, bool transparent,
                     const AnnotationOptions& annotations);
    bool exportSecondaryCapture(const QString& path, int width, int height,
                                const AnnotationOptions& annotations);
    bool exportAndSendSecondaryCapture(const QString& path, const QString& nodeName, int width,
                                       int height, const AnnotationOptions& annotations);
    bool exportMovie(const QString& path, int frames, int width, int height,
                     const AnnotationOptions& annotations);
    bool exportSurface(const QString& path);
    bool isExportingSurface() const { return surfaceTask_.isRunning(); }

  private:
    // The outcome of a background surface export.
    struct SurfaceExport {
        QString path;
        std::size_t triangles = 0;
    };

    int surfaceLayerToExport() const;  // the selected segment layer, or the first; -1: none
    // The 3D view's size in device pixels.
    int viewWidth() const;
    int viewHeight() const;

    WindowContext& window_;
    ArchiveController& archive_;
    BackgroundTask<SurfaceExport> surfaceTask_;
};

}  // namespace clearview::app
