// The window's menu bar and toolbar: File (open, sessions, exports), View (directions, zoom,
// the hotspot, slice window/level, presets, ruler, closest approach, debug textures).
#include <QAction>
#include <QFileDialog>
#include <QInputDialog>
#include <QMenuBar>
#include <QStatusBar>
#include <QToolBar>

#include "app/common/Presets.h"
#include "app/common/SlicePlane.h"
#include "app/gui/ArchiveController.h"
#include "app/gui/CameraControl.h"
#include "app/gui/ExportsController.h"
#include "app/gui/MainWindow.h"
#include "app/gui/MeasurementStore.h"
#include "app/gui/SegmentsController.h"
#include "app/gui/SettingWidgets.h"
#include "app/gui/SliceDock.h"
#include "app/gui/SliceViewsController.h"
#include "app/gui/StudyInfo.h"
#include "app/gui/Viewport.h"

namespace clearview::app {

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu("&File");
    QAction* openDicom = file->addAction("Open &DICOM Folder...", this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(this, "Open DICOM folder");
        if (!dir.isEmpty())
            browseFolder(dir);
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
    archive_->addMenuActions(file);
    QAction* info = file->addAction("Study &Information...", this, [this] {
        if (!study_)
            return;
        auto* dialog = new StudyInfoDialog(*study_, this);
        dialog->setAttribute(Qt::WA_DeleteOnClose);
        dialog->open();
    });
    info->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_I));
    file->addAction("Open &Volume File...", this, [this] {
        const QString f = QFileDialog::getOpenFileName(
            this, "Open volume", {}, "Volumes (*.nii *.nii.gz *.nrrd *.nhdr *.mha *.mhd *.vti)");
        if (!f.isEmpty())
            openStudy(StudyRequest{"", "", f.toStdString(), "", "", ""});
    });
    segments_->addFileActions(file);
    QMenu* samples = file->addMenu("Open Sam&ple");
    samples->addAction("&Head CT (skull phantom)", this, [this] {
        openStudy(StudyRequest{"", "", "", "", "", "head"});
    });
    samples->addAction("&Abdomen CT with organ labels", this, [this] {
        openStudy(StudyRequest{"", "", "", "", "", "abdomen"});
    });
    buildRecentMenu(file);
    file->addSeparator();
    QAction* openSess = file->addAction("Open Sessio&n...", this, [this] {
        const QString f =
            QFileDialog::getOpenFileName(this, "Open session", {}, "ClearView sessions (*.json)");
        if (!f.isEmpty())
            openSession(f);
    });
    openSess->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_O));
    QAction* saveSess = file->addAction("Save Sessi&on...", this, [this] {
        const QString f = QFileDialog::getSaveFileName(
            this, "Save session", "clearview-session.json", "ClearView sessions (*.json)");
        if (!f.isEmpty())
            saveSession(f);
    });
    saveSess->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
    file->addSeparator();
    QAction* save =
        file->addAction("E&xport Image...", exports_.get(), &ExportsController::imageDialog);
    save->setShortcut(QKeySequence::Save);
    file->addAction("Export DICOM Secondary &Capture...", exports_.get(),
                    &ExportsController::secondaryCaptureDialog)
        ->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
    // No Alt letter: every one of its letters belongs to another File entry already.
    file->addAction("Export Segmentation as DICOM-SEG...", segments_.get(),
                    &SegmentsController::exportSegmentationDialog);
    file->addAction("Export &Movie...", exports_.get(), &ExportsController::movieDialog);
    file->addAction("Send &Last Capture to Archive...", archive_.get(),
                    &ArchiveController::sendLastCaptureDialog);
    file->addAction("Export Segment Sur&face (STL)...", exports_.get(),
                    &ExportsController::surfaceDialog);
    file->addAction("Export Slice Vie&w (PNG, measurements as CSV)...", sliceViews_.get(),
                    &SliceViewsController::exportSliceViewDialog);
    file->addSeparator();
    QAction* quit = file->addAction("&Quit", this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);

    segments_->addEditMenu();
    QMenu* view = menuBar()->addMenu("&View");
    const std::pair<const char*, render::ViewDirection> views[] = {
        {"&Anterior", render::ViewDirection::Anterior},
        {"&Posterior", render::ViewDirection::Posterior},
        {"&Left", render::ViewDirection::Left},
        {"&Right", render::ViewDirection::Right},
        {"&Superior", render::ViewDirection::Superior},
        {"&Inferior", render::ViewDirection::Inferior}};
    const char keys[] = {'A', 'P', 'L', 'R', 'S', 'I'};
    for (int i = 0; i < 6; ++i) {
        const render::ViewDirection dir = views[i].second;
        QAction* a = view->addAction(views[i].first, this, [this, dir] {
            updateSettings([dir](render::ViewSettings& s) {
                s.camera = render::CameraSettings{dir, 0, 0, 1};
            });
        });
        a->setShortcut(QKeySequence(QChar(keys[i])));
    }
    QAction* reset = view->addAction("Reset &View", this, [this] {
        updateSettings([](render::ViewSettings& s) { s.camera = render::CameraSettings{}; });
    });
    reset->setShortcut(QKeySequence(Qt::Key_Home));
    view->addAction("Zoo&m In", this,
                    [this] {
                        updateSettings([](render::ViewSettings& s) {
                            s.camera.zoom = zoomedBy(s.camera.zoom, 1.25);
                        });
                    })
        ->setShortcut(QKeySequence::ZoomIn);
    view->addAction("Zoom &Out", this,
                    [this] {
                        updateSettings([](render::ViewSettings& s) {
                            s.camera.zoom = zoomedBy(s.camera.zoom, 1 / 1.25);
                        });
                    })
        ->setShortcut(QKeySequence::ZoomOut);
    QAction* pin = view->addAction("Pin the &Hotspot", this, [this] {
        viewport_->setHotspotPinned(!viewport_->hotspotPinned());
        statusBar()->showMessage(
            viewport_->hotspotPinned() ? "Hotspot pinned" : "Hotspot follows the mouse", 3000);
    });
    pin->setShortcut(QKeySequence(Qt::Key_Space));
    view->addAction("&Frame Rate While Moving...", this, [this] {
        // The session's "target_fps": a drag renders fewer rays to hold it (Viewport.h).
        const SettingRange& r = settingRange(Setting::TargetFps);
        bool ok = false;
        const double fps = QInputDialog::getDouble(this, "Frame Rate While Moving",
                                                   panelLabel(Setting::TargetFps) + ":",
                                                   viewport_->targetFps(), r.min, r.max, 0, &ok);
        if (ok)
            viewport_->setTargetFps(fps);
    });
    QMenu* wl = view->addMenu("Slice &Window/Level");
    for (std::size_t i = 0; i < windowLevelPresets().size(); ++i) {
        const WindowLevel& p = windowLevelPresets()[i];
        wl->addAction(QString("%1 (%2/%3)").arg(p.name).arg(p.window).arg(p.level), this,
                      [this, i] { slices_->choosePreset(int(i)); })
            ->setShortcut(QKeySequence(QChar('1' + int(i))));
    }
    sliceViews_->addViewActions(view);
    view->addSeparator();
    QMenu* presets = view->addMenu("Pr&esets");
    for (const PresetInfo& p : builtInPresets()) {
        const QString id = QString::fromStdString(p.id);
        // A menu text: a single & would mark a mnemonic ("Skin & Bone").
        presets->addAction(QString::fromStdString(p.name).replace('&', "&&"), this,
                           [this, id] { applyPreset(id); });
    }
    presets->addSeparator();
    presets->addAction("Load Preset...", this, [this] {
        const QString f =
            QFileDialog::getOpenFileName(this, "Load preset", {}, "ClearView presets (*.json)");
        if (!f.isEmpty())
            applyPreset(f);
    });
    presets->addAction("Save View as Preset...", this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, "Save preset", "my-preset.json",
                                                       "ClearView presets (*.json)");
        if (f.isEmpty())
            return;
        try {
            const std::string name = QFileInfo(f).baseName().toStdString();
            writeOutput(f.toStdString(), protectedInputs(), true, [&](const std::string& tmp) {
                savePreset(tmp, name, viewport_->settings(), true);
            });
            statusBar()->showMessage("Saved " + f, 5000);
        } catch (const std::exception& e) {
            showError("Cannot save the preset", QString::fromStdString(e.what()));
        }
    });
    view->addSeparator();
    QAction* ruler = view->addAction("R&uler (click two surface points)", this,
                                     [this](bool on) { viewport_->setRulerMode(on); });
    ruler->setCheckable(true);
    ruler->setShortcut(QKeySequence(Qt::Key_M));
    connect(viewport_, &Viewport::rulerMeasured, this, [this](double mm) {
        const double step = study_ ? distanceStepMm(study_->volume.grid) : 0.1;
        statusBar()->showMessage("Ruler: " + QString::fromStdString(distanceText(mm, step)), 20000);
        // Listed with the slice views' measurements, and in their CSV.
        const std::vector<Vec3>& ends = viewport_->rulerPoints();
        if (ends.size() == 2)
            slices_->measurements()->add(rulerMeasurement(ends[0], ends[1]));
    });
    view->addAction("&Closest Approach (a segment to the skin or to another segment)...", this,
                    &MainWindow::closestApproachDialog)
        ->setShortcut(QKeySequence(Qt::Key_C));
    QAction* debug = view->addAction(
        "Cycle &Debug Texture (positions, normals, curvature, importance)", this, [this] {
            updateSettings([](render::ViewSettings& s) {
                const int debugViews = int(render::enumNames<render::DebugView>().size());
                s.debugView = render::DebugView((int(s.debugView) + 1) % debugViews);
            });
            const std::string_view name = render::nameOf(viewport_->settings().debugView);
            statusBar()->showMessage(
                "Debug texture: " + QString::fromLatin1(name.data(), qsizetype(name.size())), 4000);
        });
    debug->setShortcut(QKeySequence(Qt::Key_D));
    QAction* debugLayer = view->addAction("Debug Texture of the &Next Layer", this, [this] {
        updateSettings([](render::ViewSettings& s) {
            s.debugLayer = s.layers.empty() ? 0 : (s.debugLayer + 1) % int(s.layers.size());
        });
    });
    debugLayer->setShortcut(QKeySequence(Qt::SHIFT | Qt::Key_D));

    buildHelpMenu();

    // The frequent ones once more, one click away.
    QToolBar* bar = addToolBar("Main");
    bar->setObjectName("mainToolBar");
    bar->setMovable(false);
    for (QAction* a : {openDicom, browse, info, save})
        bar->addAction(a);
    bar->addSeparator();
    for (QAction* a : {reset, ruler, pin})
        bar->addAction(a);
}

}  // namespace clearview::app
