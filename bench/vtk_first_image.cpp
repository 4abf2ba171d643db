// The first-image peer (docs/TESTING.md, Benchmarks): VTK reading one MetaImage file and drawing
// it once, as a VTK program a user starts would: vtkMetaImageReader, vtkGPUVolumeRayCastMapper in
// isosurface blend mode with the skin and bone iso-values of vtk-peer (-500 and 300 HU, shaded,
// the sample distance half the smallest spacing), a WIDTHxHEIGHT window (VTK's X window; under
// Xvfb without a display) and the camera VTK's renderer places. It exits when the frame is
// finished: clearview-first-image-bench times it from launch to exit, beside clearview-render
// --volume FILE --out x.png on the same file.
//   vtk-first-image FILE.mha [WIDTH HEIGHT]
#include <vtkColorTransferFunction.h>
#include <vtkContourValues.h>
#include <vtkGPUVolumeRayCastMapper.h>
#include <vtkImageData.h>
#include <vtkMetaImageReader.h>
#include <vtkNew.h>
#include <vtkPiecewiseFunction.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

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
    const double* spacing = image->GetSpacing();
    vtkNew<vtkGPUVolumeRayCastMapper> mapper;
    mapper->SetInputConnection(reader->GetOutputPort());
    mapper->SetBlendModeToIsoSurface();
    mapper->SetAutoAdjustSampleDistances(false);
    mapper->SetSampleDistance(float(0.5 * std::min({spacing[0], spacing[1], spacing[2]})));
    vtkNew<vtkColorTransferFunction> color;
    color->AddRGBPoint(-500, 0.9, 0.7, 0.6);
    color->AddRGBPoint(300, 1.0, 1.0, 0.9);
    vtkNew<vtkPiecewiseFunction> opacity;
    opacity->AddPoint(-1024, 0.3);
    opacity->AddPoint(3071, 1.0);
    vtkNew<vtkVolumeProperty> property;
    property->SetColor(color);
    property->SetScalarOpacity(opacity);
    property->ShadeOn();
    property->SetInterpolationTypeToLinear();
    property->GetIsoSurfaceValues()->SetValue(0, -500);
    property->GetIsoSurfaceValues()->SetValue(1, 300);
    vtkNew<vtkVolume> volume;
    volume->SetMapper(mapper);
    volume->SetProperty(property);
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
