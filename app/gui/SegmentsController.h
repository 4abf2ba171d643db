// The segmentation of the main window's study: File > Open Segmentation (a label map or a DICOM
// SEG read on a worker thread, then put in place of the one shown), the Segments dock (the Layers
// panel's segment list), File > Save Segment Names and Colours (a Slicer .seg.nrrd), Edit >
// Undo/Redo of view, layer and segment changes (UndoHistory), the Segment Editor's dock and the
// study shown replaced by a copy holding the segments it edits (changeSegments: the workers keep
// reading the one they were given), and File > Export Segmentation as DICOM-SEG, sent to an
// archive (ArchiveController) if asked. It owns the segmentation's reading task, the undo
// history, the Segment Editor and both docks.
#pragma once

#include <QObject>
#include <QString>

#include <functional>
#include <vector>

#include "app/common/Study.h"
#include "app/gui/BackgroundTask.h"

class QDockWidget;
class QMenu;

namespace clearview::app {

class ArchiveController;
class SegmentEditor;
class UndoHistory;
class WindowContext;

class SegmentsController : public QObject {
    Q_OBJECT
  public:
    SegmentsController(WindowContext& window, ArchiveController& archive);
    ~SegmentsController() override;

    // File > Open Segmentation... and File > Save Segment Names and Colours..., added to `file`
    // in that order.
    void addFileActions(QMenu* file);
    // The Edit menu (Undo, Redo), added to the window's menu bar.
    void addEditMenu();
    // The Segments dock on the window's left, above `measurements` (a dock of the window, or
    // null), and the Segment Editor's dock as a tab beside it.
    void buildDocks(QDockWidget* measurements);
    // File > Export Segmentation as DICOM-SEG...: what cannot be exported said first, then which
    // archive to send it to and where.
    void exportSegmentationDialog();

    // As MainWindow's functions of the same names (MainWindow.h says what each does).
    void openSegmentation(const QString& path, const QString& namesTsv);
    bool isOpeningSegmentation() const { return readTask_.isRunning(); }
    bool saveSegmentNames(const QString& path);
    UndoHistory* undoHistory() const { return history_; }
    SegmentEditor* segmentEditor() const { return editor_; }
    void changeSegments(const std::function<void(Study&)>& change, const std::vector<int>& changed);
    bool exportSegmentation(const QString& path, const QString& nodeName);

    // Another study is about to be shown: a segmentation being read for the one shown is dropped.
    void studyChanging();
    // Another study is shown: a new history, nothing edited in the Segment Editor.
    void studyShown();

  signals:
    void segmentationOpened();
    void segmentsChanged();                   // changeSegments() is done
    void loadFailed(const QString& message);  // a segmentation could not be opened

  private:
    struct SegmentationRead {
        StudyLabels labels;
        StudyRequest request;  // the study shown with the segmentation read
    };
    void segmentationRead(StudyLabels&& labels, const StudyRequest& request);

    WindowContext& window_;
    ArchiveController& archive_;
    BackgroundTask<SegmentationRead> readTask_;  // File > Open Segmentation
    UndoHistory* history_ = nullptr;
    SegmentEditor* editor_ = nullptr;
};

}  // namespace clearview::app
