#include "app/gui/MainWindow.h"

#include <QDockWidget>
#include <QGuiApplication>
#include <QLabel>
#include <QMessageBox>
#include <QScreen>
#include <QStatusBar>

#include <algorithm>

#include "app/common/LayerData.h"
#include "app/common/Presets.h"
#include "app/common/StudyDefaults.h"
#include "app/gui/ArchiveController.h"
#include "app/gui/CropPanel.h"
#include "app/gui/ExportsController.h"
#include "app/gui/HotspotPanel.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/PlainText.h"
#include "app/gui/SegmentsController.h"
#include "app/gui/SliceDock.h"
#include "app/gui/SliceViewsController.h"
#include "app/gui/StatusField.h"
#include "app/gui/StudyLoader.h"
#include "app/gui/Viewport.h"
#include "app/gui/WindowContext.h"
#include "io/MeshReader.h"

namespace clearview::app {

class MainWindow::Context final : public WindowContext {
  public:
    explicit Context(MainWindow& window) : w_(window) {}
    QMainWindow* window() const override { return &w_; }
    QStatusBar* statusBar() const override { return w_.statusBar(); }
    Viewport* viewport() const override { return w_.viewport_; }
    LayersPanel* layersPanel() const override { return w_.layers_; }
    SliceDock* sliceDock() const override { return w_.slices_; }
    std::shared_ptr<Study> study() const override { return w_.study_; }
    const StudyRequest& request() const override { return w_.current_; }
    ProtectedPaths protectedInputs() const override { return w_.protectedInputs(); }
    void showError(const QString& title, const QString& message) override {
        w_.showError(title, message);
    }
    void noteError(const QString& message) override { w_.lastError_ = message; }
    void openStudy(const StudyRequest& request) override { w_.openStudy(request); }
    void browseFolder(const QString& folder) override { w_.browseFolder(folder); }
    void showStudy(std::shared_ptr<Study> study, const StudyRequest& request,
                   const render::ViewSettings& view) override {
        w_.pendingView_ = view;
        w_.showStudy(std::move(study), request);
    }
    void replaceStudy(std::shared_ptr<Study> study) override { w_.study_ = std::move(study); }
    void setRequestSegments(const std::vector<Segment>& segments) override {
        w_.current_.segments = segments;
    }

  private:
    MainWindow& w_;
};

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent),
      closestTask_(this, {.done = [this](ClosestApproach&& c) { closestApproachFound(c); },
                          .failed =
                              [this](const QString& error) {
                                  statusBar()->clearMessage();
                                  showError("Cannot find the closest approach", error);
                              }}),
      meshTask_(this, {.done =
                           [this](QString&& path) {
                               // Added once a frame shows it: the renderer may still refuse it.
                               pendingMesh_ = path;
                               updateSettings([&](render::ViewSettings& s) {
                                   s.layers.push_back(LayersPanel::meshLayer(path.toStdString()));
                               });
                               layers_->setLayers(viewport_->settings().layers);
                           },
                       .failed =
                           [this](const QString& error) {
                               showError("Cannot add the mesh", error);
                               emit meshFailed(error);
                           }}) {
    setWindowTitle("ClearView");
    viewport_ = new Viewport(this);
    slices_ = new SliceDock(viewport_, this);  // the 3D view among the slice views
    setCentralWidget(slices_);
    context_ = std::make_unique<Context>(*this);
    archive_ = std::make_unique<ArchiveController>(*context_);
    exports_ = std::make_unique<ExportsController>(*context_, *archive_);
    sliceViews_ = std::make_unique<SliceViewsController>(*context_);
    segments_ = std::make_unique<SegmentsController>(*context_, *archive_);
    connect(segments_.get(), &SegmentsController::segmentationOpened, this,
            &MainWindow::segmentationOpened);
    connect(segments_.get(), &SegmentsController::segmentsChanged, this,
            &MainWindow::segmentsChanged);
    connect(segments_.get(), &SegmentsController::loadFailed, this, &MainWindow::loadFailed);
    buildMenus();
    buildDocks();
    segments_->buildDocks(sliceViews_->measurementDock());
    loader_ = new StudyLoader(this, [this] { return viewport_->volumeLimits(); });
    connect(loader_, &StudyLoader::loaded, this, &MainWindow::showStudy);
    connect(loader_, &StudyLoader::failed, this,
            [this](const QString& title, const QString& message) {
                pendingView_.reset();
                slices_->dropPendingState();
                showError(title, message);
                emit loadFailed(lastError_);
            });
    connect(loader_, &StudyLoader::loadCancelled, this, [this] {
        pendingView_.reset();
        slices_->dropPendingState();
    });
    connect(loader_, &StudyLoader::loadEnded, this, [this] {
        crop_->setStudy(study_.get(), current_.removeTable, current_.fillGaps);
    });  // also undoes a refused tick
    connect(loader_, &StudyLoader::seriesListed, this, &MainWindow::seriesListed);
    connect(viewport_, &Viewport::settingsChanged, this, &MainWindow::syncControls);
    connect(viewport_, &Viewport::cursorInfo, cursorLabel_, &StatusField::setFullText);
    connect(viewport_, &Viewport::hotspotProximity, proximityLabel_, &StatusField::setFullText);
    connect(viewport_, &Viewport::graphicsFailed, this,
            [this](const QString& m) { showError("Graphics failure", m); });
    connect(viewport_, &Viewport::settingsRefused, this, [this](const QString& m) {
        lastError_ = m;
        statusBar()->showMessage(m, 10000);
        layers_->setLayers(viewport_->settings().layers);
        if (pendingMesh_ && !showsMesh(*pendingMesh_)) {  // the mesh just added was the reason
            const QString error = QString("%1 cannot be shown: %2")
                                      .arg(*std::exchange(pendingMesh_, std::nullopt), m);
            showError("Cannot add the mesh", error);
            emit meshFailed(error);
        }
    });
    connect(viewport_, &Viewport::frameRendered, this, [this] {
        if (pendingMesh_ && showsMesh(*pendingMesh_)) {
            pendingMesh_.reset();
            emit meshAdded();
        }
    });
    connect(viewport_, &Viewport::preparingSegments, this, [this](const QString& names) {
        statusBar()->showMessage("Preparing the surface of " + names + "...");
    });
    connect(viewport_, &Viewport::segmentsPrepared, this, [this] { statusBar()->clearMessage(); });
    // 1400 x 900 where the screen has room, else what it has (a laptop's 1366 x 768).
    QSize size(1400, 900);
    if (const QScreen* screen = QGuiApplication::primaryScreen())
        size = size.boundedTo(screen->availableGeometry().size());
    resize(size);
}

MainWindow::~MainWindow() {
    cancelLoading();
}

SeriesBrowser* MainWindow::seriesBrowser() const {
    return loader_->seriesBrowser();
}

// The controllers' part of the window's API.
bool MainWindow::exportImage(const QString& path, int width, int height, bool transparent,
                             const AnnotationOptions& annotations) {
    return exports_->exportImage(path, width, height, transparent, annotations);
}
bool MainWindow::exportSecondaryCapture(const QString& path, int width, int height,
                                        const AnnotationOptions& annotations) {
    return exports_->exportSecondaryCapture(path, width, height, annotations);
}
bool MainWindow::exportAndSendSecondaryCapture(const QString& path, const QString& nodeName,
                                               int width, int height,
                                               const AnnotationOptions& annotations) {
    return exports_->exportAndSendSecondaryCapture(path, nodeName, width, height, annotations);
}
bool MainWindow::exportMovie(const QString& path, int frames, int width, int height,
                             const AnnotationOptions& annotations) {
    return exports_->exportMovie(path, frames, width, height, annotations);
}
bool MainWindow::exportSurface(const QString& path) {
    return exports_->exportSurface(path);
}
bool MainWindow::isExportingSurface() const {
    return exports_->isExportingSurface();
}
bool MainWindow::exportSliceView(const QString& path, SliceView* view) {
    return sliceViews_->exportSliceView(path, view);
}
bool MainWindow::exportMeasurements(const QString& path) {
    return sliceViews_->exportMeasurements(path);
}
void MainWindow::openSegmentation(const QString& path, const QString& namesTsv) {
    segments_->openSegmentation(path, namesTsv);
}
bool MainWindow::isOpeningSegmentation() const {
    return segments_->isOpeningSegmentation();
}
bool MainWindow::saveSegmentNames(const QString& path) {
    return segments_->saveSegmentNames(path);
}
UndoHistory* MainWindow::undoHistory() const {
    return segments_->undoHistory();
}
SegmentEditor* MainWindow::segmentEditor() const {
    return segments_->segmentEditor();
}
void MainWindow::changeSegments(const std::function<void(Study&)>& change,
                                const std::vector<int>& changed) {
    segments_->changeSegments(change, changed);
}
bool MainWindow::exportSegmentation(const QString& path, const QString& nodeName) {
    return segments_->exportSegmentation(path, nodeName);
}
ArchiveDialog* MainWindow::showArchiveDialog() {
    return archive_->showArchiveDialog();
}
SeriesBrowser* MainWindow::showStudyStore() {
    return archive_->showStudyStore();
}
SeriesBrowser* MainWindow::storeBrowser() const {
    return archive_->storeBrowser();
}
void MainWindow::importFolderIntoStore(const QString& folder) {
    archive_->importFolderIntoStore(folder);
}
StoreImporter* MainWindow::storeImporter() const {
    return archive_->storeImporter();
}
ArchiveSender* MainWindow::archiveSender() {
    return archive_->sender();
}

const std::vector<SliceView*>& MainWindow::sliceViews() const {
    return slices_->views();
}

void MainWindow::buildDocks() {
    auto* dock = new QDockWidget("Hotspot", this);
    dock->setObjectName("hotspotDock");
    hotspot_ = new HotspotPanel(dock);
    dock->setWidget(hotspot_);
    addDockWidget(Qt::RightDockWidgetArea, dock);
    connect(hotspot_, &HotspotPanel::settingsEdited, this, &MainWindow::updateSettings);

    auto* layersDock = new QDockWidget("Layers", this);
    layersDock->setObjectName("layersDock");
    layers_ = new LayersPanel(layersDock);
    layersDock->setWidget(layers_);
    addDockWidget(Qt::RightDockWidgetArea, layersDock);
    layers_->setLayers(viewport_->settings().layers);
    connect(layers_, &LayersPanel::layersChanged, this,
            [this](const std::vector<render::Layer>& layers) {
                updateSettings([&](render::ViewSettings& s) { s.layers = layers; });
            });
    connect(layers_, &LayersPanel::meshFileChosen, this, &MainWindow::addMeshLayer);

    auto* cropDock = new QDockWidget("Cropping", this);
    cropDock->setObjectName("cropDock");
    crop_ = new CropPanel(cropDock);
    cropDock->setWidget(crop_);
    addDockWidget(Qt::RightDockWidgetArea, cropDock);
    tabifyDockWidget(dock, cropDock);
    dock->raise();
    connect(crop_, &CropPanel::settingsEdited, this, &MainWindow::updateSettings);
    connect(crop_, &CropPanel::removeTableRequested, this, [this](bool on) {
        if (!study_ || current_.removeTable == on)
            return;
        StudyRequest request = current_;
        request.removeTable = on;
        pendingView_ = viewport_->settings();  // reloaded with the view as the user left it
        openStudy(request);
    });
    connect(crop_, &CropPanel::fillGapsRequested, this, [this](bool on) {
        if (!study_ || current_.fillGaps == on)
            return;
        StudyRequest request = current_;
        request.fillGaps = on;
        pendingView_ = viewport_->settings();
        openStudy(request);
    });

    connect(slices_, &SliceDock::focusPicked, this, [this](const Vec3& lps) {
        // The 3D hotspot goes there and stays (pinned) until the user moves it again.
        viewport_->setHotspotPinned(true);
        updateSettings([lps](render::ViewSettings& s) {
            s.hasFocusPoint = true;
            s.focusPoint = lps;
        });
    });

    // Three fields side by side: the messages (saved, loading, notices:
    // statusBar()->showMessage), what lies under the cursor, and the hotspot's closest approach.
    // Each is as wide as its text, the messages' taking what is left, so that the texts stay
    // whole wherever they fit together (at 1366 pixels and up); only beyond that is one cut, its
    // whole text in its tooltip. Qt would paint a message over the bar's ordinary widgets; here
    // it goes into a field of its own, so none covers another.
    auto* message = new StatusField("statusMessage", 200, this);
    message->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Preferred);
    statusBar()->addPermanentWidget(message, 1);
    connect(statusBar(), &QStatusBar::messageChanged, message, &StatusField::setFullText);
    cursorLabel_ = new StatusField("cursorReadout", 160, this);
    cursorLabel_->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Preferred);
    statusBar()->addPermanentWidget(cursorLabel_);
    proximityLabel_ = new StatusField("hotspotProximity", 120, this);
    // A short figure, never cut: where the bar is short of room the readouts give way instead.
    proximityLabel_->setSizePolicy(QSizePolicy::Minimum, QSizePolicy::Preferred);
    statusBar()->addPermanentWidget(proximityLabel_);
    connect(slices_, &SliceDock::cursorText, cursorLabel_, &StatusField::setFullText);
    sliceViews_->buildMeasurementDock();
    syncControls(viewport_->settings());
}

void MainWindow::syncControls(const render::ViewSettings& s) {
    hotspot_->setSettings(s);
    crop_->setSettings(s);
    if (s.hasFocusPoint)
        slices_->setFocusPoint(s.focusPoint);  // the slices follow the 3D focus point
    slices_->setCamera(s.camera);              // the oblique slice lies across the view
}

void MainWindow::updateSettings(const std::function<void(render::ViewSettings&)>& change) {
    render::ViewSettings s = viewport_->settings();
    change(s);
    viewport_->setSettings(s);
}

void MainWindow::openStudy(const StudyRequest& request) {
    loader_->open(request);
}
void MainWindow::browseFolder(const QString& folder) {
    loader_->browse(folder);
}
bool MainWindow::isLoading() const {
    return loader_->isLoading();
}
void MainWindow::cancelLoading() {
    loader_->cancel();
}

void MainWindow::showStudy(std::shared_ptr<Study> loaded, const StudyRequest& request) {
    closestTask_.abandon();  // worked out on the study being replaced
    meshTask_.abandon();
    segments_->studyChanging();
    pendingMesh_.reset();
    layers_->setStudy(nullptr);  // it points into the study being replaced
    // The study shown, opened again (the series browser on a folder of one series, File > Open
    // Recent): the user's view and layers stand, only the data is read anew.
    const bool reopened =
        study_ && !pendingView_ &&
        loaded->volume.study.sourcePath == study_->volume.study.sourcePath &&
        loaded->volume.study.seriesUid == study_->volume.study.seriesUid &&
        request.labelsFile == current_.labelsFile && bool(loaded->labels) == bool(study_->labels) &&
        request.removeTable == current_.removeTable && request.fillGaps == current_.fillGaps;
    if (reopened)
        pendingView_ = viewport_->settings();
    study_ = std::move(loaded);
    current_ = request;
    archive_->studyShown(request);  // its exports go back to the archive it came from, if any
    const bool fresh = !pendingView_;
    render::ViewSettings s = skinBonePreset();
    if (fresh) {  // else the view asked for (a session, a reload) stands as it is
        s.radiusMm = defaultRadiusMm(study_->volume);
        fitDefaultLayersToStudy(s, study_->volume);
    } else {
        s = *std::exchange(pendingView_, std::nullopt);
        // Segment layers follow their segments by name: a session's made segments may take other
        // label values when made again.
        for (render::Layer& l : s.layers) {
            if (l.source != render::LayerSource::Segment || l.name.empty() || !study_->labels)
                continue;
            render::ViewSettings one;
            one.layers = {l};
            try {
                resolveSegmentLayers(one, *study_, {true});
                l.segments = one.layers.front().segments;
            } catch (const std::exception&) {
                // kept as it is: the frame says what it lacks
            }
        }
    }
    viewport_->setStudy(study_);
    slices_->setStudy(study_);
    viewport_->setSettings(s);
    if (fresh)
        viewport_->measureDistanceScaleOnNextFrame();
    layers_->setStudy(study_.get());
    layers_->setLayers(s.layers);
    const StudyInfo& info = study_->volume.study;
    const QString what = QString::fromStdString(
        info.seriesDescription.empty() ? info.sourcePath : info.seriesDescription);
    setWindowTitle(QString("ClearView - %1").arg(what));
    QString notes;
    for (const std::string& n : study_->notices)
        notes += QString::fromStdString(n) + "  ";
    if (reopened)
        notes = "Opened again: the view, layers and hotspot are kept.  " + notes;
    if (!notes.isEmpty())
        statusBar()->showMessage(notes, 15000);
    segments_->studyShown();  // a new history, nothing edited
    emit studyLoaded();
}

void MainWindow::addMeshLayer(const QString& path) {
    // Read once here, so that a file that is not a mesh is named in a dialog; the renderer
    // reads it again for its buffers.
    meshTask_.start([path] {
        io::readMesh(path.toStdString());
        return path;
    });
}

bool MainWindow::showsMesh(const QString& path) const {
    const std::vector<render::Layer>& layers = viewport_->settings().layers;
    return std::any_of(layers.begin(), layers.end(), [&](const render::Layer& l) {
        return l.source == render::LayerSource::Mesh && l.meshPath == path.toStdString();
    });
}

void MainWindow::showError(const QString& title, const QString& message) {
    lastError_ = message;
    showPlainError(this, title, message);  // messages carry file and archive text: never markup
}

}  // namespace clearview::app
