// The segmentation of the study shown: File > Open Segmentation (a label map or a DICOM SEG read on
// a worker thread, then put in place of the one shown), the segment list's dock, File > Save
// Segment Names and Colours (a Slicer .seg.nrrd), and Edit > Undo/Redo of view and layer changes.
#include <QAction>
#include <QComboBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QMenuBar>
#include <QStatusBar>

#include <algorithm>

#include "app/common/LayerData.h"
#include "app/common/SegmentSidecar.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/MainWindow.h"
#include "app/gui/SegmentList.h"
#include "app/gui/SliceDock.h"
#include "app/gui/SliceView.h"
#include "app/gui/UndoHistory.h"
#include "app/gui/Viewport.h"
#include "io/DicomSeg.h"

namespace clearview::app {

void MainWindow::buildSegmentDock() {
    auto* dock = new QDockWidget("Segments", this);
    dock->setObjectName("segmentsDock");
    dock->setWidget(layers_->segmentList());  // taken from the Layers panel, with its logic there
    addDockWidget(Qt::LeftDockWidgetArea, dock);
    resizeDocks({dock}, {400}, Qt::Horizontal);  // names, label, voxels and ml in view
    if (auto* measurements = findChild<QDockWidget*>("measurementsDock")) {
        splitDockWidget(dock, measurements, Qt::Vertical);  // the measurements under the list
        resizeDocks({dock, measurements}, {440, 180}, Qt::Vertical);
    }
    SegmentList* list = layers_->segmentList();
    connect(list, &SegmentList::styleChanged, this, [this, list] {
        current_.segments = list->segments();  // a reload (remove table) keeps them
        slices_->setSegmentStyles(current_.segments);
        history_->noteChange();
    });
    // Window/level set in the slice views (a right-drag, the preset list) is a step of the history.
    for (SliceView* v : slices_->views())
        connect(v, &SliceView::windowLevelChanged, history_, &UndoHistory::noteChange);
    if (auto* box = slices_->findChild<QComboBox*>("windowLevel"))
        connect(box, &QComboBox::currentIndexChanged, history_, &UndoHistory::noteChange);
    connect(viewport_, &Viewport::settingsChanged, history_, &UndoHistory::noteChange);
}

void MainWindow::buildEditMenu() {
    history_ = new UndoHistory(
        [this] {
            ViewState s;
            s.view = viewport_->settings();
            s.segments = layers_->segmentList()->segments();
            s.sliceWindow = slices_->window();
            s.sliceLevel = slices_->level();
            s.hotspotPinned = viewport_->hotspotPinned();
            return s;
        },
        [this](const ViewState& s) {
            layers_->segmentList()->setSegments(s.segments);
            current_.segments = s.segments;
            slices_->setSegmentStyles(s.segments);
            viewport_->setHotspotPinned(s.hotspotPinned);
            viewport_->setSettings(s.view);
            layers_->setLayers(s.view.layers);
            slices_->setWindowLevel(s.sliceWindow, s.sliceLevel);
        },
        this);
    QMenu* edit = menuBar()->addMenu("&Edit");
    QAction* undo = edit->addAction("&Undo", history_, &UndoHistory::undo);
    undo->setObjectName("undoAction");
    undo->setShortcut(QKeySequence::Undo);
    QAction* redo = edit->addAction("&Redo", history_, &UndoHistory::redo);
    redo->setObjectName("redoAction");
    redo->setShortcuts({QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence::Redo});
    edit->setToolTipsVisible(true);
    undo->setToolTip(
        "Undo the last change of the view, the layers, the segments' colours or a Segment Editor "
        "step");
    // "Undo Paint", "Redo Threshold": the step the action reverts or repeats.
    connect(history_->stack(), &QUndoStack::undoTextChanged, undo, [undo](const QString& t) {
        undo->setText(t.isEmpty() ? QString("&Undo") : "&Undo " + QString(t).replace('&', "&&"));
    });
    connect(history_->stack(), &QUndoStack::redoTextChanged, redo, [redo](const QString& t) {
        redo->setText(t.isEmpty() ? QString("&Redo") : "&Redo " + QString(t).replace('&', "&&"));
    });
}

void MainWindow::addSegmentationActions(QMenu* file) {
    file->addAction("Open Se&gmentation...", this, [this] {
        if (!study_) {
            showError("Open Segmentation", "Open a study first: a segmentation is placed on it.");
            return;
        }
        const QString f = QFileDialog::getOpenFileName(
            this, "Open a segmentation of the study shown", {},
            "Segmentations (*.nii *.nii.gz *.nrrd *.seg.nrrd *.nhdr *.mha *.mhd *.dcm);;"
            "All files (*)");
        if (f.isEmpty())
            return;
        QString names;
        // A plain label map carries no names; a TSV of label<TAB>name may give them.
        if (!f.endsWith(".seg.nrrd") && !io::isDicomSegmentation(f.toStdString()))
            names = QFileDialog::getOpenFileName(
                this, "Names of its labels (label<TAB>name; Cancel for none)",
                QFileInfo(f).absolutePath(), "Label names (*.tsv *.txt);;All files (*)");
        openSegmentation(f, names);
    });
    file->addAction("Save Segment Names and Colo&urs...", this, [this] {
        if (!study_ || !study_->labelsAsStored) {
            showError("Save Segment Names and Colours", "The study shown has no segmentation.");
            return;
        }
        const QString f =
            QFileDialog::getSaveFileName(this, "Save segment names and colours",
                                         "segments.seg.nrrd", "Slicer segmentations (*.seg.nrrd)");
        if (!f.isEmpty())
            saveSegmentNames(f);
    });
}

void MainWindow::openSegmentation(const QString& path, const QString& namesTsv) {
    if (!study_) {
        showError("Cannot open the segmentation", path + ": open a study first");
        emit loadFailed(lastError_);
        return;
    }
    StudyRequest request = current_;
    request.labelsFile = path.toStdString();
    request.labelNames = namesTsv.toStdString();
    request.segments.clear();
    statusBar()->showMessage("Reading " + path + "...");
    segmentationTask_.start(
        [study = std::shared_ptr<const Study>(study_), request](const TaskControl& control) {
            const auto stop = control.stopFlag();
            return SegmentationRead{
                readStudyLabels(
                    study->volume, request, [stop](double) { return !stop->load(); },
                    defaultVolumeBudgetBytes()),
                request};
        });
}

void MainWindow::segmentationRead(StudyLabels&& labels, const StudyRequest& request) {
    statusBar()->clearMessage();
    if (!study_)
        return;
    // A study of its own (the volume copied): the one shown may still be read by workers.
    auto next = std::make_shared<Study>(*study_);
    const std::string old = current_.labelsFile;
    if (!old.empty())
        std::erase_if(next->notices, [&](const std::string& n) { return n.rfind(old, 0) == 0; });
    next->labels = std::move(labels.onVolume);
    next->labelsAsStored = std::move(labels.asStored);
    next->notices.insert(next->notices.end(), labels.notices.begin(), labels.notices.end());

    // The view stays; segment layers follow their segments by name, those the new map lacks go.
    render::ViewSettings view = viewport_->settings();
    QStringList removed;
    std::vector<render::Layer> kept;
    for (const render::Layer& l : view.layers) {
        if (l.source != render::LayerSource::Segment) {
            kept.push_back(l);
            continue;
        }
        render::ViewSettings one;
        one.layers = {l};
        try {
            resolveSegmentLayers(one, *next);
            one.layers.front().opacity = l.opacity;
            kept.push_back(one.layers.front());
        } catch (const std::exception&) {
            removed << QString::fromStdString(l.name);
        }
    }
    const bool anySegmentFocus = std::any_of(kept.begin(), kept.end(), [](const render::Layer& l) {
        return l.source == render::LayerSource::Segment && l.role == render::LayerRole::Focus;
    });
    if (!anySegmentFocus)  // the iso-surface focus a segment had replaced comes back
        for (render::Layer& l : kept)
            if (l.source == render::LayerSource::Iso && l.role == render::LayerRole::Focus)
                l.visible = true;
    view.layers = std::move(kept);
    view.debugLayer = std::min(view.debugLayer, std::max(int(view.layers.size()) - 1, 0));
    pendingView_ = view;
    showStudy(std::move(next), request);
    QString note = QString("Segmentation %1: %2 segments")
                       .arg(QFileInfo(QString::fromStdString(request.labelsFile)).fileName())
                       .arg(study_->labels->segments.size());
    if (!removed.isEmpty())
        note += "; layers of segments it lacks removed: " + removed.join(", ");
    for (const std::string& n : labels.notices)
        note += "  " + QString::fromStdString(n);
    statusBar()->showMessage(note, 15000);
    emit segmentationOpened();
}

bool MainWindow::saveSegmentNames(const QString& path) {
    if (!study_ || !study_->labelsAsStored) {
        showError("Cannot save the segment names", "The study shown has no segmentation.");
        return false;
    }
    try {
        const std::vector<Segment> segments = layers_->segmentList()->segments();
        writeOutput(path.toStdString(), protectedInputs(), true, [&](const std::string& tmp) {
            writeSegNrrd(tmp, *study_->labelsAsStored, segments);
        });
        statusBar()->showMessage("Saved " + path, 5000);
        return true;
    } catch (const std::exception& e) {
        showError("Cannot save the segment names", QString::fromStdString(e.what()));
        return false;
    }
}

}  // namespace clearview::app
