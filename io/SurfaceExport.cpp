#include "io/SurfaceExport.h"

#include <vtkErrorCode.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkReverseSense.h>
#include <vtkSTLWriter.h>
#include <vtkShortArray.h>

#include <filesystem>

#include "core/AtomicFile.h"
#include "core/Error.h"
#include "core/Volume.h"

namespace clearview::io {

std::size_t writeSurfaceStl(const std::string& path, const Volume& indicator, bool overwrite) {
    namespace fs = std::filesystem;
    if (!overwrite && fs::exists(path))
        throw OutputError(path + ": the file exists already (use --force to replace it)");
    const Grid& g = indicator.grid;
    // Contour in index space, then place every point in LPS ourselves (any direction matrix).
    vtkNew<vtkImageData> image;
    image->SetDimensions(g.dims[0], g.dims[1], g.dims[2]);
    vtkNew<vtkShortArray> scalars;
    scalars->SetArray(const_cast<int16_t*>(indicator.voxels.data()),
                      vtkIdType(indicator.voxels.size()), 1);
    image->GetPointData()->SetScalars(scalars);
    vtkNew<vtkFlyingEdges3D> edges;
    edges->SetInputData(image);
    edges->SetValue(0, 0.5 * kIndicatorOne);
    edges->ComputeNormalsOff();
    edges->ComputeGradientsOff();
    edges->Update();
    vtkPolyData* surface = edges->GetOutput();
    if (surface->GetNumberOfPolys() == 0)
        throw InputError(path + ": the segment has no surface to export");
    vtkPoints* points = surface->GetPoints();
    for (vtkIdType i = 0; i < points->GetNumberOfPoints(); ++i) {
        double p[3];
        points->GetPoint(i, p);
        const Vec3 lps = g.indexToLps({p[0], p[1], p[2]});
        points->SetPoint(i, lps.x, lps.y, lps.z);
    }
    vtkSmartPointer<vtkPolyData> out = surface;
    if (determinant(g.indexToLpsMatrix()) < 0) {  // a mirrored grid turns the triangles inside out
        vtkNew<vtkReverseSense> reverse;
        reverse->SetInputData(surface);
        reverse->ReverseCellsOn();
        reverse->Update();
        out = reverse->GetOutput();
    }
    // VTK writes through stdio and does not report a full disk: the file is made in memory and
    // written by writeFileAtomic, whose message gives the system's reason.
    const std::string bytes = bytesWrittenBy(path, [&](const std::string& memory) {
        vtkNew<vtkSTLWriter> writer;
        writer->SetInputData(out);
        writer->SetFileName(memory.c_str());
        writer->SetFileTypeToBinary();
        if (writer->Write() != 1 || writer->GetErrorCode() != 0)
            throw OutputError(path + ": cannot write the STL file (" +
                              vtkErrorCode::GetStringFromErrorCode(writer->GetErrorCode()) + ")");
    });
    writeFileAtomic(path, bytes, overwrite);
    return std::size_t(out->GetNumberOfPolys());
}

}  // namespace clearview::io
