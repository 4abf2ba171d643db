// The ClearView main window: the viewport in the middle, the Hotspot, Layers, Cropping and
// Slices docks around it, and a dialog for anything that cannot be opened or written. The window
// keeps the study shown and its loading, sessions and presets, the docks it builds, the status
// bar, the menus and the toolbar, over these files:
//   MainWindow.cpp          the docks, the study shown, dialogs, the forwards to the controllers
//   WindowMenus.cpp         the menu bar and the toolbar (the controllers add their entries)
//   WindowSessions.cpp      sessions and presets; what no output may replace
//   WindowClosestApproach.cpp  the closest-approach tool
//   WindowHelp.cpp          the Help menu and File > Open Recent
// with the classes it holds: StudyLoader (background loading), HotspotPanel, SliceDock. The rest
// of its work, and the state that goes with it, belongs to four controllers, each seeing the
// window through WindowContext.h (which MainWindow implements, no more of it); the functions below
// for that work forward to them:
//   ArchiveController       File > Archive..., the study store, sending files to archives
//   ExportsController       image, Secondary Capture, movie and surface exports, their dialogs
//   SegmentsController      File > Open Segmentation, the Segments and Segment Editor docks,
//                           segment names and colours for Slicer, Edit > Undo/Redo, segments
//                           changed in the study shown, File > Export Segmentation as DICOM-SEG
//   SliceViewsController    the slice views' layouts, tools, Measurements dock and exports
#pragma once

#include <QMainWindow>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/common/Annotations.h"
#include "app/common/ClosestApproach.h"
#include "app/common/OutputPolicy.h"
#include "app/common/Study.h"
#include "app/gui/BackgroundTask.h"
#include "render/ViewSettings.h"

class QLabel;
class QMenu;

namespace clearview::app {

class ArchiveController;
class ArchiveDialog;
class ArchiveSender;
class ExportsController;
class StoreImporter;
class CropPanel;
class HotspotPanel;
class LayersPanel;
class SegmentEditor;
class SegmentsController;
class SeriesBrowser;
class SliceDock;
class SliceView;
class SliceViewsController;
class StatusField;
class StudyLoader;
class UndoHistory;
class Viewport;
class WindowContext;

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
    SeriesBrowser* seriesBrowser() const;
    // Opens a session file: its study, then its settings once the study is loaded. Dialog on error.
    void openSession(const QString& path);
    // Writes the current study request and settings; false (with a dialog) if refused.
    bool saveSession(const QString& path);
    // Exports (ExportsController). Renders the current view at width x height and writes it as
    // PNG (atomically); false with a dialog on failure.
    bool exportImage(const QString& path, int width, int height, bool transparent,
                     const AnnotationOptions& annotations = {false, false, false});
    // The view as a DICOM Secondary Capture filed into the source study, width x height pixels
    // (0: the view's own size), annotations burnt in as asked; false with a dialog.
    bool exportSecondaryCapture(const QString& path, int width = 0, int height = 0,
                                const AnnotationOptions& annotations = {false, false, false});
    // The orbit movie of the view (app/common/Movie.h) as MP4, with a progress bar and Cancel
    // (nothing is written when cancelled); false with a dialog on failure or when cancelled.
    bool exportMovie(const QString& path, int frames, int width, int height,
                     const AnnotationOptions& annotations = {false, false, false});
    // Starts writing the selected (or else the first) segment layer's surface as STL in LPS mm
    // on a worker thread (the status bar says when it is saved; a dialog if it fails). False,
    // with a dialog, when there is nothing to export or the path is refused.
    bool exportSurface(const QString& path);
    bool isExportingSurface() const;
    // Adds a mesh file (STL, OBJ, PLY in LPS mm) as a focus layer, as the Layers panel's "Mesh
    // file..." does: the file is read on a worker thread first, then added; meshAdded once a
    // frame shows it. One that cannot be read or shown gives a dialog naming it and the problem
    // (meshFailed), and the study and its layers stay as they are.
    void addMeshLayer(const QString& path);
    // Applies a built-in preset ("skin-bone", "organs", "vessels") or a preset file; dialog on
    // error.
    bool applyPreset(const QString& idOrPath);
    // Closest approach (View menu, key C): where the first segment comes closest to the first
    // context surface (one name) or to the second segment, worked out on a worker thread; then the
    // hotspot is pinned there and the view shows both points and the distance (the status bar
    // too). False, with a dialog, without a study.
    bool showClosestApproach(const std::vector<std::string>& segments);
    bool isLoading() const;
    void cancelLoading();
    // Slice views (SliceViewsController). The slice view (the current one when null) as PNG with
    // its measurements drawn, and when there are measurements their CSV beside it (name.csv);
    // false with a dialog.
    bool exportSliceView(const QString& path, SliceView* view = nullptr);
    // The measurements of the slice views with their figures as CSV; false with a dialog.
    bool exportMeasurements(const QString& path);

    // Archives (ArchiveController). File > Archive...: the dialog, made once and kept (a retrieve
    // goes on while it is closed); a retrieved study opens as a folder would.
    ArchiveDialog* showArchiveDialog();
    // File > Study Store...: the series browser on the local study store alone.
    SeriesBrowser* showStudyStore();
    SeriesBrowser* storeBrowser() const;
    // File > Import Folder into Store...: the folder's studies copied into the store (the folder
    // is only read), with a progress dialog and Cancel; then the store is shown.
    void importFolderIntoStore(const QString& folder);
    StoreImporter* storeImporter() const;
    // The Secondary Capture as exportSecondaryCapture writes it, then (nodeName not empty) sent
    // to that archive of File > Archive... on a worker thread (archiveSender() says how it went).
    bool exportAndSendSecondaryCapture(const QString& path, const QString& nodeName, int width = 0,
                                       int height = 0,
                                       const AnnotationOptions& annotations = {false, false,
                                                                               false});
    ArchiveSender* archiveSender();
    // Segments (SegmentsController). Opens a label map (NIfTI, NRRD, Slicer .seg.nrrd,
    // MetaImage) or a DICOM Segmentation for the study shown, names from `namesTsv` where given,
    // read on a worker thread and placed as --labels places it (resampled where the grids
    // differ). It replaces the segmentation shown once it is read whole (segment layers its
    // segments lack are removed, said in the status bar): segmentationOpened; one that cannot be
    // read or does not overlap the study gives a dialog naming the file and what differs, and the
    // segmentation shown stays (loadFailed).
    void openSegmentation(const QString& path, const QString& namesTsv = {});
    bool isOpeningSegmentation() const;
    // Writes the label map with the segments' names and colours as a Slicer .seg.nrrd (never over
    // an input); false with a dialog.
    bool saveSegmentNames(const QString& path);
    UndoHistory* undoHistory() const;
    SegmentEditor* segmentEditor() const;
    // The Segment Editor's change of the study's segments: made on a copy of the study shown
    // (what `change` throws leaves the study as it was), which is then shown, the segments
    // `changed` (label values) made again in the 3D view and counted again in the Segments dock;
    // segmentsChanged once done.
    void changeSegments(const std::function<void(Study&)>& change, const std::vector<int>& changed);
    // Every segment of the study (its label map's and those made here, in the Segments dock's
    // names and colours) as a DICOM Segmentation filed into the source study, then (nodeName not
    // empty) sent to that archive of File > Archive... (archiveSender() says how it went). False
    // with a dialog.
    bool exportSegmentation(const QString& path, const QString& nodeName = {});

    // The studies opened last, newest first (File > Open Recent; kept across runs in
    // $XDG_CONFIG_HOME/ClearView/recent-studies.json). Each study shown completely is added.
    std::vector<StudyRequest> recentStudies() const;

    Viewport* viewport() const { return viewport_; }
    LayersPanel* layersPanel() const { return layers_; }
    CropPanel* cropPanel() const { return crop_; }
    const std::vector<SliceView*>& sliceViews() const;  // axial, coronal, sagittal, oblique
    SliceDock* sliceDock() const { return slices_; }
    const Study* study() const { return study_.get(); }
    QString lastError() const { return lastError_; }

  signals:
    void studyLoaded();
    void seriesListed();  // the series browser is showing
    void loadFailed(const QString& message);
    void meshAdded();
    void meshFailed(const QString& message);
    void segmentationOpened();
    void segmentsChanged();  // changeSegments() is done

  private:
    void buildMenus();
    void buildRecentMenu(QMenu* file);
    void buildHelpMenu();
    void rememberStudy(const StudyRequest& request);
    void buildDocks();
    void showStudy(std::shared_ptr<Study> study, const StudyRequest& request);
    void syncControls(const render::ViewSettings& s);
    // What no output of the window may replace: the study's files, the layers' files and the
    // session opened last (app/common/OutputPolicy.h).
    ProtectedPaths protectedInputs() const;
    ProtectedPaths protectedInputs(const render::ViewSettings& view) const;
    void updateSettings(const std::function<void(render::ViewSettings&)>& change);
    void showError(const QString& title, const QString& message);
    void closestApproachDialog();
    void closestApproachFound(const ClosestApproach& c);
    bool showsMesh(const QString& path) const;  // a mesh layer of the view reads path

    Viewport* viewport_ = nullptr;
    HotspotPanel* hotspot_ = nullptr;
    LayersPanel* layers_ = nullptr;
    CropPanel* crop_ = nullptr;
    SliceDock* slices_ = nullptr;
    StatusField* cursorLabel_ = nullptr;     // what lies under the cursor
    StatusField* proximityLabel_ = nullptr;  // the closest approach in the hotspot
    StudyLoader* loader_ = nullptr;

    std::shared_ptr<Study> study_;
    StudyRequest current_;
    std::string openedSession_;  // the session file this view came from, if any
    std::optional<render::ViewSettings> pendingView_;  // from a session, applied after loading
    QString lastError_;
    std::optional<QString> pendingMesh_;  // added, not yet shown in a frame
    // Dropped when another study is shown (their results belong to the one replaced).
    BackgroundTask<ClosestApproach> closestTask_;
    BackgroundTask<QString> meshTask_;  // the mesh file read, to add as a layer

    // What the controllers see of the window (WindowContext.h); made before them, gone after.
    class Context;
    std::unique_ptr<WindowContext> context_;
    std::unique_ptr<ArchiveController> archive_;
    std::unique_ptr<ExportsController> exports_;
    std::unique_ptr<SliceViewsController> sliceViews_;
    std::unique_ptr<SegmentsController> segments_;
};

}  // namespace clearview::app
