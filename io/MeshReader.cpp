#include "io/MeshReader.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataNormals.h>
#include <vtkTriangleFilter.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/BoundedFile.h"
#include "core/Error.h"
#include "io/MeshFormats.h"
#include "io/VoxelData.h"

namespace clearview::io {

namespace {

Mesh readMeshFile(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".stl" && ext != ".obj" && ext != ".ply")
        throw InputError(path + ": meshes are read from .stl, .obj or .ply files");
    // Our own parsers check every count and index; VTK only triangulates and computes normals of
    // a mesh known to be whole.
    const std::string bytes = readWholeFile(path, "the mesh", kMaxMeshFileBytes);
    const PolygonMesh parsed = ext == ".stl"   ? parseStl(bytes, path)
                               : ext == ".obj" ? parseObj(bytes, path)
                                               : parsePly(bytes, path);
    if (parsed.polygons() == 0)
        throw InputError(path + ": the file holds no triangles");

    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(vtkIdType(parsed.vertices.size()));
    for (std::size_t i = 0; i < parsed.vertices.size(); ++i) {
        const Vec3& v = parsed.vertices[i];
        points->SetPoint(vtkIdType(i), v.x, v.y, v.z);
    }
    vtkNew<vtkCellArray> polys;
    vtkNew<vtkIdList> ids;
    for (std::size_t p = 0; p < parsed.polygons(); ++p) {
        ids->Reset();
        for (std::size_t k = parsed.offsets[p]; k < parsed.offsets[p + 1]; ++k)
            ids->InsertNextId(vtkIdType(parsed.indices[k]));
        polys->InsertNextCell(ids);
    }
    vtkNew<vtkPolyData> input;
    input->SetPoints(points);
    input->SetPolys(polys);

    vtkNew<vtkTriangleFilter> triangles;
    triangles->SetInputData(input);
    vtkNew<vtkPolyDataNormals> normals;
    normals->SetInputConnection(triangles->GetOutputPort());
    normals->SplittingOff();
    normals->ConsistencyOn();
    normals->AutoOrientNormalsOff();
    normals->Update();
    vtkPolyData* poly = normals->GetOutput();
    if (!poly || poly->GetNumberOfPolys() == 0)
        throw InputError(path + ": the file holds no triangles");

    Mesh m;
    m.sourcePath = path;
    vtkDataArray* n = poly->GetPointData()->GetNormals();
    const vtkIdType count = poly->GetNumberOfPoints();
    m.vertices.reserve(std::size_t(count));
    m.normals.reserve(std::size_t(count));
    for (vtkIdType i = 0; i < count; ++i) {
        double p[3];
        poly->GetPoint(i, p);
        m.vertices.push_back({p[0], p[1], p[2]});
        double q[3] = {0, 0, 0};
        if (n)
            n->GetTuple(i, q);
        m.normals.push_back(normalize(Vec3{q[0], q[1], q[2]}));
    }
    vtkCellArray* out = poly->GetPolys();
    vtkIdType corners = 0;
    const vtkIdType* cell = nullptr;
    for (out->InitTraversal(); out->GetNextCell(corners, cell);) {
        if (corners != 3)
            continue;
        bool inside = true;
        for (int k = 0; k < 3; ++k)
            inside = inside && cell[k] >= 0 && cell[k] < count;
        if (inside)
            m.triangles.push_back({uint32_t(cell[0]), uint32_t(cell[1]), uint32_t(cell[2])});
    }
    if (m.triangles.empty())
        throw InputError(path + ": the file holds no triangles");
    return m;
}

}  // namespace

Mesh readMesh(const std::string& path) {
    return readingFile(path, [&] { return readMeshFile(path); });
}

}  // namespace clearview::io
