#include "io/MeshReader.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataNormals.h>
#include <vtkSTLReader.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "io/data/Error.h"

namespace cv::io {

Mesh readMesh(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": no such file");
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    vtkSmartPointer<vtkPolyDataAlgorithm> reader;
    if (ext == ".stl") {
        auto r = vtkSmartPointer<vtkSTLReader>::New();
        r->SetFileName(path.c_str());
        reader = r;
    } else if (ext == ".obj") {
        auto r = vtkSmartPointer<vtkOBJReader>::New();
        r->SetFileName(path.c_str());
        reader = r;
    } else if (ext == ".ply") {
        if (!vtkPLYReader::CanReadFile(path.c_str())) throw InputError(path + ": not a readable PLY file");
        auto r = vtkSmartPointer<vtkPLYReader>::New();
        r->SetFileName(path.c_str());
        reader = r;
    } else {
        throw InputError(path + ": meshes are read from .stl, .obj or .ply files");
    }
    vtkNew<vtkTriangleFilter> triangles;
    triangles->SetInputConnection(reader->GetOutputPort());
    vtkNew<vtkPolyDataNormals> normals;
    normals->SetInputConnection(triangles->GetOutputPort());
    normals->SplittingOff();
    normals->ConsistencyOn();
    normals->AutoOrientNormalsOff();
    normals->Update();
    vtkPolyData* poly = normals->GetOutput();
    if (!poly || poly->GetNumberOfPolys() == 0) throw InputError(path + ": the file holds no triangles");

    Mesh m;
    m.sourcePath = path;
    vtkDataArray* n = poly->GetPointData()->GetNormals();
    for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
        double p[3];
        poly->GetPoint(i, p);
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
            throw InputError(path + ": vertex " + std::to_string(i) + " is not a finite point");
        m.vertices.push_back({p[0], p[1], p[2]});
        double q[3] = {0, 0, 0};
        if (n) n->GetTuple(i, q);
        m.normals.push_back(normalize(Vec3{q[0], q[1], q[2]}));
    }
    vtkCellArray* polys = poly->GetPolys();
    vtkIdType count = 0;
    const vtkIdType* ids = nullptr;
    for (polys->InitTraversal(); polys->GetNextCell(count, ids);)
        if (count == 3)
            m.triangles.push_back({uint32_t(ids[0]), uint32_t(ids[1]), uint32_t(ids[2])});
    return m;
}

}  // namespace cv::io
