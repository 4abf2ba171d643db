find_package(Qt6 REQUIRED COMPONENTS Widgets OpenGLWidgets Concurrent)
set(CMAKE_AUTOMOC ON)

# The window's widgets as a library, so the GUI tests drive the real widgets.
add_library(cv_gui STATIC MainWindow.cpp Viewport.cpp LayersPanel.cpp SeriesBrowser.cpp StudyInfo.cpp SliceView.cpp HistogramSlider.cpp CropPanel.cpp MainWindow.h Viewport.h
            LayersPanel.h SeriesBrowser.h StudyInfo.h SliceView.h HistogramSlider.h CropPanel.h)
target_link_libraries(cv_gui PUBLIC cv_appcommon cv_render Qt6::Widgets Qt6::OpenGLWidgets
                      Qt6::Concurrent PRIVATE cv_warnings)

add_executable(clearview main.cpp)
target_link_libraries(clearview PRIVATE cv_gui cv_warnings)
