add_library(cv_seg STATIC LabelOps.cpp SmoothedIndicator.cpp VolumeFit.cpp SignedDistance.cpp BodyMask.cpp
            MeshIndicator.cpp ValueScale.cpp BitMask.cpp SegmentEditing.cpp EditHistory.cpp)
target_link_libraries(cv_seg PUBLIC cv_core PRIVATE cv_warnings)
cv_layer_headers(cv_seg segmentation)
