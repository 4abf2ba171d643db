#include "app/gui/SegmentsController.h"

#include <QAction>
#include <QComboBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QMainWindow>
#include <QMenuBar>
#include <QScrollArea>
#include <QStatusBar>

#include <algorithm>

#include "app/common/LayerData.h"
#include "app/common/SegmentExport.h"
#include "app/common/SegmentSidecar.h"
#include "app/gui/ArchiveController.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/SegmentEditor.h"
#include "app/gui/SegmentList.h"
#include "app/gui/SliceDock.h"
#include "app/gui/SliceView.h"
#include "app/gui/UndoHistory.h"
#include "app/gui/Viewport.h"
#include "app/gui/WindowContext.h"
#include "core/Error.h"
#include "io/DicomSeg.h"
#include "segmentation/BitMask.h"

namespace clearview::app {

SegmentsController::SegmentsController(WindowContext& window, ArchiveController& archive)
    : window_(window),
      archive_(archive),
      readTask_(this, {.done =
                           [this](SegmentationRead&& r) {
                               segmentationRead(std::move(r.labels), r.request);
                           },
                       .failed =
                           [this](const QString& error) {
                               window_.statusBar()->clearMessage();
                               window_.showError("Cannot open the segmentation", error);
                               emit loadFailed(error);
                           }}) {
    history_ = new UndoHistory(
        [this] {
            ViewState s;
            s.view = window_.viewport()->settings();
            s.segments = window_.layersPanel()->segmentList()->segments();
            s.sliceWindow = window_.sliceDock()->window();
            s.sliceLevel = window_.sliceDock()->level();
            s.hotspotPinned = window_.viewport()->hotspotPinned();
            return s;
        },
        [this](const ViewState& s) {
            window_.layersPanel()->segmentList()->setSegments(s.segments);
            window_.setRequestSegments(s.segments);
            window_.sliceDock()->setSegmentStyles(s.segments);
            window_.viewport()->setHotspotPinned(s.hotspotPinned);
            window_.viewport()->setSettings(s.view);
            window_.layersPanel()->setLayers(s.view.layers);
            window_.sliceDock()->setWindowLevel(s.sliceWindow, s.sliceLevel);
        },
        this);
}

SegmentsController::~SegmentsController() {
    // The Segment Editor goes before the views it hands its mouse input to.
    delete std::exchange(editor_, nullptr);
}

void SegmentsController::addFileActions(QMenu* file) {
    file->addAction("Open Se&gmentation...", this, [this] {
        QMainWindow* window = window_.window();
        if (!window_.study()) {
            window_.showError("Open Segmentation",
                              "Open a study first: a segmentation is placed on it.");
            return;
        }
        const QString f = QFileDialog::getOpenFileName(
            window, "Open a segmentation of the study shown", {},
            "Segmentations (*.nii *.nii.gz *.nrrd *.seg.nrrd *.nhdr *.mha *.mhd *.dcm);;"
            "All files (*)");
        if (f.isEmpty())
            return;
        QString names;
        // A plain label map carries no names; a TSV of label<TAB>name may give them.
        if (!f.endsWith(".seg.nrrd") && !io::isDicomSegmentation(f.toStdString()))
            names = QFileDialog::getOpenFileName(
                window, "Names of its labels (label<TAB>name; Cancel for none)",
                QFileInfo(f).absolutePath(), "Label names (*.tsv *.txt);;All files (*)");
        openSegmentation(f, names);
    });
    file->addAction("Save Segment Names and Colo&urs...", this, [this] {
        const std::shared_ptr<Study> study = window_.study();
        if (!study || !study->labelsAsStored) {
            window_.showError("Save Segment Names and Colours",
                              "The study shown has no segmentation.");
            return;
        }
        const QString f =
            QFileDialog::getSaveFileName(window_.window(), "Save segment names and colours",
                                         "segments.seg.nrrd", "Slicer segmentations (*.seg.nrrd)");
        if (!f.isEmpty())
            saveSegmentNames(f);
    });
}

void SegmentsController::addEditMenu() {
    QMenu* edit = window_.window()->menuBar()->addMenu("&Edit");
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

void SegmentsController::buildDocks(QDockWidget* measurements) {
    QMainWindow* window = window_.window();
    SliceDock* slices = window_.sliceDock();
    SegmentList* list = window_.layersPanel()->segmentList();
    auto* dock = new QDockWidget("Segments", window);
    dock->setObjectName("segmentsDock");
    dock->setWidget(list);  // taken from the Layers panel, with its logic there
    window->addDockWidget(Qt::LeftDockWidgetArea, dock);
    window->resizeDocks({dock}, {400}, Qt::Horizontal);  // names, label, voxels and ml in view
    if (measurements) {
        window->splitDockWidget(dock, measurements, Qt::Vertical);  // the measurements under it
        window->resizeDocks({dock, measurements}, {440, 180}, Qt::Vertical);
    }
    connect(list, &SegmentList::styleChanged, this, [this, list, slices] {
        window_.setRequestSegments(list->segments());  // a reload (remove table) keeps them
        slices->setSegmentStyles(list->segments());
        history_->noteChange();
    });
    // Window/level set in the slice views (a right-drag, the preset list) is a step of the history.
    for (SliceView* v : slices->views())
        connect(v, &SliceView::windowLevelChanged, history_, &UndoHistory::noteChange);
    if (auto* box = slices->findChild<QComboBox*>("windowLevel"))
        connect(box, &QComboBox::currentIndexChanged, history_, &UndoHistory::noteChange);
    connect(window_.viewport(), &Viewport::settingsChanged, history_, &UndoHistory::noteChange);

    editor_ = new SegmentEditor(window_, *this);
    auto* editorDock = new QDockWidget("Segment Editor", window);
    editorDock->setObjectName("segmentEditorDock");
    auto* scroll = new QScrollArea(editorDock);
    scroll->setWidget(editor_);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    editorDock->setWidget(scroll);
    window->addDockWidget(Qt::LeftDockWidgetArea, editorDock);
    // A tab beside the segment list, with its height: the list stays in front until the editor's
    // tab is chosen.
    window->tabifyDockWidget(dock, editorDock);
    dock->raise();
}

void SegmentsController::studyChanging() {
    readTask_.abandon();  // read for the study being replaced
}

void SegmentsController::studyShown() {
    history_->reset();  // a new study, a new history
    editor_->studyShown();
}

void SegmentsController::openSegmentation(const QString& path, const QString& namesTsv) {
    const std::shared_ptr<Study> study = window_.study();
    if (!study) {
        const QString error = path + ": open a study first";
        window_.showError("Cannot open the segmentation", error);
        emit loadFailed(error);
        return;
    }
    StudyRequest request = window_.request();
    request.labelsFile = path.toStdString();
    request.labelNames = namesTsv.toStdString();
    request.segments.clear();
    window_.statusBar()->showMessage("Reading " + path + "...");
    readTask_.start(
        [study = std::shared_ptr<const Study>(study), request](const TaskControl& control) {
            const auto stop = control.stopFlag();
            return SegmentationRead{
                readStudyLabels(
                    study->volume, request, [stop](double) { return !stop->load(); },
                    defaultVolumeBudgetBytes()),
                request};
        });
}

void SegmentsController::segmentationRead(StudyLabels&& labels, const StudyRequest& request) {
    window_.statusBar()->clearMessage();
    const std::shared_ptr<Study> shown = window_.study();
    if (!shown)
        return;
    // A study of its own (the volume copied): the one shown may still be read by workers.
    auto next = std::make_shared<Study>(*shown);
    const std::string old = window_.request().labelsFile;
    if (!old.empty())
        std::erase_if(next->notices, [&](const std::string& n) { return n.rfind(old, 0) == 0; });
    next->labels = std::move(labels.onVolume);
    next->labelsAsStored = std::move(labels.asStored);
    next->notices.insert(next->notices.end(), labels.notices.begin(), labels.notices.end());

    // The view stays; segment layers follow their segments by name, those the new map lacks go.
    render::ViewSettings view = window_.viewport()->settings();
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
    window_.showStudy(next, request, view);
    QString note = QString("Segmentation %1: %2 segments")
                       .arg(QFileInfo(QString::fromStdString(request.labelsFile)).fileName())
                       .arg(next->labels->segments.size());
    if (!removed.isEmpty())
        note += "; layers of segments it lacks removed: " + removed.join(", ");
    for (const std::string& n : labels.notices)
        note += "  " + QString::fromStdString(n);
    window_.statusBar()->showMessage(note, 15000);
    emit segmentationOpened();
}

bool SegmentsController::saveSegmentNames(const QString& path) {
    const std::shared_ptr<Study> study = window_.study();
    if (!study || !study->labelsAsStored) {
        window_.showError("Cannot save the segment names", "The study shown has no segmentation.");
        return false;
    }
    try {
        const std::vector<Segment> segments = window_.layersPanel()->segmentList()->segments();
        writeOutput(
            path.toStdString(), window_.protectedInputs(), true,
            [&](const std::string& tmp) { writeSegNrrd(tmp, *study->labelsAsStored, segments); });
        window_.statusBar()->showMessage("Saved " + path, 5000);
        return true;
    } catch (const std::exception& e) {
        window_.showError("Cannot save the segment names", QString::fromStdString(e.what()));
        return false;
    }
}

void SegmentsController::changeSegments(const std::function<void(Study&)>& change,
                                        const std::vector<int>& changed) {
    const std::shared_ptr<Study> shown = window_.study();
    if (!shown)
        throw InputError("no study is shown");
    // A copy: the workers (surfaces, proximity, exports) go on reading the study they were given.
    auto next = std::make_shared<Study>(*shown);
    change(*next);
    window_.replaceStudy(next);
    Viewport* viewport = window_.viewport();
    LayersPanel* layers = window_.layersPanel();
    // A segment left without voxels has no surface: its layers go (Edit > Undo brings them back).
    render::ViewSettings view = viewport->settings();
    const auto before = view.layers.size();
    std::erase_if(view.layers, [&](const render::Layer& l) {
        return l.source == render::LayerSource::Segment &&
               std::any_of(l.segments.begin(), l.segments.end(), [&](int v) {
                   return std::find(changed.begin(), changed.end(), v) != changed.end() &&
                          !seg::maskOfLabels(*next->labels, {v}).any();
               });
    });
    viewport->setStudySegments(next, changed);
    if (view.layers.size() != before)
        viewport->setSettings(view);
    window_.sliceDock()->setStudySegments(next);
    layers->setStudy(next.get());  // the Segments dock counts the voxels again
    layers->setLayers(viewport->settings().layers);
    SegmentList* list = layers->segmentList();
    list->setSegments(window_.request().segments);  // the colours and opacities the user gave
    window_.sliceDock()->setSegmentStyles(list->segments());
    emit segmentsChanged();
}

bool SegmentsController::exportSegmentation(const QString& path, const QString& nodeName) {
    const std::shared_ptr<Study> shown = window_.study();
    if (!shown)
        return false;
    const bool written = runExport(window_, "Cannot export the segmentation", [&] {
        const ProtectedPaths inputs = window_.protectedInputs();
        checkOutputPath(path.toStdString(), inputs, true);  // the dialog has asked
        // The names and colours as the Segments dock shows them.
        const std::vector<Segment> segments = window_.layersPanel()->segmentList()->segments();
        std::shared_ptr<const Study> study = shown;
        if (shown->labels && shown->labels->segments != segments) {
            auto styled = std::make_shared<Study>(*shown);
            for (Segment& s : styled->labels->segments)
                for (const Segment& u : segments)
                    if (u.value == s.value) {
                        s.color = u.color;
                        s.opacity = u.opacity;
                    }
            study = styled;
        }
        std::string notice;
        writeOutput(path.toStdString(), inputs, true, [&](const std::string& tmp) {
            try {
                notice = exportStudySegmentation(tmp, *study);
            } catch (const InputError& e) {
                // The core speaks to the command line ("--export-seg: ..."): said without it.
                std::string what = e.what();
                const std::string option = "--export-seg: ";
                if (what.rfind(option, 0) == 0)
                    what.erase(0, option.size());
                throw InputError(what);
            }
        });
        window_.statusBar()->showMessage(
            "Saved " + path + (notice.empty() ? QString() : ": " + QString::fromStdString(notice)),
            notice.empty() ? 5000 : 15000);
        return true;
    });
    return written && (nodeName.isEmpty() || archive_.send(path, nodeName, "the segmentation"));
}

void SegmentsController::exportSegmentationDialog() {
    const std::shared_ptr<Study> study = window_.study();
    if (!study)
        return;
    // What cannot be exported is said before any file name is asked for.
    if (study->volume.study.files.empty()) {
        window_.showError("Cannot export the segmentation",
                          "a DICOM Segmentation is filed into the source study and references "
                          "its slices: open a DICOM series to export one");
        return;
    }
    if (!study->labels || study->labels->segments.empty()) {
        window_.showError("Cannot export the segmentation",
                          "the study has no segments: make one in the Segment Editor, or open a "
                          "segmentation (File > Open Segmentation...)");
        return;
    }
    const std::optional<QString> sendTo =
        archive_.askArchiveToSend("Export Segmentation as DICOM-SEG", archive_.studyFrom());
    if (!sendTo)
        return;
    const QString path = QFileDialog::getSaveFileName(
        window_.window(), "Export Segmentation as DICOM-SEG", "segmentation.dcm", "DICOM (*.dcm)");
    if (!path.isEmpty())
        exportSegmentation(path, *sendTo);
}

}  // namespace clearview::app
