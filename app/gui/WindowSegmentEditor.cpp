// The window and the Segment Editor (app/gui/SegmentEditor.h): its dock, the study shown replaced
// by a copy holding the segments edited (the workers keep reading the one they were given), and
// File > Export Segmentation as DICOM-SEG..., sent to an archive if asked.
#include <QDockWidget>
#include <QFileDialog>
#include <QScrollArea>
#include <QStatusBar>

#include <algorithm>

#include "app/common/SegmentExport.h"
#include "app/gui/ArchiveController.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/MainWindow.h"
#include "app/gui/SegmentEditor.h"
#include "app/gui/SegmentList.h"
#include "app/gui/SliceDock.h"
#include "app/gui/Viewport.h"
#include "app/gui/WindowContext.h"
#include "core/Error.h"
#include "segmentation/BitMask.h"

namespace clearview::app {

void MainWindow::buildSegmentEditor() {
    editor_ = new SegmentEditor(this);
    auto* dock = new QDockWidget("Segment Editor", this);
    dock->setObjectName("segmentEditorDock");
    auto* scroll = new QScrollArea(dock);
    scroll->setWidget(editor_);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    dock->setWidget(scroll);
    addDockWidget(Qt::LeftDockWidgetArea, dock);
    // A tab beside the segment list, with its height: the list stays in front until the editor's
    // tab is chosen.
    if (auto* segments = findChild<QDockWidget*>("segmentsDock")) {
        tabifyDockWidget(segments, dock);
        segments->raise();
    }
}

void MainWindow::changeSegments(const std::function<void(Study&)>& change,
                                const std::vector<int>& changed) {
    if (!study_)
        throw InputError("no study is shown");
    // A copy: the workers (surfaces, proximity, exports) go on reading the study they were given.
    auto next = std::make_shared<Study>(*study_);
    change(*next);
    study_ = std::move(next);
    // A segment left without voxels has no surface: its layers go (Edit > Undo brings them back).
    render::ViewSettings view = viewport_->settings();
    const auto before = view.layers.size();
    std::erase_if(view.layers, [&](const render::Layer& l) {
        return l.source == render::LayerSource::Segment &&
               std::any_of(l.segments.begin(), l.segments.end(), [&](int v) {
                   return std::find(changed.begin(), changed.end(), v) != changed.end() &&
                          !seg::maskOfLabels(*study_->labels, {v}).any();
               });
    });
    viewport_->setStudySegments(study_, changed);
    if (view.layers.size() != before)
        viewport_->setSettings(view);
    slices_->setStudySegments(study_);
    layers_->setStudy(study_.get());  // the Segments dock counts the voxels again
    layers_->setLayers(viewport_->settings().layers);
    SegmentList* list = layers_->segmentList();
    list->setSegments(current_.segments);  // the colours and opacities the user gave
    slices_->setSegmentStyles(list->segments());
    emit segmentsChanged();
}

bool MainWindow::exportSegmentation(const QString& path, const QString& nodeName) {
    if (!study_)
        return false;
    const bool written = runExport(*context_, "Cannot export the segmentation", [&] {
        const ProtectedPaths inputs = protectedInputs();
        checkOutputPath(path.toStdString(), inputs, true);  // the dialog has asked
        // The names and colours as the Segments dock shows them.
        const std::vector<Segment> shown = layers_->segmentList()->segments();
        std::shared_ptr<const Study> study = study_;
        if (study_->labels && study_->labels->segments != shown) {
            auto styled = std::make_shared<Study>(*study_);
            for (Segment& s : styled->labels->segments)
                for (const Segment& u : shown)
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
        statusBar()->showMessage(
            "Saved " + path + (notice.empty() ? QString() : ": " + QString::fromStdString(notice)),
            notice.empty() ? 5000 : 15000);
        lastSegmentation_ = path;
        return true;
    });
    return written && (nodeName.isEmpty() || archive_->send(path, nodeName, "the segmentation"));
}

void MainWindow::exportSegmentationDialog() {
    if (!study_)
        return;
    // What cannot be exported is said before any file name is asked for.
    if (study_->volume.study.files.empty()) {
        showError("Cannot export the segmentation",
                  "a DICOM Segmentation is filed into the source study and references its "
                  "slices: open a DICOM series to export one");
        return;
    }
    if (!study_->labels || study_->labels->segments.empty()) {
        showError("Cannot export the segmentation",
                  "the study has no segments: make one in the Segment Editor, or open a "
                  "segmentation (File > Open Segmentation...)");
        return;
    }
    const std::optional<QString> sendTo =
        archive_->askArchiveToSend("Export Segmentation as DICOM-SEG", archive_->studyFrom());
    if (!sendTo)
        return;
    const QString path = QFileDialog::getSaveFileName(this, "Export Segmentation as DICOM-SEG",
                                                      "segmentation.dcm", "DICOM (*.dcm)");
    if (!path.isEmpty())
        exportSegmentation(path, *sendTo);
}

}  // namespace clearview::app
