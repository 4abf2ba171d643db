find_package(Qt6 REQUIRED COMPONENTS Widgets OpenGL Concurrent)
set(CMAKE_AUTOMOC ON)

# The window's widgets as a library, so the GUI tests drive the real widgets.
add_library(cv_gui STATIC
    # The main window, spread by what each part does (MainWindow.h lists them).
    MainWindow.cpp MainWindow.h WindowMenus.cpp WindowHelp.cpp WindowSessions.cpp
    WindowClosestApproach.cpp UndoHistory.cpp UndoHistory.h
    # The controllers that own parts of the window's work, seeing it through WindowContext.h.
    WindowContext.h WindowContext.cpp ArchiveController.cpp ArchiveController.h
    ExportsController.cpp ExportsController.h SliceViewsController.cpp SliceViewsController.h
    SegmentsController.cpp SegmentsController.h
    StudyLoader.cpp StudyLoader.h BackgroundTask.h
    # The docks and dialogs.
    HotspotPanel.cpp HotspotPanel.h LayersPanel.cpp LayersPanel.h CropPanel.cpp CropPanel.h
    SliceDock.cpp SliceDock.h SliceView.cpp SliceView.h MeasurementStore.h
    HistogramSlider.cpp HistogramSlider.h
    SeriesBrowser.cpp SeriesBrowser.h StudyInfo.cpp StudyInfo.h SettingWidgets.cpp SettingWidgets.h
    StatusField.cpp StatusField.h SegmentList.cpp SegmentList.h
    ArchiveDialog.cpp ArchiveDialog.h ArchiveNodes.cpp ArchiveNodes.h ArchiveTransfers.cpp
    ArchiveTransfers.h NodeEditor.cpp NodeEditor.h PlainText.cpp PlainText.h ConfigFile.cpp ConfigFile.h
    # The 3D view: its widget and GL window, mouse, overlay, readouts and its two workers.
    Viewport.cpp Viewport.h ViewSurface.cpp ViewSurface.h ViewportInput.cpp CameraControl.cpp CameraControl.h RulerTool.h
    ViewportOverlay.cpp ViewportOverlay.h CursorReadout.cpp CursorReadout.h
    SegmentPreparer.cpp SegmentPreparer.h ProximityReadout.cpp ProximityReadout.h
    ViewportEditing.cpp
    # The Segment Editor: the dock, its edits, the mouse in the views, the 3D preview.
    SegmentEditor.cpp SegmentEditor.h SegmentEditorTools.cpp SegmentEditorInput.cpp
    SegmentEditorInput.h SegmentEditorPreview.cpp SegmentEditorPreview.h)
target_link_libraries(cv_gui PUBLIC cv_appcommon cv_render Qt6::Widgets Qt6::OpenGL
                      Qt6::Concurrent PRIVATE cv_warnings)
target_compile_definitions(cv_gui PRIVATE CLEARVIEW_VERSION="${PROJECT_VERSION}")
cv_layer_headers(cv_gui app/gui)

add_executable(clearview main.cpp)
target_link_libraries(clearview PRIVATE cv_gui cv_warnings)
target_compile_definitions(clearview PRIVATE CLEARVIEW_VERSION="${PROJECT_VERSION}")
