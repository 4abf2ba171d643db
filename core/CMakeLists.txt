# cv_core: the base layer (docs/ARCHITECTURE.md, "Layers"): our own plain data types (Volume,
# LabelMap, Grid, Mesh, errors) and the helpers every layer shares (atomic and bounded files,
# parallelFor, child processes, text formatting), with no third-party include.
add_library(cv_core STATIC AtomicFile.cpp BlockAverage.cpp BoundedFile.cpp FreshMemory.cpp
            MeshTopology.cpp Process.cpp Text.cpp)
cv_layer_headers(cv_core core)
target_link_libraries(cv_core PRIVATE cv_warnings)
