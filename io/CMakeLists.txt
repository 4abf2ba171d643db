# cv_io: readers on top of ITK (DICOM via GDCM, NIfTI, NRRD, MetaImage: each reader chosen by
# name in VolumeReaders.cpp, no format probing), DCMTK, and VTK for surfaces only (iso-surfaces,
# normals and the STL writer: MeshReader.cpp, SurfaceExport.cpp). The headers of NIfTI, MetaImage
# and .vti files (NiftiHeader.cpp, MetaImageHeader.cpp, VtiHeader.cpp with Base64.cpp) and STL, OBJ
# and PLY meshes (MeshFormats.cpp) are read by our own parsers.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIOGDCM ITKIONIFTI ITKIONRRD
             ITKIOMeta)
find_package(DCMTK REQUIRED CONFIG)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore IOGeometry)

find_package(ZLIB REQUIRED)
add_library(cv_io STATIC VolumeReaders.cpp ItkGrid.cpp NrrdReader.cpp MeshReader.cpp VoxelData.cpp ImageHeaders.cpp NiftiHeader.cpp MetaImageHeader.cpp VtiHeader.cpp Base64.cpp LabelValues.cpp MeshFormats.cpp SliceGeometry.cpp SecondaryCapture.cpp
            SurfaceExport.cpp DicomSeg.cpp DicomHeaders.cpp SlicerSegments.cpp DicomScan.cpp LibraryLogs.cpp
            DicomProbe.cpp DicomSeries.cpp DicomText.cpp DicomVerify.cpp DicomSegWriter.cpp
            SeriesSummary.cpp)
target_link_libraries(cv_io PUBLIC cv_core PRIVATE cv_warnings ${ITK_LIBRARIES} DCMTK::dcmdata DCMTK::dcmseg DCMTK::dcmfg DCMTK::dcmiod
                      DCMTK::dcmjpeg DCMTK::dcmjpls
                      VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore VTK::IOGeometry)
find_package(GDCM REQUIRED)
target_include_directories(cv_io SYSTEM PRIVATE ${ITK_INCLUDE_DIRS} ${GDCM_INCLUDE_DIRS})
target_link_libraries(cv_io PRIVATE gdcmCommon gdcmMSFF ZLIB::ZLIB)
# Register ITK's image IO factories (NIfTI, NRRD, GDCM, ...) in this library.
include(${ITK_USE_FILE})

# cv_net: DICOM networking with an archive (DCMTK's dcmnet), DICOMweb (libcurl) and the local
# study store (SQLite).
find_package(SQLite3 REQUIRED)
find_package(CURL REQUIRED)
find_package(Threads REQUIRED)
add_library(cv_net STATIC net/Archive.cpp net/DicomNode.cpp net/DicomArchive.cpp net/StudyStore.cpp
            net/DicomWebArchive.cpp net/HttpRequest.cpp net/InstanceWriter.cpp net/Multipart.cpp
            net/Urls.cpp)
target_link_libraries(cv_net PUBLIC cv_core cv_io PRIVATE cv_warnings DCMTK::dcmnet DCMTK::dcmdata
                      SQLite::SQLite3 Threads::Threads CURL::libcurl nlohmann_json::nlohmann_json ZLIB::ZLIB)
cv_layer_headers(cv_io io)
cv_layer_headers(cv_net io/net)
