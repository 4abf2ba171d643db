#include "app/gui/MainWindow.h"

#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QSpinBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QVBoxLayout>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSlider>
#include <QStatusBar>
#include <QToolBar>
#include <QtConcurrent/QtConcurrent>

#include <cmath>

#include "app/common/StudyDefaults.h"
#include "app/common/ClosestApproach.h"
#include "app/common/Export.h"
#include "app/common/OutputPolicy.h"
#include "app/common/Presets.h"
#include "io/SurfaceExport.h"
#include "segmentation/SmoothedIndicator.h"
#include "app/common/Session.h"
#include "app/gui/CropPanel.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/SeriesBrowser.h"
#include "app/gui/SliceView.h"
#include "app/gui/StudyInfo.h"
#include "app/gui/Viewport.h"
#include "render/Camera.h"
#include "io/data/Error.h"
#include "render/PngImage.h"

namespace cv::app {

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    setWindowTitle("ClearView");
    viewport_ = new Viewport(this);
    setCentralWidget(viewport_);
    buildMenus();
    buildControls();
    buildSliceViews();
    connect(viewport_, &Viewport::settingsChanged, this, &MainWindow::syncControls);
    connect(viewport_, &Viewport::cursorInfo, cursorLabel_, &QLabel::setText);
    connect(viewport_, &Viewport::hotspotProximity, proximityLabel_, &QLabel::setText);
    connect(viewport_, &Viewport::graphicsFailed, this,
            [this](const QString& m) { showError("Graphics failure", m); });
    connect(viewport_, &Viewport::settingsRefused, this, [this](const QString& m) {
        lastError_ = m;
        statusBar()->showMessage(m, 10000);
        layers_->setLayers(viewport_->settings().layers);
    });
    connect(viewport_, &Viewport::preparingSegments, this,
            [this](const QString& names) { statusBar()->showMessage("Preparing the surface of " + names + "..."); });
    connect(viewport_, &Viewport::segmentsPrepared, this, [this] { statusBar()->clearMessage(); });
    connect(&watcher_, &QFutureWatcher<LoadResult>::finished, this, &MainWindow::onLoadFinished);
    connect(&watcher_, &QFutureWatcher<LoadResult>::finished, this,
            [this] { crop_->setStudy(study_.get(), current_.removeTable); });  // also undoes a refused tick
    connect(&scanWatcher_, &QFutureWatcher<ScanResult>::finished, this, &MainWindow::onScanFinished);
    connect(&surfaceWatcher_, &QFutureWatcher<SurfaceExport>::finished, this, [this] {
        const SurfaceExport done = surfaceWatcher_.result();
        if (!done.error.isEmpty()) {
            statusBar()->clearMessage();
            showError("Cannot export the surface", done.error);
            return;
        }
        statusBar()->showMessage(QString("Saved %1 (%2 triangles)").arg(done.path).arg(done.triangles), 5000);
    });
    resize(1200, 800);
}

MainWindow::~MainWindow() {
    cancelLoading();
    watcher_.waitForFinished();
    scanWatcher_.waitForFinished();
    surfaceWatcher_.waitForFinished();  // a surface being written is finished, not cut off
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu("&File");
    QAction* openDicom = file->addAction("Open &DICOM Folder...", this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(this, "Open DICOM folder");
        if (!dir.isEmpty()) browseFolder(dir);
    });
    openDicom->setShortcut(QKeySequence::Open);
    QAction* browse = file->addAction("&Series Browser...", this, [this] {
        if (current_.dicomFolder.empty()) {
            statusBar()->showMessage("The study shown was not opened from a DICOM folder", 5000);
            return;
        }
        browseFolder(QString::fromStdString(current_.dicomFolder));
    });
    browse->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_B));
    QAction* info = file->addAction("Study &Information...", this, [this] {
        if (!study_) return;
        auto* dialog = new StudyInfoDialog(*study_, this);
        dialog->setAttribute(Qt::WA_DeleteOnClose);
        dialog->open();
    });
    info->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_I));
    file->addAction("Open &Volume File...", this, [this] {
        const QString f = QFileDialog::getOpenFileName(
            this, "Open volume", {}, "Volumes (*.nii *.nii.gz *.nrrd *.nhdr *.mha *.mhd *.vti)");
        if (!f.isEmpty()) openStudy(StudyRequest{"", "", f.toStdString(), "", "", ""});
    });
    QMenu* samples = file->addMenu("Open &Sample");
    samples->addAction("&Head CT (skull phantom)", this,
                       [this] { openStudy(StudyRequest{"", "", "", "", "", "head"}); });
    samples->addAction("&Abdomen CT with organ labels", this,
                       [this] { openStudy(StudyRequest{"", "", "", "", "", "abdomen"}); });
    file->addSeparator();
    QAction* openSess = file->addAction("Open Sessio&n...", this, [this] {
        const QString f = QFileDialog::getOpenFileName(this, "Open session", {}, "ClearView sessions (*.json)");
        if (!f.isEmpty()) openSession(f);
    });
    openSess->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_O));
    QAction* saveSess = file->addAction("Save Sessi&on...", this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, "Save session", "clearview-session.json",
                                                       "ClearView sessions (*.json)");
        if (!f.isEmpty()) saveSession(f);
    });
    saveSess->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
    file->addSeparator();
    QAction* save = file->addAction("Export &Image...", this, &MainWindow::saveImage);
    save->setShortcut(QKeySequence::Save);
    file->addAction("Export DICOM Secondary &Capture...", this, &MainWindow::exportSecondaryCaptureDialog)
        ->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
    file->addAction("Export Segment Sur&face (STL)...", this, &MainWindow::exportSurfaceDialog);
    file->addSeparator();
    QAction* quit = file->addAction("&Quit", this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);

    QMenu* view = menuBar()->addMenu("&View");
    const std::pair<const char*, render::ViewDirection> views[] = {
        {"&Anterior", render::ViewDirection::Anterior}, {"&Posterior", render::ViewDirection::Posterior},
        {"&Left", render::ViewDirection::Left},         {"&Right", render::ViewDirection::Right},
        {"&Superior", render::ViewDirection::Superior}, {"&Inferior", render::ViewDirection::Inferior}};
    const char keys[] = {'A', 'P', 'L', 'R', 'S', 'I'};
    for (int i = 0; i < 6; ++i) {
        const render::ViewDirection dir = views[i].second;
        QAction* a = view->addAction(views[i].first, this, [this, dir] {
            updateSettings([dir](render::ViewSettings& s) { s.camera = render::CameraSettings{dir, 0, 0, 1}; });
        });
        a->setShortcut(QKeySequence(QChar(keys[i])));
    }
    QAction* reset = view->addAction("Rese&t View", this, [this] {
        updateSettings([](render::ViewSettings& s) { s.camera = render::CameraSettings{}; });
    });
    reset->setShortcut(QKeySequence(Qt::Key_Home));
    view->addAction("Zoom &In", this, [this] {
        updateSettings([](render::ViewSettings& s) { s.camera.zoom = std::min(s.camera.zoom * 1.25, 20.0); });
    })->setShortcut(QKeySequence::ZoomIn);
    view->addAction("Zoom &Out", this, [this] {
        updateSettings([](render::ViewSettings& s) { s.camera.zoom = std::max(s.camera.zoom / 1.25, 0.05); });
    })->setShortcut(QKeySequence::ZoomOut);
    QAction* pin = view->addAction("&Pin the Hotspot", this, [this] {
        viewport_->setHotspotPinned(!viewport_->hotspotPinned());
        statusBar()->showMessage(viewport_->hotspotPinned() ? "Hotspot pinned" : "Hotspot follows the mouse", 3000);
    });
    pin->setShortcut(QKeySequence(Qt::Key_Space));
    QMenu* wl = view->addMenu("Slice &Window/Level");
    for (std::size_t i = 0; i < windowLevelPresets().size(); ++i) {
        const WindowLevel& p = windowLevelPresets()[i];
        wl->addAction(QString("%1 (%2/%3)").arg(p.name).arg(p.window).arg(p.level), this, [this, i] {
            if (auto* box = findChild<QComboBox*>("windowLevel")) box->setCurrentIndex(int(i));
        })->setShortcut(QKeySequence(QChar('1' + int(i))));
    }
    view->addSeparator();
    QMenu* presets = view->addMenu("Pr&esets");
    for (const PresetInfo& p : builtInPresets()) {
        const QString id = QString::fromStdString(p.id);
        presets->addAction(QString::fromStdString(p.name), this, [this, id] { applyPreset(id); });
    }
    presets->addSeparator();
    presets->addAction("Load Preset...", this, [this] {
        const QString f = QFileDialog::getOpenFileName(this, "Load preset", {}, "ClearView presets (*.json)");
        if (!f.isEmpty()) applyPreset(f);
    });
    presets->addAction("Save View as Preset...", this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, "Save preset", "my-preset.json", "ClearView presets (*.json)");
        if (f.isEmpty()) return;
        try {
            const std::string name = QFileInfo(f).baseName().toStdString();
            writeOutput(f.toStdString(), protectedInputs(), true,
                        [&](const std::string& tmp) { savePreset(tmp, name, viewport_->settings(), true); });
            statusBar()->showMessage("Saved " + f, 5000);
        } catch (const std::exception& e) {
            showError("Cannot save the preset", QString::fromStdString(e.what()));
        }
    });
    view->addSeparator();
    QAction* ruler = view->addAction("&Ruler (click two surface points)", this,
                                     [this](bool on) { viewport_->setRulerMode(on); });
    ruler->setCheckable(true);
    ruler->setShortcut(QKeySequence(Qt::Key_M));
    connect(viewport_, &Viewport::rulerMeasured, this,
            [this](double mm) { statusBar()->showMessage(QString("Ruler: %1 mm").arg(mm, 0, 'f', 1), 20000); });
    view->addAction("&Closest Approach (a segment to the skin or to another segment)...", this,
                    &MainWindow::closestApproachDialog)
        ->setShortcut(QKeySequence(Qt::Key_C));
    QAction* debug = view->addAction("Cycle &Debug Texture (positions, normals, curvature, importance)", this, [this] {
        updateSettings([](render::ViewSettings& s) { s.debugView = render::DebugView((int(s.debugView) + 1) % 5); });
        static const char* names[] = {"off", "positions", "normals", "curvature", "importance"};
        statusBar()->showMessage(QString("Debug texture: ") + names[int(viewport_->settings().debugView)], 4000);
    });
    debug->setShortcut(QKeySequence(Qt::Key_D));
    QAction* debugLayer = view->addAction("Debug Texture of the &Next Layer", this, [this] {
        updateSettings([](render::ViewSettings& s) {
            s.debugLayer = s.layers.empty() ? 0 : (s.debugLayer + 1) % int(s.layers.size());
        });
    });
    debugLayer->setShortcut(QKeySequence(Qt::SHIFT | Qt::Key_D));

    // The frequent ones once more, one click away.
    QToolBar* bar = addToolBar("Main");
    bar->setObjectName("mainToolBar");
    bar->setMovable(false);
    for (QAction* a : {openDicom, browse, info, save}) bar->addAction(a);
    bar->addSeparator();
    for (QAction* a : {reset, ruler, pin}) bar->addAction(a);
}

void MainWindow::buildSliceViews() {
    auto* dock = new QDockWidget("Slices", this);
    dock->setObjectName("slicesDock");
    auto* panel = new QWidget(dock);
    auto* layout = new QVBoxLayout(panel);
    auto* row = new QHBoxLayout;
    auto* wl = new QComboBox(panel);
    wl->setObjectName("windowLevel");
    for (const WindowLevel& p : windowLevelPresets())
        wl->addItem(QString("%1  %2/%3").arg(p.name).arg(p.window).arg(p.level));
    row->addWidget(new QLabel("Window/level (HU):", panel));
    row->addWidget(wl);
    row->addWidget(new QLabel("click: set the focus point · wheel: next slice · right-drag: window/level", panel));
    row->addStretch();
    layout->addLayout(row);
    auto* views = new QHBoxLayout;
    for (SliceOrientation o : {SliceOrientation::Axial, SliceOrientation::Coronal, SliceOrientation::Sagittal}) {
        auto* v = new SliceView(o, panel);
        slices_.push_back(v);
        views->addWidget(v);
        connect(v, &SliceView::focusPicked, this, [this](const Vec3& lps) {
            // The 3D hotspot goes there and stays (pinned) until the user moves it again.
            viewport_->setHotspotPinned(true);
            updateSettings([lps](render::ViewSettings& s) {
                s.hasFocusPoint = true;
                s.focusPoint = lps;
            });
        });
        connect(v, &SliceView::windowLevelChanged, this, [this, v](double w, double l) {
            for (SliceView* other : slices_)
                if (other != v) other->setWindowLevel(w, l);
        });
    }
    layout->addLayout(views, 1);
    connect(wl, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (i < 0) return;
        const WindowLevel& p = windowLevelPresets()[std::size_t(i)];
        for (SliceView* v : slices_) v->setWindowLevel(p.window, p.level);
    });
    dock->setWidget(panel);
    addDockWidget(Qt::BottomDockWidgetArea, dock);
}

void MainWindow::buildControls() {
    auto* dock = new QDockWidget("Hotspot", this);
    dock->setObjectName("hotspotDock");
    auto* panel = new QWidget(dock);
    auto* form = new QFormLayout(panel);

    radius_ = new QSlider(Qt::Horizontal, panel);
    radius_->setObjectName("radiusSlider");
    radius_->setRange(2, 300);
    radiusLabel_ = new QLabel(panel);
    auto* radiusRow = new QHBoxLayout;
    radiusRow->addWidget(radius_);
    radiusRow->addWidget(radiusLabel_);
    form->addRow("Radius", radiusRow);
    connect(radius_, &QSlider::valueChanged, this, [this](int v) {
        if (!syncing_) updateSettings([v](render::ViewSettings& s) { s.radiusMm = v; });
    });

    weight_ = new QSlider(Qt::Horizontal, panel);
    weight_->setObjectName("weightSlider");
    weight_->setRange(0, 400);  // context weight w x 100
    weightLabel_ = new QLabel(panel);
    auto* weightRow = new QHBoxLayout;
    weightRow->addWidget(weight_);
    weightRow->addWidget(weightLabel_);
    form->addRow("Context weight", weightRow);
    connect(weight_, &QSlider::valueChanged, this, [this](int v) {
        if (!syncing_) updateSettings([v](render::ViewSettings& s) { s.contextWeight = v / 100.0; });
    });

    importance_ = new QComboBox(panel);
    importance_->addItems({"Curvature", "Distance to focus", "View distance"});
    form->addRow("Importance", importance_);
    connect(importance_, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (!syncing_)
            updateSettings([i](render::ViewSettings& s) { s.importance = render::ImportanceMode(i); });
    });

    distanceScale_ = new QSlider(Qt::Horizontal, panel);
    distanceScale_->setObjectName("distanceScaleSlider");
    distanceScale_->setRange(1, 100);  // delta in mm
    distanceScaleLabel_ = new QLabel(panel);
    auto* distanceRow = new QHBoxLayout;
    distanceRow->addWidget(distanceScale_);
    distanceRow->addWidget(distanceScaleLabel_);
    form->addRow("Distance scale", distanceRow);
    connect(distanceScale_, &QSlider::valueChanged, this, [this](int v) {
        if (!syncing_) updateSettings([v](render::ViewSettings& s) { s.distanceScaleMm = v; });
    });
    shape_ = new QComboBox(panel);
    shape_->setObjectName("hotspotShape");
    shape_->addItems({"Sphere", "Lens (see-through tube)"});
    form->addRow("Shape", shape_);
    connect(shape_, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (!syncing_) updateSettings([i](render::ViewSettings& s) { s.hotspotShape = render::HotspotShape(i); });
    });

    // Where the hotspot goes under the cursor: at most this deep behind the skin, or (the
    // paper's rule) on the first focus surface however deep.
    focusDepth_ = new QSlider(Qt::Horizontal, panel);
    focusDepth_->setObjectName("focusDepthSlider");
    focusDepth_->setRange(0, 100);  // mm
    focusDepthOff_ = new QCheckBox("Paper's rule", panel);
    focusDepthOff_->setObjectName("focusDepthOff");
    focusDepthOff_->setToolTip("The hotspot on the first focus surface under the cursor, however deep");
    focusDepthLabel_ = new QLabel(panel);
    auto* depthRow = new QHBoxLayout;
    depthRow->addWidget(focusDepth_);
    depthRow->addWidget(focusDepthLabel_);
    depthRow->addWidget(focusDepthOff_);
    form->addRow("Focus depth", depthRow);
    auto applyDepth = [this] {
        if (syncing_) return;
        const bool off = focusDepthOff_->isChecked();
        const double mm = focusDepth_->value();
        updateSettings([off, mm](render::ViewSettings& s) {
            s.focusDepthMm = off ? std::nullopt : std::optional<double>(mm);
        });
    };
    connect(focusDepth_, &QSlider::valueChanged, this, applyDepth);
    connect(focusDepthOff_, &QCheckBox::toggled, this, applyDepth);

    maxProximity_ = new QSlider(Qt::Horizontal, panel);
    maxProximity_->setObjectName("maxProximitySlider");
    maxProximity_->setRange(10, 300);  // mm
    maxProximityLabel_ = new QLabel(panel);
    auto* reachRow = new QHBoxLayout;
    reachRow->addWidget(maxProximity_);
    reachRow->addWidget(maxProximityLabel_);
    form->addRow("Proximity reach", reachRow);
    maxProximity_->setToolTip("How far distance importance looks for a focus surface");
    connect(maxProximity_, &QSlider::valueChanged, this, [this](int v) {
        if (!syncing_) updateSettings([v](render::ViewSettings& s) { s.maxProximityMm = v; });
    });

    border_ = new QSlider(Qt::Horizontal, panel);
    border_->setObjectName("borderSlider");
    border_->setRange(0, 100);  // border strength x 100
    form->addRow("Border", border_);
    connect(border_, &QSlider::valueChanged, this, [this](int v) {
        if (!syncing_) updateSettings([v](render::ViewSettings& s) { s.border = v / 100.0; });
    });

    dock->setWidget(panel);
    addDockWidget(Qt::RightDockWidgetArea, dock);

    auto* layersDock = new QDockWidget("Layers", this);
    layersDock->setObjectName("layersDock");
    layers_ = new LayersPanel(layersDock);
    layersDock->setWidget(layers_);
    addDockWidget(Qt::RightDockWidgetArea, layersDock);
    layers_->setLayers(viewport_->settings().layers);
    connect(layers_, &LayersPanel::layersChanged, this, [this](const std::vector<render::Layer>& layers) {
        updateSettings([&](render::ViewSettings& s) { s.layers = layers; });
    });

    auto* cropDock = new QDockWidget("Cropping", this);
    cropDock->setObjectName("cropDock");
    crop_ = new CropPanel(cropDock);
    cropDock->setWidget(crop_);
    addDockWidget(Qt::RightDockWidgetArea, cropDock);
    tabifyDockWidget(dock, cropDock);
    dock->raise();
    connect(crop_, &CropPanel::settingsEdited, this, &MainWindow::updateSettings);
    connect(crop_, &CropPanel::removeTableRequested, this, [this](bool on) {
        if (!study_ || current_.removeTable == on) return;
        StudyRequest request = current_;
        request.removeTable = on;
        pendingView_ = viewport_->settings();  // reloaded with the view as the user left it
        openStudy(request);
    });

    cursorLabel_ = new QLabel(this);
    statusBar()->addWidget(cursorLabel_, 1);
    proximityLabel_ = new QLabel(this);
    proximityLabel_->setObjectName("hotspotProximity");
    statusBar()->addPermanentWidget(proximityLabel_);
    progress_ = new QProgressBar(this);
    progress_->setRange(0, 100);
    progress_->setMaximumWidth(220);
    progress_->hide();
    cancel_ = new QPushButton("Cancel", this);
    cancel_->hide();
    connect(cancel_, &QPushButton::clicked, this, &MainWindow::cancelLoading);
    statusBar()->addPermanentWidget(progress_);
    statusBar()->addPermanentWidget(cancel_);
    syncControls(viewport_->settings());
}

void MainWindow::syncControls(const render::ViewSettings& s) {
    syncing_ = true;
    radius_->setValue(int(std::lround(s.radiusMm)));
    radiusLabel_->setText(QString("%1 mm").arg(s.radiusMm, 0, 'f', 0));
    weight_->setValue(int(std::lround(s.contextWeight * 100)));
    weightLabel_->setText(QString::number(s.contextWeight, 'f', 2));
    importance_->setCurrentIndex(int(s.importance));
    distanceScale_->setValue(int(std::lround(s.distanceScaleMm)));
    distanceScaleLabel_->setText(QString("%1 mm").arg(s.distanceScaleMm, 0, 'f', 0));
    border_->setValue(int(std::lround(s.border * 100)));
    shape_->setCurrentIndex(int(s.hotspotShape));
    focusDepthOff_->setChecked(!s.focusDepthMm);
    focusDepth_->setEnabled(bool(s.focusDepthMm));
    if (s.focusDepthMm) focusDepth_->setValue(int(std::lround(*s.focusDepthMm)));
    focusDepthLabel_->setText(s.focusDepthMm ? QString("%1 mm").arg(*s.focusDepthMm, 0, 'f', 0) : QString("off"));
    maxProximity_->setValue(int(std::lround(s.maxProximityMm)));
    maxProximityLabel_->setText(QString("%1 mm").arg(s.maxProximityMm, 0, 'f', 0));
    crop_->setSettings(s);
    syncing_ = false;
    // The slices follow the 3D focus point.
    if (s.hasFocusPoint && (!slicesAt_ || !(*slicesAt_ == s.focusPoint))) {
        slicesAt_ = s.focusPoint;
        for (SliceView* v : slices_) v->setFocusPoint(s.focusPoint);
    }
}

void MainWindow::updateSettings(const std::function<void(render::ViewSettings&)>& change) {
    render::ViewSettings s = viewport_->settings();
    change(s);
    viewport_->setSettings(s);
}

void MainWindow::startProgress(const QString& what) {
    cancelLoading();
    watcher_.waitForFinished();
    scanWatcher_.waitForFinished();
    cancelFlag_ = std::make_shared<std::atomic<bool>>(false);
    progress_->setValue(0);
    progress_->show();
    cancel_->show();
    statusBar()->showMessage(what);
}

void MainWindow::browseFolder(const QString& folder) {
    startProgress("Scanning " + folder + "...");
    scanFolder_ = folder;
    scanWatcher_.setFuture(QtConcurrent::run([folder, progress = workerProgress()]() {
        ScanResult result;
        try {
            result.scan = io::scanDicomFolder(folder.toStdString(), progress);
        } catch (const Cancelled&) {
            result.cancelled = true;
        } catch (const std::exception& e) {
            result.error = QString::fromStdString(e.what());
        }
        return result;
    }));
}

io::Progress MainWindow::workerProgress() const {
    // Called on the worker: the bar is updated on the UI thread; Cancel sets the flag.
    auto flag = cancelFlag_;
    QPointer<QProgressBar> bar = progress_;
    return [flag, bar](double f) {
        QMetaObject::invokeMethod(bar, [bar, f] { if (bar) bar->setValue(int(f * 100)); }, Qt::QueuedConnection);
        return !flag->load();
    };
}

void MainWindow::stopProgress() {
    progress_->hide();
    cancel_->hide();
    statusBar()->clearMessage();
}

void MainWindow::onScanFinished() {
    stopProgress();
    const ScanResult result = scanWatcher_.result();
    if (result.cancelled) {
        statusBar()->showMessage("Scanning cancelled", 4000);
        return;
    }
    if (!result.error.isEmpty()) {
        showError("Cannot open the folder", result.error);
        emit loadFailed(lastError_);
        return;
    }
    int images = 0;
    for (const io::SeriesEntry& e : result.scan.series) images += e.images ? 1 : 0;
    if (images == 0) {
        const std::string notice = result.scan.notice(scanFolder_.toStdString());
        showError("Cannot open the folder", scanFolder_ + ": no DICOM image series found in this folder" +
                                               (notice.empty() ? QString() : "\n" + QString::fromStdString(notice)));
        emit loadFailed(lastError_);
        return;
    }
    if (images == 1) {
        openStudy(StudyRequest{scanFolder_.toStdString(), "", "", "", "", ""});
        return;
    }
    if (browser_) browser_->deleteLater();
    browser_ = new SeriesBrowser(scanFolder_, result.scan, this);
    connect(browser_, &SeriesBrowser::seriesChosen, this, [this](const QString& folder, const QString& selector) {
        openStudy(StudyRequest{folder.toStdString(), selector.toStdString(), "", "", "", ""});
    });
    connect(browser_, &SeriesBrowser::segmentationChosen, this, [this](const QString& folder, const QString& seg) {
        openStudy(StudyRequest{folder.toStdString(), "", "", seg.toStdString(), "", ""});
    });
    browser_->open();
    emit seriesListed();
}

void MainWindow::openStudy(const StudyRequest& request) {
    startProgress("Loading...");
    pending_ = request;
    const seg::VolumeLimits limits = viewport_->volumeLimits();
    watcher_.setFuture(QtConcurrent::run([request, limits, progress = workerProgress()]() {
        LoadResult result;
        try {
            result.study = std::make_shared<Study>(loadStudy(request, progress, limits));
        } catch (const Cancelled&) {
            result.cancelled = true;
        } catch (const std::exception& e) {
            result.error = QString::fromStdString(e.what());
        }
        return result;
    }));
}

ProtectedPaths MainWindow::protectedInputs() const { return protectedInputs(viewport_->settings()); }

ProtectedPaths MainWindow::protectedInputs(const render::ViewSettings& view) const {
    std::vector<ProtectedPath> more;
    if (!openedSession_.empty()) more.push_back({openedSession_, "the session file"});
    return runInputs(current_, study_.get(), view, more);
}

void MainWindow::openSession(const QString& path) {
    try {
        const Session s = readSession(path.toStdString());
        openedSession_ = path.toStdString();  // never written over by an export of this view
        pendingView_ = s.view;
        for (SliceView* v : slices_) v->setWindowLevel(s.sliceWindow, s.sliceLevel);
        openStudy(s.study);
    } catch (const std::exception& e) {
        showError("Cannot open the session", QString::fromStdString(e.what()));
        emit loadFailed(lastError_);
    }
}

bool MainWindow::saveSession(const QString& path) {
    Session s;
    s.study = current_;
    s.view = viewport_->settings();
    s.width = int(viewport_->width() * viewport_->devicePixelRatioF());
    s.height = int(viewport_->height() * viewport_->devicePixelRatioF());
    if (!slices_.empty()) {
        s.sliceWindow = slices_.front()->window();
        s.sliceLevel = slices_.front()->level();
    }
    try {
        // The file dialog has already asked before replacing a file.
        writeOutput(path.toStdString(), protectedInputs(s.view), true,
                    [&](const std::string& tmp) { writeSession(tmp, s, true); });
        statusBar()->showMessage("Saved " + path, 5000);
        return true;
    } catch (const std::exception& e) {
        showError("Cannot save the session", QString::fromStdString(e.what()));
        return false;
    }
}

bool MainWindow::isLoading() const { return watcher_.isRunning() || scanWatcher_.isRunning(); }

void MainWindow::cancelLoading() {
    if (cancelFlag_) cancelFlag_->store(true);
}

void MainWindow::onLoadFinished() {
    stopProgress();
    const LoadResult result = watcher_.result();
    if (result.cancelled) {
        pendingView_.reset();
        statusBar()->showMessage("Loading cancelled", 4000);
        return;
    }
    if (!result.study) {
        pendingView_.reset();
        showError("Cannot open the study", result.error);
        emit loadFailed(lastError_);
        return;
    }
    const std::shared_ptr<Study> loaded = result.study;
    layers_->setStudy(nullptr);  // it points into the study being replaced
    study_ = loaded;
    current_ = pending_;
    const bool fresh = !pendingView_;
    render::ViewSettings s = render::skinBonePreset();
    if (fresh) {  // else the view asked for (a session, a reload) stands as it is
        s.radiusMm = defaultRadiusMm(study_->volume);
        fitIsoFocusToStudy(s, study_->volume);
    } else {
        s = *std::exchange(pendingView_, std::nullopt);
    }
    viewport_->setStudy(study_);
    slicesAt_.reset();
    for (SliceView* v : slices_) v->setStudy(study_);
    viewport_->setSettings(s);
    if (fresh) viewport_->measureDistanceScaleOnNextFrame();
    layers_->setStudy(study_.get());
    layers_->setLayers(s.layers);
    const StudyInfo& info = study_->volume.study;
    const QString what = QString::fromStdString(
        info.seriesDescription.empty() ? info.sourcePath : info.seriesDescription);
    setWindowTitle(QString("ClearView - %1").arg(what));
    QString notes;
    for (const std::string& n : study_->notices) notes += QString::fromStdString(n) + "  ";
    if (!notes.isEmpty()) statusBar()->showMessage(notes, 15000);
    emit studyLoaded();
}

void MainWindow::showError(const QString& title, const QString& message) {
    lastError_ = message;
    auto* box = new QMessageBox(QMessageBox::Critical, title, message, QMessageBox::Ok, this);
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();  // window-modal, does not block the event loop
}

bool MainWindow::exportImage(const QString& path, int width, int height, bool transparent,
                             const AnnotationOptions& annotations) {
    try {
        // The file dialog has already asked before replacing a file.
        const ProtectedPaths inputs = protectedInputs();
        checkOutputPath(path.toStdString(), inputs, true);
        render::RgbaImage image = viewport_->renderImage(width, height, transparent);
        if (study_ && (annotations.orientation || annotations.scaleBar || annotations.patientId)) {
            const render::ViewSettings& s = viewport_->settings();
            burnAnnotations(image, render::makeCamera(s.camera, study_->volume.grid, width, height), s, study_->volume,
                            annotations);
        }
        writeOutput(path.toStdString(), inputs, true, [&](const std::string& tmp) { render::writePng(tmp, image); });
        statusBar()->showMessage("Saved " + path, 5000);
        return true;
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
    for (QSpinBox* b : {w, h}) b->setRange(16, 16384);
    w->setValue(int(viewport_->width() * viewport_->devicePixelRatioF()) * 2);
    h->setValue(int(viewport_->height() * viewport_->devicePixelRatioF()) * 2);
    w->setSuffix(" px");
    h->setSuffix(" px");
    auto* transparent = new QCheckBox("Transparent background", &dialog);
    auto* annotate = new QCheckBox("Burn in orientation letters and a scale bar", &dialog);
    annotate->setChecked(true);
    auto* patient = new QCheckBox("Burn in the patient ID", &dialog);  // patient data: off unless asked
    form->addRow("Width", w);
    form->addRow("Height", h);
    form->addRow(transparent);
    form->addRow(annotate);
    form->addRow(patient);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() != QDialog::Accepted) return;
    const QString path = QFileDialog::getSaveFileName(this, "Export image", "clearview.png", "PNG (*.png)");
    if (!path.isEmpty())
        exportImage(path, w->value(), h->value(), transparent->isChecked(),
                    {annotate->isChecked(), annotate->isChecked(), patient->isChecked()});
}

bool MainWindow::applyPreset(const QString& idOrPath) {
    if (!study_) return false;
    try {
        const render::ViewSettings s = cv::app::applyPreset(idOrPath.toStdString(), *study_, viewport_->settings());
        viewport_->setSettings(s);
        layers_->setLayers(s.layers);
        return true;
    } catch (const std::exception& e) {
        showError("Cannot apply the preset", QString::fromStdString(e.what()));
        return false;
    }
}

bool MainWindow::exportSurface(const QString& path) {
    const auto& layers = viewport_->settings().layers;
    int chosen = layers_->selectedLayer();
    if (chosen >= 0 && layers[std::size_t(chosen)].source != render::LayerSource::Segment) chosen = -1;
    for (int i = 0; i < int(layers.size()) && chosen < 0; ++i)
        if (layers[std::size_t(i)].source == render::LayerSource::Segment) chosen = i;
    try {
        if (isExportingSurface()) throw Error("a surface is still being written; try again when it is saved");
        if (!study_ || !study_->labels || chosen < 0)
            throw Error("no segment layer to export: tick a segment in the list first");
        checkOutputPath(path.toStdString(), protectedInputs(), true);
    } catch (const std::exception& e) {
        showError("Cannot export the surface", QString::fromStdString(e.what()));
        return false;
    }
    // The surface of a large organ takes a second or more: the window stays responsive. The
    // worker holds the study, so opening another meanwhile is safe; the file appears whole or not.
    statusBar()->showMessage("Exporting the surface to " + path + "...");
    surfaceWatcher_.setFuture(
        QtConcurrent::run([study = study_, segments = layers[std::size_t(chosen)].segments, path,
                           inputs = protectedInputs()]() {
            SurfaceExport out;
            out.path = path;
            try {
                writeOutput(path.toStdString(), inputs, true, [&](const std::string& tmp) {
                    out.triangles = io::writeSurfaceStl(tmp, seg::smoothedIndicator(*study->labels, segments), true);
                });
            } catch (const std::exception& e) {
                out.error = QString::fromStdString(e.what());
            }
            return out;
        }));
    return true;
}

namespace {

// The outcome of a closest approach worked out on a worker thread.
struct ClosestOutcome {
    std::optional<ClosestApproach> closest;
    QString error;
};

}  // namespace

bool MainWindow::showClosestApproach(const std::vector<std::string>& segments) {
    if (!study_ || segments.empty()) {
        showError("Closest approach", "Open a study with segments (a label map) first.");
        return false;
    }
    std::shared_ptr<const Study> study = study_;
    const render::ViewSettings settings = viewport_->settings();
    statusBar()->showMessage("Finding where " + QString::fromStdString(segments.front()) + " comes closest...");
    auto* watcher = new QFutureWatcher<ClosestOutcome>(this);
    connect(watcher, &QFutureWatcher<ClosestOutcome>::finished, this, [this, watcher, study] {
        const ClosestOutcome r = watcher->result();
        watcher->deleteLater();
        if (study != study_) return;  // another study was opened meanwhile
        statusBar()->clearMessage();
        if (!r.closest) {
            showError("Cannot find the closest approach", r.error);
            return;
        }
        const ClosestApproach& c = *r.closest;
        viewport_->showClosestApproach(c);
        auto at = [](const Vec3& p) {
            return QString("L %1 P %2 S %3").arg(p.x, 0, 'f', 1).arg(p.y, 0, 'f', 1).arg(p.z, 0, 'f', 1);
        };
        statusBar()->showMessage(QString("Closest approach: %1 to %2 %3 mm (%4 and %5); the hotspot is pinned there")
                                     .arg(QString::fromStdString(c.nameA), QString::fromStdString(c.nameB))
                                     .arg(c.distanceMm, 0, 'f', 1)
                                     .arg(at(c.lpsA), at(c.lpsB)),
                                 60000);
    });
    watcher->setFuture(QtConcurrent::run([study, settings, segments] {
        ClosestOutcome r;
        try {
            r.closest = app::closestApproach(*study, settings, segments);
        } catch (const std::exception& e) {
            r.error = QString::fromStdString(e.what());
        }
        return r;
    }));
    return true;
}

void MainWindow::closestApproachDialog() {
    if (!study_ || !study_->labels || study_->labels->segments.empty()) {
        showError("Closest approach", "The closest approach is measured from a segment: open a study with a label map first.");
        return;
    }
    QDialog dialog(this);
    dialog.setWindowTitle("Closest Approach");
    auto* form = new QFormLayout(&dialog);
    auto* from = new QComboBox(&dialog);
    auto* to = new QComboBox(&dialog);
    const render::ViewSettings& s = viewport_->settings();
    for (const render::Layer& l : s.layers)
        if (l.visible && l.role == render::LayerRole::Context &&
            (l.source == render::LayerSource::Iso || l.source == render::LayerSource::Segment)) {
            to->addItem(QString("the context surface (%1)").arg(QString::fromStdString(l.spec())), QString());
            break;
        }
    for (const Segment& segment : study_->labels->segments) {
        const QString name = QString::fromStdString(segment.name);
        from->addItem(name, name);
        to->addItem(name, name);
    }
    for (const render::Layer& l : s.layers)  // the first focus segment to start with
        if (l.role == render::LayerRole::Focus && l.source == render::LayerSource::Segment) {
            const QString name = QString::fromStdString(l.name);
            if (from->findData(name) < 0) from->insertItem(0, name, name);
            from->setCurrentIndex(from->findData(name));
            break;
        }
    form->addRow("Segment", from);
    form->addRow("comes closest to", to);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    form->addRow(buttons);
    if (dialog.exec() != QDialog::Accepted) return;
    std::vector<std::string> names{from->currentData().toString().toStdString()};
    if (const QString other = to->currentData().toString(); !other.isEmpty()) names.push_back(other.toStdString());
    showClosestApproach(names);
}

void MainWindow::exportSurfaceDialog() {
    const QString path = QFileDialog::getSaveFileName(this, "Export segment surface", "segment.stl", "STL (*.stl)");
    if (!path.isEmpty()) exportSurface(path);
}

void MainWindow::exportSecondaryCaptureDialog() {
    if (!study_) return;
    const QString path = QFileDialog::getSaveFileName(this, "Export DICOM Secondary Capture", "clearview.dcm",
                                                      "DICOM (*.dcm)");
    if (!path.isEmpty()) exportSecondaryCapture(path);
}

bool MainWindow::exportSecondaryCapture(const QString& path) {
    if (!study_) return false;
    try {
        const ProtectedPaths inputs = protectedInputs();
        checkOutputPath(path.toStdString(), inputs, true);  // the dialog has asked
        const int w = int(viewport_->width() * viewport_->devicePixelRatioF());
        const int h = int(viewport_->height() * viewport_->devicePixelRatioF());
        const render::RgbaImage image = viewport_->renderImage(w, h, false);
        writeOutput(path.toStdString(), inputs, true, [&](const std::string& tmp) {
            app::exportSecondaryCapture(tmp, image, *study_, viewport_->settings().background, true);
        });
        statusBar()->showMessage("Saved " + path, 5000);
        return true;
    } catch (const std::exception& e) {
        showError("Cannot export the Secondary Capture", QString::fromStdString(e.what()));
        return false;
    }
}

}  // namespace cv::app
