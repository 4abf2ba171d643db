// The ClearView main window: the viewport, the hotspot controls, loading in the background with a
// progress bar and Cancel, and a dialog for anything that cannot be opened.
#pragma once

#include <QFutureWatcher>
#include <QMainWindow>

#include <atomic>
#include <optional>
#include <vector>
#include <memory>

#include "app/common/Annotations.h"
#include "app/common/Study.h"
#include "io/data/AtomicFile.h"
#include "render/ViewSettings.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSlider;

namespace cv::app {

class CropPanel;
class LayersPanel;
class Viewport;

class SeriesBrowser;
class SliceView;

// The outcome of a background folder scan.
struct ScanResult {
    io::FolderScan scan;
    QString error;
    bool cancelled = false;
};

// The outcome of a background surface export.
struct SurfaceExport {
    QString path;
    std::size_t triangles = 0;
    QString error;  // empty on success
};

// The outcome of a background load: QtConcurrent does not carry our exceptions across threads.
struct LoadResult {
    std::shared_ptr<Study> study;
    QString error;  // empty on success
    bool cancelled = false;
};

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Starts loading in the background; the current study stays shown until the new one is
    // complete. A failure shows a dialog and keeps the previous state.
    void openStudy(const StudyRequest& request);
    // Scans a DICOM folder in the background; one image series opens at once, several show the
    // series browser (seriesBrowser()), none a dialog.
    void browseFolder(const QString& folder);
    SeriesBrowser* seriesBrowser() const { return browser_; }
    // Opens a session file: its study, then its settings once the study is loaded. Dialog on error.
    void openSession(const QString& path);
    // Writes the current study request and settings; false (with a dialog) if refused.
    bool saveSession(const QString& path);
    // Renders the current view at width x height and writes it as PNG (atomically); false with a
    // dialog on failure.
    bool exportImage(const QString& path, int width, int height, bool transparent,
                     const AnnotationOptions& annotations = {false, false, false});
    // The view as a DICOM Secondary Capture filed into the source study; false with a dialog.
    bool exportSecondaryCapture(const QString& path);
    // Starts writing the selected (or else the first) segment layer's surface as STL in LPS mm
    // on a worker thread (the status bar says when it is saved; a dialog if it fails). False,
    // with a dialog, when there is nothing to export or the path is refused.
    bool exportSurface(const QString& path);
    bool isExportingSurface() const { return surfaceWatcher_.isRunning(); }
    // Applies a built-in preset ("skin-bone", "organs", "vessels") or a preset file; dialog on error.
    bool applyPreset(const QString& idOrPath);
    // Closest approach (View menu, key C): where the first segment comes closest to the first
    // context surface (one name) or to the second segment, worked out on a worker thread; then the
    // hotspot is pinned there and the view shows both points and the distance (the status bar
    // too). False, with a dialog, without a study.
    bool showClosestApproach(const std::vector<std::string>& segments);
    bool isLoading() const;
    void cancelLoading();

    Viewport* viewport() const { return viewport_; }
    LayersPanel* layersPanel() const { return layers_; }
    CropPanel* cropPanel() const { return crop_; }
    const std::vector<SliceView*>& sliceViews() const { return slices_; }
    const Study* study() const { return study_.get(); }
    QString lastError() const { return lastError_; }

signals:
    void studyLoaded();
    void seriesListed();  // the series browser is showing
    void loadFailed(const QString& message);

private:
    void buildMenus();
    void buildControls();
    void buildSliceViews();
    void onLoadFinished();
    void onScanFinished();
    void startProgress(const QString& what);
    void stopProgress();
    io::Progress workerProgress() const;  // for the current load or scan
    void syncControls(const render::ViewSettings& s);
    // What no output of the window may replace: the study's files, the layers' files and the
    // session opened last (app/common/OutputPolicy.h).
    ProtectedPaths protectedInputs() const;
    ProtectedPaths protectedInputs(const render::ViewSettings& view) const;
    void updateSettings(const std::function<void(render::ViewSettings&)>& change);
    void showError(const QString& title, const QString& message);
    void saveImage();
    void exportSecondaryCaptureDialog();
    void exportSurfaceDialog();
    void closestApproachDialog();

    Viewport* viewport_ = nullptr;
    LayersPanel* layers_ = nullptr;
    CropPanel* crop_ = nullptr;
    QSlider* radius_ = nullptr;
    QLabel* radiusLabel_ = nullptr;
    QSlider* weight_ = nullptr;
    QLabel* weightLabel_ = nullptr;
    QComboBox* importance_ = nullptr;
    QSlider* distanceScale_ = nullptr;
    QLabel* distanceScaleLabel_ = nullptr;
    QSlider* border_ = nullptr;
    QComboBox* shape_ = nullptr;
    QSlider* focusDepth_ = nullptr;
    QCheckBox* focusDepthOff_ = nullptr;
    QLabel* focusDepthLabel_ = nullptr;
    QSlider* maxProximity_ = nullptr;
    QLabel* maxProximityLabel_ = nullptr;
    QLabel* cursorLabel_ = nullptr;
    QLabel* proximityLabel_ = nullptr;
    std::vector<SliceView*> slices_;
    std::optional<Vec3> slicesAt_;
    QProgressBar* progress_ = nullptr;
    QPushButton* cancel_ = nullptr;

    std::shared_ptr<Study> study_;
    std::string openedSession_;  // the session file this view came from, if any
    QFutureWatcher<LoadResult> watcher_;
    QFutureWatcher<ScanResult> scanWatcher_;
    QFutureWatcher<SurfaceExport> surfaceWatcher_;
    QString scanFolder_;
    SeriesBrowser* browser_ = nullptr;
    std::shared_ptr<std::atomic<bool>> cancelFlag_;
    StudyRequest pending_;
    StudyRequest current_;
    std::optional<render::ViewSettings> pendingView_;  // from a session, applied after loading
    QString lastError_;
    bool syncing_ = false;
};

}  // namespace cv::app
