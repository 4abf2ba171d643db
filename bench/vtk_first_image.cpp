// The first-image peer (docs/TESTING.md, Benchmarks): VTK reading one MetaImage file and drawing
// it once, as a VTK program a user starts would: vtkMetaImageReader and vtk-peer's volume with the
// skin and bone iso-values (bench/VtkIsoVolume.h), a WIDTHxHEIGHT window (VTK's X window; under
// Xvfb without a display) and the camera VTK's renderer places. It exits when the frame is
// finished: clearview-first-image-bench times it from launch to exit, beside clearview-render
// --volume FILE --out x.png on the same file.
//   vtk-first-image FILE.mha [WIDTH HEIGHT]
#include <vtkGPUVolumeRayCastMapper.h>
#include <vtkImageData.h>
#include <vtkMetaImageReader.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkVolume.h>

#include <cstdio>
#include <cstdlib>

#include "VtkIsoVolume.h"

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: vtk-first-image FILE.mha [WIDTH HEIGHT]\n");
        return 2;
    }
    const int width = argc > 3 ? std::atoi(argv[2]) : 800;
    const int height = argc > 3 ? std::atoi(argv[3]) : 600;
    vtkNew<vtkMetaImageReader> reader;
    reader->SetFileName(argv[1]);
    reader->Update();
    vtkImageData* image = reader->GetOutput();
    const int* dims = image->GetDimensions();
    if (dims[0] < 2 || dims[1] < 2 || dims[2] < 2) {
        std::fprintf(stderr, "vtk-first-image: %s: no volume read\n", argv[1]);
        return 1;
    }
    vtkNew<vtkGPUVolumeRayCastMapper> mapper;
    mapper->SetInputConnection(reader->GetOutputPort());
    const vtkSmartPointer<vtkVolume> volume =
        clearview::bench::isoVolume(mapper, image->GetSpacing(), 2);
    vtkNew<vtkRenderer> renderer;
    renderer->AddVolume(volume);
    renderer->ResetCamera();
    vtkNew<vtkRenderWindow> window;
    window->SetSize(width, height);
    window->SetMultiSamples(0);
    window->AddRenderer(renderer);
    window->Render();
    window->WaitForCompletion();
    return 0;
}
