// The peer: VTK's vtkGPUVolumeRayCastMapper in isosurface blend mode on the same volumes,
// viewport, iso-values and GL implementation (VTK's X window; run under Xvfb without a display),
// sample distance equal to ClearView's (half the smallest voxel spacing). Non-Qt VTK modules only.
// The camera is ClearView's (render/Camera.h). Prints median frame times of the same orbit about
// the patient's long axis as clearview-bench; JSON to argv[1].
#include <vtkCamera.h>
#include <vtkGPUVolumeRayCastMapper.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkShortArray.h>
#include <vtkVolume.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "BenchVolume.h"
#include "VtkIsoVolume.h"
#include "render/Camera.h"

int main(int argc, char** argv) {
    const std::string out = argc > 1 ? argv[1] : "bench-vtk.json";
    const std::string data = argc > 2 ? argv[2] : CLEARVIEW_SHARED_DATA;
    nlohmann::ordered_json frames = nlohmann::ordered_json::array();
    try {
        const clearview::Volume ge = clearview::bench::loadGeHead(data);
        const clearview::Volume cube = clearview::bench::makeCube512(data);
        std::printf("%-18s %-10s %6s %12s\n", "volume", "size", "isos", "VTK frame ms");
        for (const auto& [name, v] :
             {std::pair<const char*, const clearview::Volume*>{"512^3", &cube}, {"ge-head", &ge}}) {
            vtkNew<vtkImageData> image;
            image->SetDimensions(v->grid.dims[0], v->grid.dims[1], v->grid.dims[2]);
            image->SetSpacing(v->grid.spacing.x, v->grid.spacing.y, v->grid.spacing.z);
            image->SetOrigin(v->grid.origin.x, v->grid.origin.y, v->grid.origin.z);
            image->SetDirectionMatrix(
                v->grid.direction.m[0][0], v->grid.direction.m[0][1], v->grid.direction.m[0][2],
                v->grid.direction.m[1][0], v->grid.direction.m[1][1], v->grid.direction.m[1][2],
                v->grid.direction.m[2][0], v->grid.direction.m[2][1], v->grid.direction.m[2][2]);
            vtkNew<vtkShortArray> scalars;
            scalars->SetArray(const_cast<int16_t*>(v->voxels.data()), vtkIdType(v->voxels.size()),
                              1);
            image->GetPointData()->SetScalars(scalars);
            for (const auto& [w, h] : {std::pair{800, 600}, std::pair{1600, 1200}})
                for (int isos : {1, 2}) {
                    vtkNew<vtkGPUVolumeRayCastMapper> mapper;
                    mapper->SetInputData(image);
                    const double spacing[3] = {v->grid.spacing.x, v->grid.spacing.y,
                                               v->grid.spacing.z};
                    const vtkSmartPointer<vtkVolume> volume =
                        clearview::bench::isoVolume(mapper, spacing, isos);
                    vtkNew<vtkRenderer> renderer;
                    renderer->AddVolume(volume);
                    vtkNew<vtkRenderWindow> window;
                    window->SetSize(w, h);
                    window->SetMultiSamples(0);
                    window->AddRenderer(renderer);
                    // ClearView's own camera for this view and image (render/Camera.h): seen from
                    // the front, patient upright, the volume fitted to the image, the same
                    // orbit about the patient's long axis; so both cast the same rays.
                    vtkCamera* cam = renderer->GetActiveCamera();
                    // Named copies: a lambda may not capture the loops' structured bindings.
                    const clearview::Grid& grid = v->grid;
                    const int width = w, height = h;
                    auto place = [&](double azimuthDeg) {
                        clearview::render::CameraSettings settings;
                        settings.azimuthDeg = azimuthDeg;
                        const clearview::render::CameraFrame c =
                            clearview::render::makeCamera(settings, grid, width, height);
                        cam->SetPosition(c.eye.x, c.eye.y, c.eye.z);
                        cam->SetFocalPoint(c.target.x, c.target.y, c.target.z);
                        cam->SetViewUp(c.up.x, c.up.y, c.up.z);
                        cam->SetViewAngle(2 * std::atan(c.tanHalfY) * 180 / 3.141592653589793);
                        renderer->ResetCameraClippingRange();
                    };
                    place(0);
                    window->Render();  // warm-up: upload and shader build
                    std::vector<double> times;
                    for (int f = 1; f <= 5; ++f) {
                        place(15.0 * f);
                        const auto t0 = std::chrono::steady_clock::now();
                        window->Render();
                        window->WaitForCompletion();
                        times.push_back(std::chrono::duration<double, std::milli>(
                                            std::chrono::steady_clock::now() - t0)
                                            .count());
                    }
                    const double ms = clearview::bench::median(times);
                    std::printf("%-18s %4dx%-5d %6d %12.1f\n", name, w, h, isos, ms);
                    frames.push_back({{"volume", name},
                                      {"width", w},
                                      {"height", h},
                                      {"isos", isos},
                                      {"frame_ms", ms}});
                }
        }
        std::ofstream(out) << nlohmann::ordered_json{{"frames", frames}}.dump(2);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vtk-peer: %s\n", e.what());
        return 1;
    }
    return 0;
}
